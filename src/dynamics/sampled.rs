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

use super::integrator::InputPath;
use super::system::Signals;
use crate::error::{Error, Result};

/// A given first derivative that moved the previous value onto the current one within this
/// fraction of the increment (plus the round-off of the values, 8 ulp) is taken for a secant
/// slope.
const SECANT_MATCH: f64 = 1e-6;

/// A step shorter than this fraction of the interval before it does not count as an interval
/// of its own for the extrapolation.
const VANISHING: f64 = 1e-3;

/// Most input signals of a system (checked when [`InputSamples::path`] is compiled for it): a
/// step's input path is built on the stack, without allocation.
const MAX_SIGNALS: usize = 8;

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

/// Time derivatives of the inputs given at a communication point, one per signal in the order
/// of [`Signals::NAMES`] (`None`: not given).
pub type Given = [Option<f64>];

/// The inputs' recent samples.
#[derive(Clone, Debug, PartialEq)]
pub struct InputSamples<I: Signals> {
    /// The previous samples (time, values), most recent first; at most three (two that give
    /// intervals, and one that may stand a vanishing interval before the current sample).
    past: Vec<(f64, I)>,
    /// The first derivatives given with the most recent sample (NaN where none was given), one
    /// per signal.
    past_d1: Vec<f64>,
}

impl<I: Signals> Default for InputSamples<I> {
    /// No samples yet.
    fn default() -> Self {
        InputSamples { past: Vec::new(), past_d1: vec![f64::NAN; I::NAMES.len()] }
    }
}

impl<I: Signals> InputSamples<I> {
    /// The most samples kept.
    pub const KEPT: usize = 3;

