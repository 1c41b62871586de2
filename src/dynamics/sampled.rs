//! Inputs known at communication points only (FMI Co-Simulation): the path over the next step
//! from the value at its start, the time derivatives a master may give there, and the previous
//! samples.
//!
//! The value given at t_n is the input at t_n. Over the step to t_n + h the input is continued
//! per component, by the first of:
//! 1. the derivatives given at t_n: x(tau) = x_n + x'_n tau + x''_n tau^2 / 2; without x''_n,
//!    the second derivative is the change of the given first derivatives since the previous
//!    sample, (x'_n - x'_{n-1}) / max(h_{n-1}, h) (third-order accurate for true derivatives; 0
//!    without x'_{n-1}), except when x'_{n-1} was a secant slope (x_{n-1} + x'_{n-1} h_{n-1} =
//!    x_n: a master interpolating linearly between samples it knows, as fmpy does with an input
//!    table), whose line is then followed (x'' = 0);
//! 2. the [`Extrapolation`] from the values at t_n, t_{n-1}, t_{n-2}: the line through the last
//!    two, or the parabola through the last three (itself, with its rate and curvature at t_n,
//!    while h is no longer than the last intervals; over a longer step, followed over the
//!    shortest of them and then spread as a constant slope).
//!
//! The analysis behind the choice (for the average-acceleration Newmark rule with one internal
//! step per communication step, which sees the forcing of a step only through the mean
//! (f_n+ + f_{n+1}-) / 2 of its end values; theta = omega h): with the end value p_{n+1} =
//! P(z^-1) x_n, the response relative to the exact signal's is (1 + P) / (1 + z), z = e^{i theta}.
//! - held, P = 1: 2 / (1 + z), the sample-and-hold delay h / 2 (phase -theta / 2) and amplitude
//!   1 / cos(theta / 2) (+0.61 % at 350 Hz for h = 1e-4 s); no overshoot;
//! - linear, P = 1 + nabla: phase -theta^3 / 4, amplitude 1 + theta^2 / 2 (+2.4 % at 350 Hz);
//!   100 % overshoot of a step;
//! - quadratic, P = 1 + nabla + nabla^2 (nabla x_n = x_n - x_{n-1}): 1 + i theta^3 / 2, phase
//!   +0.30 deg and amplitude +0.1 % at 350 Hz; a step overshoots by 200 % at the end of the
//!   first step and undershoots to 0 at the end of the second.
//!
//! In a coupled co-simulation the delay of holding feeds energy into the loop (an undamped
//! tyre on the quarter car goes unstable); both extrapolations keep it stable, the quadratic one
//! with the smaller error (figures in the README).

use crate::dynamics::{InputPath, Inputs};
use crate::error::{Error, Result};

/// A given first derivative that moved the previous value onto the current one within this
/// fraction of the increment (plus the round-off of the values, 8 ulp) is taken for a secant
/// slope.
const SECANT_MATCH: f64 = 1e-6;

/// A step shorter than this fraction of the interval before it does not count as an interval
/// of its own for the extrapolation.
const VANISHING: f64 = 1e-3;

/// How an input without derivatives is continued over a step (see the module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Extrapolation {
    /// Held at its value: no overshoot, the sample-and-hold delay h / 2.
    Hold,
    /// The line through the last two samples.
    Linear,
    /// The parabola through the last three samples (the default: phase-accurate and stable in
    /// coupled co-simulation; overshoots steps).
    #[default]
    Quadratic,
}

impl Extrapolation {
    /// The integer code of the default (what an FMU's parameter starts at).
    pub const DEFAULT_CODE: i32 = 3;
    /// The largest code.
    pub const MAX_CODE: i32 = 3;
    /// What the codes mean (for parameter tables).
    pub const DESCRIPTION: &'static str = "How an input set without derivatives is continued over a step from its \
         value at the step's start (the value set before fmi2DoStep(t, h) is the input at t): 1 held (no overshoot; \
         sample-and-hold delay h/2, phase lag omega h/2), 2 linear through the last two values, 3 quadratic through \
         the last three (phase-accurate; a step in the input overshoots by 200 % over the next step). Each \
         extrapolates over at most the shortest of the last intervals. Derivatives set with \
         fmi2SetRealInputDerivatives take precedence";

    /// The parameter `inputExtrapolation` = `code`, or an error that names it and the range.
    pub fn from_parameter(code: i32) -> Result<Self> {
        Self::from_code(code).ok_or_else(|| {
            Error::Invalid(format!(
                "parameter `inputExtrapolation` = {code} is outside the allowed range [1, {}]",
                Self::MAX_CODE
            ))
        })
    }

