//! Static stability of the stationary states the commands linearise about, and the warnings
//! about it: the one place their text is written.
//!
//! A stationary state is statically stable when the static stiffness of the loaded rotating
//! ring at its contact point ([`Matrices::contact_stiffness`]), longitudinal and vertical, is
//! positive in both directions; the FMU applies the same test when it leaves initialization
//! mode (fmi2Warning). A mode whose growth rate Re(lambda) is positive grows in time as well.

use ringtire::{Matrices, Mode, NewtonOptions, Ring, RingParams, Scheme};
use serde::Serialize;

/// The static stability of one stationary state.
#[derive(Clone, Debug)]
pub struct Stability {
    /// Rotation speed of the state, rad/s.
    pub omega: f64,
    /// Contact-point stiffness [longitudinal, vertical], N/m, or why it could not be computed.
    pub contact_stiffness: Result<[f64; 2], String>,
}

impl Stability {
    /// The stability of the state `matrices` are linearised about.
    pub fn of(matrices: &Matrices) -> Self {
        Self {
            omega: matrices.ring.params().Omega,
            contact_stiffness: matrices.contact_stiffness().map_err(|e| e.to_string()),
        }
    }

    /// Both contact-point stiffnesses > 0 (false when they could not be computed).
    pub fn is_stable(&self) -> bool {
        matches!(self.contact_stiffness, Ok([kx, kz]) if kx > 0.0 && kz > 0.0)
    }

    /// The stiffness for JSON: [longitudinal, vertical] N/m, `None` (null) when unknown.
    pub fn stiffness(&self) -> Option<[f64; 2]> {
        self.contact_stiffness.as_ref().ok().copied()
    }

    /// The JSON record of one speed of a sweep.
    pub fn json(&self) -> SpeedStability {
        SpeedStability {
            omega_rad_s: self.omega,
            statically_stable: self.is_stable(),
            contact_stiffness: self.stiffness(),
        }
    }
}

/// Static stability at one speed, as JSON.
#[derive(Serialize)]
pub struct SpeedStability {
    pub omega_rad_s: f64,
    pub statically_stable: bool,
    /// [longitudinal, vertical], N/m.
    pub contact_stiffness: Option<[f64; 2]>,
}

/// The stationary state at each speed of `speeds` (the other parameters from `params`) and its
/// stability, on the available cores; in the order of `speeds`.
pub fn sweep(
    params: &RingParams,
    scheme: Scheme,
    newton: &NewtonOptions,
    speeds: &[f64],
) -> Result<Vec<Stability>, String> {
    let ring = Ring::new(*params, scheme).map_err(|e| e.to_string())?;
    let one = |omega: f64| -> Result<Stability, String> {
        let r = ring.with_params(RingParams { Omega: omega, ..*params }).map_err(|e| e.to_string())?;
        let st = r.stationary(newton).map_err(|e| e.to_string())?;
        Ok(Stability::of(&r.linearise(&st)))
    };
    let threads = std::thread::available_parallelism().map_or(1, |p| p.get()).clamp(1, speeds.len().max(1));
    let chunk = speeds.len().div_ceil(threads).max(1);
    std::thread::scope(|s| {
        let handles: Vec<_> =
            speeds.chunks(chunk).map(|c| s.spawn(move || c.iter().map(|&w| one(w)).collect::<Vec<_>>())).collect();
        let mut out = Vec::with_capacity(speeds.len());
        for h in handles {
            out.extend(h.join().map_err(|_| "a stability worker panicked".to_string())?);
        }
        out.into_iter().collect()
    })
}

/// What the growth of a vibration about an unstable state means (the FMU: "... until the FMU
/// refuses the step").
const GROWS: &str = "a vibration about it grows, so the tyre does not stay in it";

/// The warnings about `checks` (one state, or the states of a speed sweep; `what` names the
/// sweep, e.g. " of the loaded ring (load F N)", or is empty): none when all are stable;
/// a sweep gives one line naming the unstable speeds, not one per speed.
pub fn static_warnings(checks: &[Stability], what: &str) -> Vec<String> {
    let mut out = Vec::new();
    let unstable: Vec<(usize, f64, [f64; 2])> = checks
        .iter()
        .enumerate()
        .filter_map(|(k, c)| match c.contact_stiffness {
            Ok(s) if !c.is_stable() => Some((k, c.omega, s)),
            _ => None,
        })
        .collect();
    if let Some(&(_, omega, [kx, kz])) = unstable.first() {
        let stiffness = format!("{kz:.4e} N/m vertical, {kx:.4e} N/m longitudinal");
        out.push(if checks.len() == 1 {
            format!(
                "the stationary state{what} is statically unstable: contact-point stiffness {stiffness} \
                 (not both > 0) at Omega = {omega} rad/s; {GROWS}"
            )
        } else {
            let at: Vec<(usize, f64)> = unstable.iter().map(|&(k, w, _)| (k, w)).collect();
            format!(
                "the stationary state{what} is statically unstable at {} of {} speeds, Omega = {} rad/s: \
                 contact-point stiffness not both > 0 (at Omega = {omega} rad/s: {stiffness}); {GROWS}",
                unstable.len(),
                checks.len(),
                speed_list(&at)
            )
        });
    }
    let unknown: Vec<(usize, f64, &str)> = checks
        .iter()
        .enumerate()
        .filter_map(|(k, c)| c.contact_stiffness.as_ref().err().map(|e| (k, c.omega, e.as_str())))
        .collect();
    if let Some(&(_, _, e)) = unknown.first() {
        let at: Vec<(usize, f64)> = unknown.iter().map(|&(k, w, _)| (k, w)).collect();
        out.push(format!(
            "the static stability of the stationary state{what} at Omega = {} rad/s is unknown: \
             the contact-point stiffness could not be computed ({e})",
            speed_list(&at)
        ));
    }
    out
}

