//! Sweeps over the rotation speed: Campbell diagrams (modes against Omega, Figs. 11-12) and
//! frequency-response maps (Fig. 15). Each speed is an independent stationary solve, so the
//! sweeps run in parallel on the available cores; `progress` is called once per finished speed.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::{Error, Result};
use crate::ring::frf::{Damping, FrfPoint};
use crate::ring::modes::Base;
use crate::ring::stationary::NewtonOptions;
use crate::ring::{Ring, RingParams, Scheme};

/// One mode at one speed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CampbellPoint {
    /// Rotation speed, rad/s.
    pub omega: f64,
    /// Road speed Omega R, km/h.
    pub road_speed_kmh: f64,
    pub frequency_hz: f64,
    pub wave_number: usize,
    /// Rank of the mode among those of the same wave number at this speed (0 = lowest).
    pub branch: usize,
}

/// A branch of the Campbell diagram: the modes of one wave number and rank across the speeds.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    pub wave_number: usize,
    pub branch: usize,
    /// (Omega rad/s, frequency Hz), by increasing speed.
    pub points: Vec<(f64, f64)>,
}

/// Runs `work(k)` for k in 0..n on the available cores, in any order; results in order.
fn parallel_map<T: Send>(
    n: usize,
    work: &(dyn Fn(usize) -> Result<T> + Sync),
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<T>> {
    let threads = std::thread::available_parallelism().map_or(1, |p| p.get()).min(n.max(1));
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<T>>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= n {
                        break;
                    }
                    let r = work(k);
                    results.lock().unwrap_or_else(|e| e.into_inner())[k] = Some(r);
                    progress();
                }
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err(Error::Invalid("a sweep worker stopped early".into()))))
        .collect()
}

fn check_speeds(speeds: &[f64]) -> Result<()> {
    if speeds.is_empty() {
        return Err(Error::Invalid("the speed list is empty".into()));
    }
    if let Some(s) = speeds.iter().find(|s| !s.is_finite()) {
        return Err(Error::Invalid(format!("speed {s} rad/s is not finite")));
    }
    Ok(())
}

/// The `count` lowest modes at each speed of `speeds` (rad/s), for the parameters `params` with
/// Omega replaced by each speed.
pub fn campbell(
    params: &RingParams,
    scheme: Scheme,
    newton: &NewtonOptions,
    speeds: &[f64],
    count: usize,
    base: Base,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<CampbellPoint>> {
    check_speeds(speeds)?;
    let ring = Ring::new(*params, scheme)?;
    let per_speed = parallel_map(
        speeds.len(),
        &|k| {
            let omega = speeds[k];
            let r = ring.with_params(RingParams { Omega: omega, ..*params })?;
            let st = r.stationary(newton)?;
            let modes = r.linearise(&st).modes(count, base)?;
            let mut rank = std::collections::HashMap::new();
            Ok(modes
                .iter()
                .map(|m| {
                    let b = rank.entry(m.wave_number).or_insert(0usize);
                    let point = CampbellPoint {
                        omega,
                        road_speed_kmh: omega * params.R * 3.6,
                        frequency_hz: m.frequency_hz,
                        wave_number: m.wave_number,
                        branch: *b,
                    };
                    *b += 1;
                    point
                })
                .collect::<Vec<_>>())
        },
        progress,
    )?;
    Ok(per_speed.into_iter().flatten().collect())
}

/// Joins the Campbell points of the same wave number and rank into branches, ordered by speed.
pub fn branches(points: &[CampbellPoint]) -> Vec<Branch> {
    let mut map: std::collections::BTreeMap<(usize, usize), Vec<(f64, f64)>> = std::collections::BTreeMap::new();
    for p in points {
        map.entry((p.wave_number, p.branch)).or_default().push((p.omega, p.frequency_hz));
    }
    map.into_iter()
        .map(|((wave_number, branch), mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Branch { wave_number, branch, points: pts }
        })
        .collect()
}

/// The frequency response (2x2 hub/base transfer) at each frequency for each speed:
/// `result[speed][frequency]`.
pub fn frf_map(
    params: &RingParams,
    scheme: Scheme,
    newton: &NewtonOptions,
    speeds: &[f64],
    frequencies_hz: &[f64],
    damping: &Damping,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Vec<FrfPoint>>> {
    check_speeds(speeds)?;
    damping.validate()?;
    let ring = Ring::new(*params, scheme)?;
    parallel_map(
        speeds.len(),
        &|k| {
            let r = ring.with_params(RingParams { Omega: speeds[k], ..*params })?;
            let st = r.stationary(newton)?;
            r.linearise(&st).frf(frequencies_hz, damping)
        },
        progress,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_sweeps_equal_serial_solves_and_report_progress() {
        let p = RingParams { nodes: 32, ..RingParams::paper_load_case() };
        let speeds = [0.0, 50.0, 100.0];
        let calls = AtomicUsize::new(0);
        let pts = campbell(&p, Scheme::Staggered, &NewtonOptions::default(), &speeds, 6, Base::Free, &|| {
            calls.fetch_add(1, Ordering::Relaxed);
        })
        .unwrap();
        assert_eq!(calls.load(Ordering::Relaxed), 3);
        assert_eq!(pts.len(), 18);
        for (k, &omega) in speeds.iter().enumerate() {
            let ring = Ring::new(RingParams { Omega: omega, ..p }, Scheme::Staggered).unwrap();
            let modes =
                ring.linearise(&ring.stationary(&NewtonOptions::default()).unwrap()).modes(6, Base::Free).unwrap();
            for (m, pt) in modes.iter().zip(&pts[6 * k..6 * k + 6]) {
                assert_eq!(pt.omega, omega);
                assert_eq!(pt.frequency_hz, m.frequency_hz);
                assert_eq!(pt.wave_number, m.wave_number);
            }
        }
        let b = branches(&pts);
        assert!(b.iter().all(|br| br.points.windows(2).all(|w| w[0].0 < w[1].0)));
        assert_eq!(b.iter().map(|br| br.points.len()).sum::<usize>(), 18);
    }
}
