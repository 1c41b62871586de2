//! Sweeps over the rotation speed: Campbell diagrams (modes against Omega, Figs. 11-12) and
//! frequency-response maps (Fig. 15). Each speed is an independent stationary solve, so the
//! sweeps run in parallel on the available cores; `progress` is called once per finished speed.
//!
//! Also the small data functions behind the pictures: speed grids, the displaced shapes of the
//! stationary state (Figs. 6-7) and of the modes (Figs. 8-9) in the vehicle frame, decibels, and
//! the ring estimate of the rotational splitting.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use faer::c64;

use crate::error::{Error, Result};
use crate::ring::frame::{node_angle, position};
use crate::ring::frf::{Damping, FrfPoint};
use crate::ring::modes::Base;
use crate::ring::stationary::NewtonOptions;
use crate::ring::{Ring, RingParams, Scheme};
use crate::sparse::DOF;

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

/// Joins the Campbell points into lines by continuity: for each wave number the points are taken
/// speed by speed and matched, in frequency order, to the lines so far by their extrapolated
/// frequency (an order-preserving matching of least total distance). A point more than 5 % away
/// from every prediction starts a new line; a line without a point at some speed just skips it.
/// Unlike [`branches`] (by rank), a mode that drops out of the `count` lowest at one speed or is
/// given another wave number near a crossing leaves a gap instead of a jump.
///
/// Returns the line of each point (numbered per wave number, in order of appearance).
pub fn track_lines(points: &[CampbellPoint]) -> Vec<usize> {
    use std::collections::BTreeMap;
    let mut line = vec![0usize; points.len()];
    // wave number -> speed (as ordered bits) -> indices of points.
    let mut by_n: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (i, p) in points.iter().enumerate() {
        by_n.entry(p.wave_number).or_default().push(i);
    }
    for idx in by_n.values() {
        let mut idx = idx.clone();
        idx.sort_by(|&a, &b| {
            points[a].omega.total_cmp(&points[b].omega).then(points[a].frequency_hz.total_cmp(&points[b].frequency_hz))
        });
        // Lines: their (omega, f) points so far.
        let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut k = 0;
        while k < idx.len() {
            let omega = points[idx[k]].omega;
            let mut group = Vec::new();
            while k < idx.len() && points[idx[k]].omega == omega {
                group.push(idx[k]);
                k += 1;
            }
            // Predictions of the lines at this speed, in frequency order.
            let mut pred: Vec<(f64, usize)> = lines
                .iter()
                .enumerate()
                .map(|(l, pts)| {
                    let &(w1, f1) = pts.last().expect("a line has a point");
                    let f = match pts.len() {
                        1 => f1,
                        n => {
                            let (w0, f0) = pts[n - 2];
                            if w1 > w0 { f1 + (f1 - f0) / (w1 - w0) * (omega - w1) } else { f1 }
                        }
                    };
                    (f, l)
                })
                .collect();
            pred.sort_by(|a, b| a.0.total_cmp(&b.0));
            let fs: Vec<f64> = group.iter().map(|&i| points[i].frequency_hz).collect();
            let assigned = match_in_order(&fs, &pred.iter().map(|p| p.0).collect::<Vec<_>>());
            for (g, a) in group.iter().zip(assigned) {
                let l = match a {
                    Some(j) => pred[j].1,
                    None => {
                        lines.push(Vec::new());
                        lines.len() - 1
                    }
                };
                lines[l].push((omega, points[*g].frequency_hz));
                line[*g] = l;
            }
        }
    }
    line
}

/// Order-preserving matching of sorted values `a` to sorted predictions `b` minimising the total
/// distance, where leaving a value unmatched costs 5 % of it (as does a match farther than that).
/// Returns for each value the index of its prediction, if any.
fn match_in_order(a: &[f64], b: &[f64]) -> Vec<Option<usize>> {
    let (n, m) = (a.len(), b.len());
    let skip = |x: f64| 0.05 * x.abs().max(1e-9);
    // cost[i][j]: best cost of the first i values against the first j predictions.
    let mut cost = vec![vec![0.0f64; m + 1]; n + 1];
    for i in 1..=n {
        cost[i][0] = cost[i - 1][0] + skip(a[i - 1]);
    }
    for i in 1..=n {
        for j in 1..=m {
            let d = (a[i - 1] - b[j - 1]).abs();
            let matched = if d <= skip(a[i - 1]) { cost[i - 1][j - 1] + d } else { f64::INFINITY };
            cost[i][j] = matched.min(cost[i - 1][j] + skip(a[i - 1])).min(cost[i][j - 1]);
        }
    }
    let mut out = vec![None; n];
    let (mut i, mut j) = (n, m);
    while i > 0 {
        if j > 0 && cost[i][j] == cost[i][j - 1] {
            j -= 1;
        } else if j > 0
            && (a[i - 1] - b[j - 1]).abs() <= skip(a[i - 1])
            && cost[i][j] == cost[i - 1][j - 1] + (a[i - 1] - b[j - 1]).abs()
        {
            out[i - 1] = Some(j - 1);
            i -= 1;
            j -= 1;
        } else {
            i -= 1;
        }
    }
    out
}