    /// From the FMU's integer code: 1 hold, 2 linear, 3 quadratic.
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            1 => Some(Extrapolation::Hold),
            2 => Some(Extrapolation::Linear),
            3 => Some(Extrapolation::Quadratic),
            _ => None,
        }
    }
}

/// Time derivatives of the inputs given at a communication point, per component in the order
/// of [`Inputs::to_array`] (`None`: not given).
pub type Given = [Option<f64>; 6];

/// The inputs' recent samples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InputSamples {
    /// The previous samples (time, values), most recent first; at most three (two that give
    /// intervals, and one that may stand a vanishing interval before the current sample).
    past: Vec<(f64, Inputs)>,
    /// The first derivatives given with the most recent sample (NaN where none was given).
    past_d1: [f64; 6],
}

impl InputSamples {
    /// The path over the step of h seconds from the sample `value` at time `t`, with the
    /// derivatives `d1`, `d2` given there.
    pub fn path(&self, t: f64, value: &Inputs, d1: &Given, d2: &Given, h: f64, how: Extrapolation) -> InputPath {
        let x = value.to_array();
        // Intervals back to the previous samples (only samples strictly in the past count; a
        // sample a vanishing interval ago stands for this one, see `usable`).
        let mut back = [None, None];
        let mut t_prev = t;
        for (slot, (tp, xp)) in back.iter_mut().zip(self.usable(t)) {
            if tp.partial_cmp(&t_prev) != Some(std::cmp::Ordering::Less) {
                break;
            }
            *slot = Some((t_prev - tp, xp.to_array()));
            t_prev = *tp;
        }
        let mut c1 = [0.0; 6];
        let mut c2 = [0.0; 6];
        for k in 0..6 {
            if d1[k].is_some() || d2[k].is_some() {
                c1[k] = d1[k].unwrap_or(0.0);
                c2[k] = match (d2[k], d1[k], back[0]) {
                    (Some(g), _, _) => g,
                    (None, Some(g), Some((h1, x1))) if self.past_d1[k].is_finite() => {
                        let g1 = self.past_d1[k];
                        // A master interpolating between samples it knows (fmpy's input tables,
                        // a Gauss-Seidel master) gives the secant slope, which carried the
                        // previous value exactly onto this one: its line is the path.
                        let miss = x1[k] + g1 * h1 - x[k];
                        let round_off = 8.0 * f64::EPSILON * (x[k].abs() + x1[k].abs());
                        if miss.abs() <= SECANT_MATCH * (g1 * h1).abs() + round_off {
                            0.0
                        } else {
                            (g - g1) / h1.max(h)
                        }
                    }
                    _ => 0.0,
                };
                continue;
            }
            match (how, back[0], back[1]) {
                (Extrapolation::Quadratic, Some((h1, x1)), Some((h2, x2))) => {
                    // Newton's form through (t - h1 - h2, t - h1, t): x + s tau + c tau (tau + h1) / 2.
                    let slope = (x[k] - x1[k]) / h1;
                    let curvature = 2.0 * (slope - (x1[k] - x2[k]) / h2) / (h1 + h2);
                    // (Steps equal to the last intervals up to a master clock's round-off
                    // count as equal.)
                    if h <= h1.min(h2) * (1.0 + 1e-9) {
                        // The parabola itself: its rate at t, and its second derivative.
                        (c1[k], c2[k]) = (slope + 0.5 * curvature * h1, curvature);
                    } else {
                        // Followed over at most the shortest interval, then spread as a constant
                        // slope over the longer step.
                        let tau = h1.min(h2);
                        c1[k] = (slope * tau + 0.5 * curvature * tau * (tau + h1)) / h;
                    }
                }
                (Extrapolation::Linear | Extrapolation::Quadratic, Some((h1, x1)), _) => {
                    c1[k] = (x[k] - x1[k]) / h1 * h.min(h1) / h;
                }
                _ => {}
            }
            if !(c1[k].is_finite() && c2[k].is_finite()) {
                (c1[k], c2[k]) = (0.0, 0.0);
            }
        }
        InputPath { value: *value, d1: Inputs::from_array(c1), d2: Inputs::from_array(c2) }
    }

    /// The interval from the most recent sample to `t`, if there is one before `t`.
    pub fn since_last(&self, t: f64) -> Option<f64> {
        self.past.first().map(|(tp, _)| t - tp).filter(|h| *h > 0.0)
    }

    /// The previous samples that give intervals for the extrapolation: all of them, except the
    /// most recent when `t` follows it by less than [`VANISHING`] of the interval before it
    /// (a master's clock ending with a step of 1e-14 s): the current sample then takes its
    /// place, so that the extrapolation keeps its interval instead of shrinking to the
    /// vanishing one.
    fn usable(&self, t: f64) -> &[(f64, Inputs)] {
        match self.past.as_slice() {
            [(t1, _), (t2, _), ..] if t - t1 < VANISHING * (t1 - t2) => &self.past[1..],
            all => all,
        }
    }