/// A mode grows when its growth rate exceeds this fraction of |lambda|: the eigensolver leaves
/// up to about 1e-8 |lambda| on the real part of the conservative modes (measured up to mode 300
/// and 1500 rad/s), a true instability is orders of magnitude above.
pub const GROWTH_TOLERANCE: f64 = 1e-6;

/// Whether a vibration in `mode` grows in time (growth rate > 0 beyond the solver's noise).
pub fn grows(mode: &Mode) -> bool {
    let lambda = mode.growth_rate.hypot(2.0 * std::f64::consts::PI * mode.frequency_hz);
    mode.growth_rate > GROWTH_TOLERANCE * lambda
}

/// The warning about the growing modes of `modes` (numbered from 1 in this order) about the
/// state at `omega` rad/s; `what` names the set, e.g. "fixed-base ", or is empty.
pub fn growth_warning(modes: &[Mode], omega: f64, what: &str) -> Option<String> {
    let growing: Vec<String> = modes
        .iter()
        .enumerate()
        .filter(|(_, m)| grows(m))
        .map(|(k, m)| {
            format!(
                "{} ({:.4} Hz, n = {}, Re(lambda) = {:+.4e} 1/s)",
                k + 1,
                m.frequency_hz,
                m.wave_number,
                m.growth_rate
            )
        })
        .collect();
    let (label, verb, them) = match growing.len() {
        0 => return None,
        1 => ("mode", "has", "it"),
        _ => ("modes", "have", "them"),
    };
    Some(format!(
        "{what}{label} {} {verb} a positive growth rate at Omega = {omega} rad/s: a vibration in {them} grows \
         as exp(Re(lambda) t)",
        growing.join(", ")
    ))
}

/// Speeds by their index in a sweep: consecutive runs of three or more as "a to b".
fn speed_list(at: &[(usize, f64)]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < at.len() {
        let mut j = i;
        while j + 1 < at.len() && at[j + 1].0 == at[j].0 + 1 {
            j += 1;
        }
        match j - i {
            0 => parts.push(format!("{}", at[i].1)),
            1 => parts.push(format!("{}, {}", at[i].1, at[j].1)),
            _ => parts.push(format!("{} to {}", at[i].1, at[j].1)),
        }
        i = j + 1;
    }
    parts.join(", ")
}

/// Prints `warnings` on standard error, one line each.
pub fn print(warnings: &[String]) {
    for w in warnings {
        eprintln!("ringtire: warning: {w}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(omega: f64, k: [f64; 2]) -> Stability {
        Stability { omega, contact_stiffness: Ok(k) }
    }

    #[test]
    fn one_state_and_sweeps() {
        assert!(static_warnings(&[check(100.0, [1e5, 2e5])], "").is_empty());
        let w = static_warnings(&[check(2000.0, [1e5, -2e5])], "");
        assert_eq!(w.len(), 1);
        assert!(
            w[0].starts_with("the stationary state is statically unstable: contact-point stiffness -2.0000e5"),
            "{}",
            w[0]
        );
        assert!(w[0].contains("at Omega = 2000 rad/s"), "{}", w[0]);
        let speeds = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let k = |w: f64| if [1.0, 3.0, 4.0, 5.0, 6.0].contains(&w) { [-1.0, 1.0] } else { [1.0, 1.0] };
        let checks: Vec<_> = speeds.iter().map(|&w| check(w, k(w))).collect();
        let w = static_warnings(&checks, " of the loaded ring");
        assert_eq!(w.len(), 1);
        assert!(
            w[0].contains("of the loaded ring is statically unstable at 5 of 7 speeds, Omega = 1, 3 to 6 rad/s"),
            "{}",
            w[0]
        );
        let unknown = Stability { omega: 7.0, contact_stiffness: Err("singular".into()) };
        assert!(!unknown.is_stable());
        let w = static_warnings(&[unknown], "");
        assert!(w.len() == 1 && w[0].contains("unknown") && w[0].contains("singular"), "{w:?}");
    }

    #[test]
    fn speed_runs() {
        let at = |v: &[usize]| v.iter().map(|&k| (k, 10.0 * k as f64)).collect::<Vec<_>>();
        assert_eq!(speed_list(&at(&[2])), "20");
        assert_eq!(speed_list(&at(&[2, 3])), "20, 30");
        assert_eq!(speed_list(&at(&[0, 2, 3, 4, 7, 8])), "0, 20 to 40, 70, 80");
    }
}