/// The lines of [`track_lines`] as branches (`branch` = the line number), ordered by wave number
/// and line, each by increasing speed.
pub fn tracked_branches(points: &[CampbellPoint]) -> Vec<Branch> {
    let lines = track_lines(points);
    let mut map: std::collections::BTreeMap<(usize, usize), Vec<(f64, f64)>> = std::collections::BTreeMap::new();
    for (p, l) in points.iter().zip(lines) {
        map.entry((p.wave_number, l)).or_default().push((p.omega, p.frequency_hz));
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

/// `count` equally spaced values from `min` to `max`, both included (`[min]` for `count` = 1).
pub fn grid(min: f64, max: f64, count: usize) -> Result<Vec<f64>> {
    if !(min.is_finite() && max.is_finite()) {
        return Err(Error::Invalid(format!("grid bounds {min} and {max} must be finite")));
    }
    match count {
        0 => Err(Error::Invalid("a grid needs at least one point".into())),
        1 if min == max => Ok(vec![min]),
        1 => Err(Error::Invalid(format!("a one-point grid needs min = max (got {min} and {max})"))),
        _ if max <= min => Err(Error::Invalid(format!("grid maximum {max} must be > minimum {min}"))),
        _ => {
            let step = (max - min) / (count - 1) as f64;
            Ok((0..count).map(|k| if k + 1 == count { max } else { min + k as f64 * step }).collect())
        }
    }
}

/// Road speed Omega R in km/h for the rotation speed `omega` (rad/s) of a ring of radius `radius` (m).
pub fn road_speed_kmh(omega: f64, radius: f64) -> f64 {
    omega * radius * 3.6
}

/// Decibels re 1 of a magnitude: 20 log10(x).
pub fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

/// The ring estimate of the rotational splitting of the wave-number-n pair (Hz) at the rotation
/// speed `omega` (rad/s): 2 n (n^2 - 1) / (n^2 + 1) Omega / (2 pi). Zero for n = 0 and n = 1.
pub fn split_estimate_hz(n: usize, omega: f64) -> f64 {
    let n = n as f64;
    2.0 * n * (n * n - 1.0) / (n * n + 1.0) * omega / (2.0 * std::f64::consts::PI)
}

/// Node positions (x, z) in the vehicle frame (x forward, z up, wheel centre at the origin), m, of
/// the ring displaced by `scale` times `q` (u, w, alpha per node; node 0 at the bottom). `scale`
/// = 0 gives the undeformed ring, 1 the true shape, more an exaggerated one (Figs. 6-7).
pub fn displaced_positions(radius: f64, q: &[f64], scale: f64) -> Vec<[f64; 2]> {
    let nodes = q.len() / DOF;
    (0..nodes).map(|i| position(node_angle(i, nodes), radius, scale * q[DOF * i], scale * q[DOF * i + 1])).collect()
}

/// Node positions (x, z), m, of a snapshot of a vibration mode about the stationary state: the
/// stationary displacement `stationary` (true scale) plus `amplitude` (m) times the real part of
/// `shape` (u, w, alpha per node, as returned by `modes`: the largest displacement component is
/// 1, real), i.e. the mode at the phase where that component peaks (Figs. 8-9).
pub fn mode_positions(radius: f64, stationary: &[f64], shape: &[c64], amplitude: f64) -> Vec<[f64; 2]> {
    let nodes = stationary.len() / DOF;
    assert_eq!(shape.len(), stationary.len(), "mode shape and stationary state on the same mesh");
    (0..nodes)
        .map(|i| {
            let u = stationary[DOF * i] + amplitude * shape[DOF * i].re;
            let w = stationary[DOF * i + 1] + amplitude * shape[DOF * i + 1].re;
            position(node_angle(i, nodes), radius, u, w)
        })
        .collect()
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

    #[test]
    fn grids_positions_and_decibels() {
        assert_eq!(grid(0.0, 200.0, 41).unwrap()[1], 5.0);
        assert_eq!(*grid(0.0, 200.0, 41).unwrap().last().unwrap(), 200.0);
        assert_eq!(grid(3.0, 3.0, 1).unwrap(), vec![3.0]);
        assert!(grid(0.0, -1.0, 5).is_err() && grid(0.0, 1.0, 0).is_err() && grid(0.0, f64::NAN, 2).is_err());
        // Round-off bounds here: a few ulp of the values (measured 0).
        assert!((db(10.0) - 20.0).abs() < 1e-14);
        assert_eq!(split_estimate_hz(1, 100.0), 0.0);
        assert!((split_estimate_hz(2, 2.0 * std::f64::consts::PI) - 2.4).abs() < 4e-15);
        // The undeformed ring: radius R, base node at the bottom; a uniform radial displacement
        // scales the radius; the mode snapshot adds its real part.
        let (r, nodes) = (0.285, 16);
        let mut q = vec![0.0; DOF * nodes];
        for i in 0..nodes {
            q[DOF * i] = 0.01;
        }
        let undeformed = displaced_positions(r, &q, 0.0);
        assert_eq!(undeformed[0], [-0.0, -r]);
        let big = displaced_positions(r, &q, 2.0);
        for p in &big {
            assert!((p[0].hypot(p[1]) - (r + 0.02)).abs() < 1e-15);
        }
        let shape = vec![c64::new(1.0, 5.0); DOF * nodes];
        let m = mode_positions(r, &vec![0.0; DOF * nodes], &shape, 0.01);
        // u = w = 0.01 at the base: down by u, backwards (-x) by w.
        assert!((m[0][0] + 0.01).abs() < 1e-15 && (m[0][1] + r + 0.01).abs() < 1e-15);
    }

    /// The undeformed rotating ring: each n >= 2 pair splits linearly with the speed by about
    /// the ring estimate; n = 0 and n = 1 do not split.
    #[test]
    fn campbell_splitting_follows_the_ring_estimate() {
        let p = RingParams { F: 0.0, nodes: 64, ..RingParams::paper_load_case() };
        let speeds = [0.0, 5.0, 10.0];
        let pts = campbell(&p, Scheme::Staggered, &NewtonOptions::default(), &speeds, 12, Base::Free, &|| {}).unwrap();
        let f = |omega: f64, n: usize, b: usize| {
            pts.iter().find(|x| x.omega == omega && x.wave_number == n && x.branch == b).unwrap().frequency_hz
        };
        for n in 2..=4 {
            for omega in [5.0, 10.0] {
                let split = f(omega, n, 1) - f(omega, n, 0);
                let est = split_estimate_hz(n, omega);
                // The inextensible estimate is approximate: measured 1.5 % to 2.3 % off.
                assert!((split - est).abs() < 0.05 * est, "n = {n}, Omega = {omega}: {split} Hz vs {est} Hz");
            }
        }
        for n in 0..=1 {
            // Only the Omega^2 pre-tension moves them: measured 1.7e-5 and 2.8e-5; bound 1e-4.
            assert!((f(10.0, n, 0) - f(0.0, n, 0)).abs() < 1e-4 * f(0.0, n, 0));
        }
    }

    #[test]
    fn tracked_lines_bridge_a_missing_or_relabelled_mode() {
        let pt = |omega: f64, f: f64, n: usize| CampbellPoint {
            omega,
            road_speed_kmh: 0.0,
            frequency_hz: f,
            wave_number: n,
            branch: 0,
        };
        // Two diverging lines of n = 3; at omega = 2 the lower one is missing (relabelled).
        let mut pts = Vec::new();
        for k in 0..5 {
            let w = k as f64;
            if k != 2 {
                pts.push(pt(w, 340.0 - 2.0 * w, 3));
            }
            pts.push(pt(w, 340.5 + 2.0 * w, 3));
            pts.push(pt(w, 88.0, 0));
        }
        let lines = track_lines(&pts);
        let b = tracked_branches(&pts);
        assert_eq!(b.len(), 3, "{b:?}");
        let upper = b.iter().find(|x| x.wave_number == 3 && x.points[0].1 > 340.2).unwrap();
        assert_eq!(upper.points.len(), 5);
        assert!(upper.points.windows(2).all(|w| w[1].1 > w[0].1));
        let lower = b.iter().find(|x| x.wave_number == 3 && x.points[0].1 < 340.2).unwrap();
        assert_eq!(lower.points.len(), 4);
        assert!(lower.points.windows(2).all(|w| w[1].1 < w[0].1));
        assert_eq!(lines.len(), pts.len());
        // By rank, the lone upper point at omega = 2 would join the lower branch.
        let ranked = branches(&pts.iter().map(|p| CampbellPoint { branch: 0, ..*p }).collect::<Vec<_>>());
        assert_eq!(ranked.len(), 2);
        // A point far from every line starts a new one.
        pts.push(pt(5.0, 500.0, 3));
        assert_eq!(tracked_branches(&pts).len(), 4);
    }
}
