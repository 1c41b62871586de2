//! The tiny-step scenario (issue 11) for any system, shared by the ring's tests (`tests/dynamics.rs`)
//! and the quarter car's (`vehicle/tests/quarter_car.rs`).

use std::sync::Arc;

use ringtire::dynamics::{Integrator, LinearSystem, Method};

/// The issue-11 scenario at the integrator: 400 steps of 1e-4 s (the inputs `before` from step
/// 100, zero inputs until then), optionally a change of the inputs, one step of `tiny` s (none if
/// `tiny` is None), then 200 steps of 1e-4 s with the inputs held. Returns the outputs of the 200
/// steps.
pub fn tiny_step_run<S: LinearSystem>(
    sys: &Arc<S>,
    method: Method,
    before: S::Inputs,
    change: S::Inputs,
    tiny: Option<f64>,
    out: impl Fn(&Integrator<S>) -> f64,
) -> Vec<f64> {
    let zero = S::Inputs::default();
    let mut it = Integrator::new(sys.clone(), method, 1e-4, zero, 0.0).unwrap();
    for k in 0..400 {
        it.advance(1e-4, &if k >= 100 { before } else { zero }).unwrap();
    }
    if let Some(h) = tiny {
        it.advance(h, &change).unwrap();
        assert!(out(&it).is_finite());
    }
    (0..200)
        .map(|_| {
            it.advance(1e-4, &change).unwrap();
            out(&it)
        })
        .collect()
}

pub fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

pub const TINY_STEPS: [f64; 4] = [1e-12, 5.7e-15, 1e-16, 5e-324];

/// Half a step of the response to a change: max over k of |r_{k+1} - r_k| / 2 with r the
/// difference of the runs with and without the change. A change that lands within a vanishing
/// step instead of being ramped over the next step arrives on average half a step earlier.
pub fn half_step_of_the_response(changed: &[f64], plain: &[f64]) -> f64 {
    let r: Vec<f64> = changed.iter().zip(plain).map(|(a, b)| a - b).collect();
    r.windows(2).fold(0.0f64, |m, w| m.max(0.5 * (w[1] - w[0]).abs()))
}
