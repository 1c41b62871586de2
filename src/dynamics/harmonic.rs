//! The frequency response of the ring computed by time integration: what the integrator (and an
//! FMU run, which adds its input treatment) gives for a harmonic base force, to compare with
//! the frequency-domain solve of [`crate::ring::frf`] (which the integrator approaches as
//! (omega dt)^2 -> 0: the average-acceleration rule's period error is (omega dt)^2 / 12).

use std::sync::Arc;

use faer::c64;

use super::integrator::{Integrator, Method};
use super::ring::{LinearRing, RingInputs};
use crate::error::{Error, Result};

/// Least-squares fit of y_k = Re(A e^{i omega t_k}) + c over samples (t_k, y_k): A, complex
/// amplitude (magnitude and phase of the cosine: y = |A| cos(omega t + arg A)).
pub fn fit_harmonic(t: &[f64], y: &[f64], omega: f64) -> Result<c64> {
    // Normal equations of y = a cos + b sin + c (3x3, symmetric).
    let mut n = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for (&tk, &yk) in t.iter().zip(y) {
        let phi = [(omega * tk).cos(), (omega * tk).sin(), 1.0];
        for i in 0..3 {
            r[i] += phi[i] * yk;
            for j in 0..3 {
                n[i][j] += phi[i] * phi[j];
            }
        }
    }
    // Gaussian elimination with partial pivoting.
    let mut m =
        [[n[0][0], n[0][1], n[0][2], r[0]], [n[1][0], n[1][1], n[1][2], r[1]], [n[2][0], n[2][1], n[2][2], r[2]]];
    for col in 0..3 {
        let p = (col..3).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs())).expect("rows");
        m.swap(col, p);
        if m[col][col].abs() <= 1e-300 {
            return Err(Error::Invalid("harmonic fit: too few samples for the frequency".into()));
        }
        let pivot = m[col];
        for row in m.iter_mut().skip(col + 1) {
            let f = row[col] / pivot[col];
            for (x, p) in row.iter_mut().zip(&pivot).skip(col) {
                *x -= f * p;
            }
        }
    }
    let mut x = [0.0; 3];
    for i in (0..3).rev() {
        x[i] = (m[i][3] - (i + 1..3).map(|j| m[i][j] * x[j]).sum::<f64>()) / m[i][i];
    }
    // a cos + b sin = Re((a - i b) e^{i omega t}).
    Ok(c64::new(x[0], -x[1]))
}

/// The steady-state hub forces (x, z) per unit harmonic base force, N/N, found by time
/// integration: `method` at step `dt` s drives the ring from rest with the exact signal
/// base force = cos(2 pi f t) in x (`along_x`) or z, reached at the end of every step
/// ([`Integrator::advance`]) for `duration` s; the last `fit` s (rounded down to whole periods)
/// are fitted by [`fit_harmonic`]. The transient must have decayed by then (damping).
pub fn harmonic_response(
    sys: &Arc<LinearRing>,
    method: Method,
    dt: f64,
    f_hz: f64,
    duration: f64,
    fit: f64,
    along_x: bool,
) -> Result<[c64; 2]> {
    if !(f_hz.is_finite() && f_hz > 0.0) {
        return Err(Error::Invalid(format!("frequency {f_hz} Hz must be > 0 for a time-domain response")));
    }
    if !(dt.is_finite() && dt > 0.0 && duration.is_finite() && fit > 0.0 && fit <= duration) {
        return Err(Error::Invalid(format!(
            "time-domain response: step {dt} s, duration {duration} s, fit window {fit} s must satisfy \
             0 < step, 0 < fit <= duration"
        )));
    }
    let omega = 2.0 * std::f64::consts::PI * f_hz;
    let steps = (duration / dt).round() as usize;
    let per_period = 1.0 / (f_hz * dt);
    let fit_steps = (((fit / dt) / per_period).floor() * per_period).round() as usize;
    if fit_steps < 3 || fit_steps > steps {
        return Err(Error::Invalid(format!(
            "time-domain response at {f_hz} Hz: the fit window of {fit} s holds no whole period"
        )));
    }
    let drive = |t: f64| {
        let x = (omega * t).cos();
        if along_x {
            RingInputs { base_fx: x, ..RingInputs::default() }
        } else {
            RingInputs { base_fz: x, ..RingInputs::default() }
        }
    };
    let mut it = Integrator::new(sys.clone(), method, dt, drive(0.0), 0.0)?;
    let hub0 = it.outputs();
    let (mut t, mut fx, mut fz) = (Vec::new(), Vec::new(), Vec::new());
    for k in 1..=steps {
        let tk = k as f64 * dt;
        it.advance(dt, &drive(tk))?;
        if k > steps - fit_steps {
            let o = it.outputs();
            t.push(tk);
            fx.push(o.hub_fx - hub0.hub_fx);
            fz.push(o.hub_fz - hub0.hub_fz);
        }
    }
    Ok([fit_harmonic(&t, &fx, omega)?, fit_harmonic(&t, &fz, omega)?])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_recovers_a_sampled_cosine() {
        let omega = 2.0 * std::f64::consts::PI * 37.0;
        let t: Vec<f64> = (0..400).map(|k| k as f64 * 1e-4).collect();
        let y: Vec<f64> = t.iter().map(|t| 3.0 * (omega * t - 0.7).cos() + 5.0).collect();
        let a = fit_harmonic(&t, &y, omega).unwrap();
        // Exact fit, round-off only: measured 2.2e-15 and 1.1e-15; bounds 2e-14.
        assert!((a.norm() - 3.0).abs() < 2e-14 && (a.arg() + 0.7).abs() < 2e-14, "{a:?}");
    }
}