    /// The path over the step of h seconds from the sample `value` at time `t`, with the
    /// derivatives `d1`, `d2` given there (one entry per signal).
    pub fn path(&self, t: f64, value: &I, d1: &Given, d2: &Given, h: f64, how: Extrapolation) -> InputPath<I> {
        let n = const {
            assert!(I::NAMES.len() <= MAX_SIGNALS, "at most MAX_SIGNALS input signals");
            I::NAMES.len()
        };
        assert!(d1.len() == n && d2.len() == n, "one derivative (or None) per input signal");
        // Intervals back to the previous samples and their values, the first `known` of `back`
        // (only samples strictly in the past count; a sample a vanishing interval ago stands for
        // this one, see `usable`). Every entry is initialised: no branch reads an absent one.
        let mut back = [(0.0, *value); 2];
        let mut known = 0;
        let mut t_prev = t;
        for (slot, (tp, xp)) in back.iter_mut().zip(self.usable(t)) {
            if tp.partial_cmp(&t_prev) != Some(std::cmp::Ordering::Less) {
                break;
            }
            *slot = (t_prev - tp, *xp);
            t_prev = *tp;
            known += 1;
        }
        let [(h1, x1), (h2, x2)] = back;
        // The path's first and second derivatives of signal k.
        let rates = |k: usize| -> (f64, f64) {
            let x = value.get(k);
            if d1[k].is_some() || d2[k].is_some() {
                let c1 = d1[k].unwrap_or(0.0);
                let c2 = match (d2[k], d1[k]) {
                    (Some(g), _) => g,
                    (None, Some(g)) if known >= 1 && self.past_d1[k].is_finite() => {
                        let (g1, x1) = (self.past_d1[k], x1.get(k));
                        // A master interpolating between samples it knows (fmpy's input tables,
                        // a Gauss-Seidel master) gives the secant slope, which carried the
                        // previous value exactly onto this one: its line is the path.
                        let miss = x1 + g1 * h1 - x;
                        let round_off = 8.0 * f64::EPSILON * (x.abs() + x1.abs());
                        if miss.abs() <= SECANT_MATCH * (g1 * h1).abs() + round_off {
                            0.0
                        } else {
                            (g - g1) / h1.max(h)
                        }
                    }
                    _ => 0.0,
                };
                return (c1, c2);
            }
            let (mut c1, mut c2) = (0.0, 0.0);
            match how {
                Extrapolation::Quadratic if known == 2 => {
                    // Newton's form through (t - h1 - h2, t - h1, t): x + s tau + c tau (tau + h1) / 2.
                    let slope = (x - x1.get(k)) / h1;
                    let curvature = 2.0 * (slope - (x1.get(k) - x2.get(k)) / h2) / (h1 + h2);
                    // (Steps equal to the last intervals up to a master clock's round-off
                    // count as equal.)
                    if h <= h1.min(h2) * (1.0 + 1e-9) {
                        // The parabola itself: its rate at t, and its second derivative.
                        (c1, c2) = (slope + 0.5 * curvature * h1, curvature);
                    } else {
                        // Followed over at most the shortest interval, then spread as a constant
                        // slope over the longer step.
                        let tau = h1.min(h2);
                        c1 = (slope * tau + 0.5 * curvature * tau * (tau + h1)) / h;
                    }
                }
                Extrapolation::Linear | Extrapolation::Quadratic if known >= 1 => {
                    c1 = (x - x1.get(k)) / h1 * h.min(h1) / h;
                }
                _ => {}
            }
            if c1.is_finite() && c2.is_finite() { (c1, c2) } else { (0.0, 0.0) }
        };
        let mut second = [0.0; MAX_SIGNALS];
        let d1 = I::from_fn(|k| {
            let (c1, c2) = rates(k);
            second[k] = c2;
            c1
        });
        InputPath { value: *value, d1, d2: I::from_fn(|k| second[k]) }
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
    fn usable(&self, t: f64) -> &[(f64, I)] {
        match self.past.as_slice() {
            [(t1, _), (t2, _), ..] if t - t1 < VANISHING * (t1 - t2) => &self.past[1..],
            all => all,
        }
    }

    /// Records the sample at `t` (after the step from it succeeded); it replaces the most
    /// recent one if that is a vanishing interval ago (see `usable`).
    pub fn record(&mut self, t: f64, value: &I, d1: &Given) {
        assert_eq!(d1.len(), I::NAMES.len(), "one derivative (or None) per input signal");
        if self.usable(t).len() < self.past.len() {
            self.past.remove(0);
        }
        self.past.insert(0, (t, *value));
        self.past.truncate(Self::KEPT);
        self.past_d1.clear();
        self.past_d1.extend(d1.iter().map(|g| g.unwrap_or(f64::NAN)));
    }

    /// The previous samples (time, values), most recent first (at most three).
    pub fn past(&self) -> &[(f64, I)] {
        &self.past
    }

    /// The first derivatives given with the most recent sample, one per signal (NaN where none
    /// was given, and before the first sample).
    pub fn past_derivatives(&self) -> &[f64] {
        &self.past_d1
    }

    /// The samples from [`InputSamples::past`] and [`InputSamples::past_derivatives`] (to
    /// restore a saved state): at most three samples, one derivative per signal.
    pub fn from_parts(past: Vec<(f64, I)>, past_derivatives: Vec<f64>) -> Result<Self> {
        if past.len() > Self::KEPT {
            return Err(Error::Invalid(format!(
                "input samples: {} saved, at most {} expected",
                past.len(),
                Self::KEPT
            )));
        }
        if past_derivatives.len() != I::NAMES.len() {
            return Err(Error::Invalid(format!(
                "input samples: {} derivatives saved, {} expected (one per input signal)",
                past_derivatives.len(),
                I::NAMES.len()
            )));
        }
        Ok(InputSamples { past, past_d1: past_derivatives })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::dynamics::RingInputs;

    fn z(v: f64) -> RingInputs {
        RingInputs { base_fz: v, ..RingInputs::default() }
    }

    const NONE: [Option<f64>; 5] = [None; 5];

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
    fn parts_round_trip() {
        let mut s = InputSamples::default();
        let mut d1 = NONE;
        d1[3] = Some(-0.25);
        s.record(0.5, &z(1.5), &d1);
        s.record(0.75, &RingInputs::from_fn(|k| (k + 1) as f64), &d1);
        let back = InputSamples::from_parts(s.past().to_vec(), s.past_derivatives().to_vec()).unwrap();
        assert_eq!(back.past, s.past);
        assert_eq!(
            back.past_d1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            s.past_d1.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        let four = vec![(0.0, z(0.0)); 4];
        assert!(
            InputSamples::from_parts(four, s.past_derivatives().to_vec()).unwrap_err().to_string().contains("4 saved")
        );
        assert!(InputSamples::<RingInputs>::from_parts(Vec::new(), vec![0.0; 6]).is_err());
    }
}