    /// Records the sample at `t` (after the step from it succeeded); it replaces the most
    /// recent one if that is a vanishing interval ago (see `usable`).
    pub fn record(&mut self, t: f64, value: &Inputs, d1: &Given) {
        if self.usable(t).len() < self.past.len() {
            self.past.remove(0);
        }
        self.past.insert(0, (t, *value));
        self.past.truncate(3);
        self.past_d1 = std::array::from_fn(|k| d1[k].unwrap_or(f64::NAN));
    }

    /// Appends the samples as little-endian bytes (bit patterns preserved).
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.push(self.past.len() as u8);
        for (t, x) in &self.past {
            for v in std::iter::once(*t).chain(x.to_array()) {
                out.extend_from_slice(&v.to_bits().to_le_bytes());
            }
        }
        for v in self.past_d1 {
            out.extend_from_slice(&v.to_bits().to_le_bytes());
        }
    }

    /// The inverse of [`InputSamples::encode`]: the samples and the number of bytes read.
    pub fn decode(bytes: &[u8]) -> Result<(Self, usize)> {
        let bad = || Error::Invalid("input samples truncated or malformed".into());
        let n = *bytes.first().ok_or_else(bad)? as usize;
        if n > 3 {
            return Err(Error::Invalid(format!("input samples: {n} saved, at most 3 expected")));
        }
        let len = 1 + 8 * (7 * n + 6);
        let body = bytes.get(1..len).ok_or_else(bad)?;
        let f = |i: usize| f64::from_bits(u64::from_le_bytes(body[8 * i..8 * i + 8].try_into().expect("8 bytes")));
        let past = (0..n).map(|j| (f(7 * j), Inputs::from_array(std::array::from_fn(|k| f(7 * j + 1 + k))))).collect();
        let past_d1 = std::array::from_fn(|k| f(7 * n + k));
        Ok((InputSamples { past, past_d1 }, len))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn z(v: f64) -> Inputs {
        Inputs { base_fz: v, ..Inputs::default() }
    }

    const NONE: Given = [None; 6];

    /// The extrapolations reproduce the polynomials they are exact for: a constant (hold), a
    /// line (linear), a parabola (quadratic).
    #[test]
    fn extrapolations_follow_their_polynomials() {
        let h = 0.1;
        let x = |t: f64| 2.0 + 3.0 * t + 5.0 * t * t;
        let line = |t: f64| 2.0 + 3.0 * t;
        for (f, how, exact) in [
            (&x as &dyn Fn(f64) -> f64, Extrapolation::Hold, false),
            (&line, Extrapolation::Linear, true),
            (&x, Extrapolation::Quadratic, true),
        ] {
            let mut s = InputSamples::default();
            s.record(0.0, &z(f(0.0)), &NONE);
            s.record(h, &z(f(h)), &NONE);
            let t = 2.0 * h;
            let end = s.path(t, &z(f(t)), &NONE, &NONE, h, how).at(h).base_fz;
            let want = if exact { f(t + h) } else { f(t) };
            // Exact up to round-off (measured 1.3e-15).
            assert!((end - want).abs() < 1e-14, "{how:?}: {end} vs {want}");
        }
    }

    /// A unit step overshoots by the documented amounts over the next two steps.
    #[test]
    fn step_overshoot() {
        for (how, ends) in [
            (Extrapolation::Hold, [1.0, 1.0, 1.0]),
            (Extrapolation::Linear, [2.0, 1.0, 1.0]),
            (Extrapolation::Quadratic, [3.0, 0.0, 1.0]),
        ] {
            let mut s = InputSamples::default();
            s.record(0.0, &z(0.0), &NONE);
            s.record(1.0, &z(0.0), &NONE);
            for (j, want) in ends.iter().enumerate() {
                let t = 2.0 + j as f64;
                let end = s.path(t, &z(1.0), &NONE, &NONE, 1.0, how).at(1.0).base_fz;
                assert!((end - want).abs() < 1e-14, "{how:?} step {j}: {end}");
                s.record(t, &z(1.0), &NONE);
            }
        }
    }

    /// Given derivatives win over the extrapolation; without x'' the change of x' gives it.
    #[test]
    fn derivatives_are_used() {
        let mut s = InputSamples::default();
        let mut d1 = NONE;
        d1[1] = Some(4.0);
        s.record(0.0, &z(1.0), &d1);
        d1[1] = Some(6.0);
        // (1 + 4 * 0.5 = 3 != 3.5: not a secant.)
        let p = s.path(0.5, &z(3.5), &d1, &NONE, 0.5, Extrapolation::Linear);
        assert_eq!((p.d1.base_fz, p.d2.base_fz), (6.0, 4.0));
        let mut d2 = NONE;
        d2[1] = Some(-1.0);
        let p = s.path(0.5, &z(3.5), &d1, &d2, 0.5, Extrapolation::Linear);
        assert_eq!(p.d2.base_fz, -1.0);
    }

    /// Secant slopes (each carries its value onto the next) give straight lines; true
    /// derivatives of a parabola give the parabola.
    #[test]
    fn secants_and_true_derivatives() {
        let x = |t: f64| 1.0 + 2.0 * t + 3.0 * t * t;
        let dx = |t: f64| 2.0 + 6.0 * t;
        let h = 0.1;
        let mut d = NONE;
        // Secants.
        let mut s = InputSamples::default();
        d[1] = Some((x(h) - x(0.0)) / h);
        s.record(0.0, &z(x(0.0)), &d);
        d[1] = Some((x(2.0 * h) - x(h)) / h);
        let p = s.path(h, &z(x(h)), &d, &NONE, h, Extrapolation::Hold);
        assert!((p.at(h).base_fz - x(2.0 * h)).abs() < 1e-14);
        // True derivatives: the quadratic is exact.
        let mut s = InputSamples::default();
        d[1] = Some(dx(0.0));
        s.record(0.0, &z(x(0.0)), &d);
        d[1] = Some(dx(h));
        let p = s.path(h, &z(x(h)), &d, &NONE, h, Extrapolation::Hold);
        assert!((p.at(h).base_fz - x(2.0 * h)).abs() < 1e-14, "{}", p.at(h).base_fz - x(2.0 * h));
    }

    /// A previous interval much shorter than the step does not amplify: the line is followed
    /// over at most that interval.
    #[test]
    fn short_previous_intervals_do_not_amplify() {
        let mut s = InputSamples::default();
        s.record(1.0 - 1e-12, &z(0.0), &NONE);
        let p = s.path(1.0, &z(1.0), &NONE, &NONE, 1e-3, Extrapolation::Linear);
        assert!((p.at(1e-3).base_fz - 2.0).abs() < 1e-14);
        // A jump within a vanishing interval two samples back: the parabola is followed over
        // that interval's length only, so the offset stays within the jump (1), as after a
        // step over equal intervals (not 1 / 1e-12).
        s.record(1.0, &z(1.0), &NONE);
        let p = s.path(1.1, &z(1.0), &NONE, &NONE, 0.1, Extrapolation::Quadratic);
        assert!((p.at(0.1).base_fz - 1.0).abs() <= 1.0 + 1e-9, "{}", p.at(0.1).base_fz);
    }

    /// A vanishing step (a master's clock ending 1e-14 s short of a point) does not shrink the
    /// extrapolation: the sample after it stands for the one before.
    #[test]
    fn a_vanishing_step_keeps_the_extrapolation() {
        let h = 0.1;
        let x = |t: f64| 1.0 + 2.0 * t + 4.0 * t * t;
        let mut s = InputSamples::default();
        for k in 0..3 {
            s.record(k as f64 * h, &z(x(k as f64 * h)), &NONE);
        }
        // The clock reaches 3 h - 1e-14, then steps 1e-14 to 3 h.
        let short = 3.0 * h - 1e-14;
        s.record(short, &z(x(short)), &NONE);
        let t = 3.0 * h;
        let end = s.path(t, &z(x(t)), &NONE, &NONE, h, Extrapolation::Quadratic).at(h).base_fz;
        // Measured 4.4e-16 (one ulp); bound 4e-15.
        assert!((end - x(t + h)).abs() < 4e-15, "{end} vs {}", x(t + h));
        // Recorded, it replaces the sample 1e-14 s before it.
        s.record(t, &z(x(t)), &NONE);
        assert_eq!(s.past.iter().map(|p| p.0).collect::<Vec<_>>(), vec![t, 2.0 * h, h]);
    }

    #[test]
    fn encoding_round_trips() {
        let mut s = InputSamples::default();
        let mut d1 = NONE;
        d1[3] = Some(-0.25);
        s.record(0.5, &z(1.5), &d1);
        s.record(0.75, &Inputs::from_array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]), &d1);
        let mut b = Vec::new();
        s.encode(&mut b);
        let (back, used) = InputSamples::decode(&b).unwrap();
        assert_eq!(used, b.len());
        assert_eq!(back.past, s.past);
        assert_eq!(back.past_d1.map(f64::to_bits), s.past_d1.map(f64::to_bits));
        assert!(InputSamples::decode(&b[..b.len() - 1]).is_err());
    }
}
