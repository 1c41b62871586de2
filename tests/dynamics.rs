//! Acceptance tests of the time integrator (issue 3). Run with `cargo test --release`.

use std::f64::consts::PI;
use std::sync::Arc;

use faer::c64;
use ringtire::dynamics::{
    Contact, InputPath, Integrator, IntegratorState, LinearRing, LinearSystem, Method, Rayleigh, RingInputs, Signals,
};
use ringtire::ring::frame;
use ringtire::{Base, Damping, NewtonOptions, Ring, RingParams, Scheme};

#[path = "support/tiny_steps.rs"]
mod tiny_steps;
use tiny_steps::{TINY_STEPS, half_step_of_the_response, max_difference, tiny_step_run};

fn system(params: RingParams, rayleigh: Rayleigh) -> Arc<LinearRing> {
    let ring = Ring::new(params, Scheme::Staggered).unwrap();
    let st = ring.stationary(&NewtonOptions::default()).unwrap();
    Arc::new(LinearRing::new(ring.linearise(&st), rayleigh).unwrap())
}

fn unloaded() -> RingParams {
    RingParams { F: 0.0, ..RingParams::paper_load_case() }
}

const LIGHT: Rayleigh = Rayleigh { alpha_m: 10.0, beta_k: 2e-5 };

fn zero() -> RingInputs {
    RingInputs::default()
}

#[test]
fn energy_is_conserved_through_step_size_changes() {
    let sys = system(unloaded(), Rayleigh::default());
    let modes = sys.matrices.modes(6, Base::Free).unwrap();
    let mode = modes.iter().find(|m| m.wave_number == 2).unwrap();
    // Release from the real part of the mode shape, scaled to 1 mm.
    let u0: Vec<f64> = mode.shape.iter().map(|z| 1e-3 * z.re).collect();
    let mut it = Integrator::new(sys.clone(), Method::default(), 1.0, zero(), 0.0).unwrap();
    it.set_motion(&u0, &vec![0.0; u0.len()]).unwrap();
    let e0 = it.outputs().energy;
    assert!(e0 > 0.0);
    let mut worst: f64 = 0.0;
    for (count, dt) in [(3000, 1e-4), (4000, 5e-5), (3000, 2e-4)] {
        for _ in 0..count {
            it.advance(dt, &zero()).unwrap();
            worst = worst.max((it.outputs().energy - e0).abs() / e0);
        }
    }
    assert_eq!(it.cached_factorisations(), 3);
    println!("energy drift over 10^4 steps with two step-size changes: {worst:.2e}");
    // Round-off over 10^4 steps: measured 8.2e-13; bound 5e-12.
    assert!(worst < 5e-12, "relative energy drift {worst:e}");
}

/// Times of upward zero crossings of a sampled signal (linear interpolation).
fn crossings(t: &[f64], y: &[f64]) -> Vec<f64> {
    (1..y.len())
        .filter(|&k| y[k - 1] < 0.0 && y[k] >= 0.0)
        .map(|k| t[k - 1] + (t[k] - t[k - 1]) * (-y[k - 1]) / (y[k] - y[k - 1]))
        .collect()
}

#[test]
fn free_vibration_has_the_trapezoidal_period_elongation() {
    let sys = system(RingParams::paper_load_case(), Rayleigh::default());
    let modes = sys.matrices.modes(10, Base::Free).unwrap();
    for mode in [&modes[0], &modes[6]] {
        let omega = 2.0 * PI * mode.frequency_hz;
        let dt = 0.11 / omega;
        let lambda = c64::new(mode.growth_rate, omega);
        // Real motion of the complex mode: u = Re(phi e^{lambda t}), v = Re(lambda phi e^{lambda t}).
        let u0: Vec<f64> = mode.shape.iter().map(|z| 1e-3 * z.re).collect();
        let v0: Vec<f64> = mode.shape.iter().map(|z| 1e-3 * (lambda * z).re).collect();
        let dof = (0..u0.len()).max_by(|&a, &b| mode.shape[a].norm().total_cmp(&mode.shape[b].norm())).unwrap();
        let mut it = Integrator::new(sys.clone(), Method::default(), dt, zero(), 0.0).unwrap();
        it.set_motion(&u0, &v0).unwrap();
        let periods = 60.0;
        let steps = (periods * 2.0 * PI / omega / dt) as usize;
        let (mut t, mut y) = (vec![0.0], vec![u0[dof]]);
        for k in 1..=steps {
            it.advance(dt, &zero()).unwrap();
            t.push(k as f64 * dt);
            y.push(it.state().u[dof]);
        }
        let c = crossings(&t, &y);
        let f_measured = (c.len() - 1) as f64 / (c[c.len() - 1] - c[0]);
        let elongation = (omega * dt).powi(2) / 12.0;
        // Exact discrete frequency of the trapezoidal rule: (2 / dt) atan(omega dt / 2).
        let f_trapezoidal = 2.0 / dt * (0.5 * omega * dt).atan() / (2.0 * PI);
        let shift = 1.0 - f_measured / mode.frequency_hz;
        println!(
            "{:.3} Hz mode (n = {}): measured {f_measured:.4} Hz, relative shift {shift:.3e}, (omega dt)^2/12 = {elongation:.3e}",
            mode.frequency_hz, mode.wave_number
        );
        // 1 - atan(x / 2) / (x / 2) = x^2 / 12 - x^4 / 80 + ..., x = omega dt: the next term is
        // 0.15 x^2 = 1.8e-3 of the first here (measured 1.7e-3 and 1.9e-3); bound 2x that term.
        let next_term = 0.15 * (omega * dt).powi(2);
        assert!((shift - elongation).abs() < 2.0 * next_term * elongation, "shift {shift} vs {elongation}");
        // Against the exact discrete frequency, the error is that of counting zero crossings
        // over 60 periods: measured 9.5e-5 of the elongation; bound 5e-4.
        assert!((f_measured - f_trapezoidal).abs() < 5e-4 * elongation * mode.frequency_hz);
    }
}

/// Complex amplitude H of y(t) ~ A Im(H e^{i w t}) by least squares on samples.
fn harmonic_fit(t: &[f64], y: &[f64], w: f64, amplitude: f64) -> c64 {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&ti, &yi) in t.iter().zip(y) {
        let (s, c) = (w * ti).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += yi * s;
        yc += yi * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    c64::new(a, b) / amplitude
}

/// Steady-state vertical hub force per unit vertical base force from a simulation.
fn simulated_transfer(sys: &Arc<LinearRing>, method: Method, f_hz: f64, dt: f64, duration: f64) -> c64 {
    let w = 2.0 * PI * f_hz;
    let amplitude = 100.0;
    let mut it = Integrator::new(sys.clone(), method, dt, zero(), 0.0).unwrap();
    let steps = (duration / dt).round() as usize;
    let fit_from = steps - ((10.0 / f_hz) / dt).round() as usize; // the last 10 periods
    let load = sys.matrices.ring.params().F;
    let (mut t, mut y) = (Vec::new(), Vec::new());
    let mut max_u: f64 = 0.0;
    for k in 1..=steps {
        let tk = k as f64 * dt;
        it.advance(dt, &RingInputs { base_fz: amplitude * (w * tk).sin(), ..zero() }).unwrap();
        max_u = max_u.max(it.state().u.iter().fold(0.0, |m, x| m.max(x.abs())));
        if k >= fit_from {
            t.push(tk);
            y.push(it.outputs().hub_fz - load);
        }
    }
    // Measured 1.9e-3 m (150 Hz) and 1.5e-3 m (50 Hz), the stationary deflection included.
    assert!(max_u.is_finite() && max_u < 1e-2, "bounded motion: max |u| = {max_u}");
    harmonic_fit(&t, &y, w, amplitude)
}

fn frf_zz(sys: &LinearRing, f_hz: f64) -> c64 {
    let d = Damping { alpha_m: sys.rayleigh.alpha_m, beta_k: sys.rayleigh.beta_k, loss_factor: 0.0 };
    sys.matrices.frf(&[f_hz], &d).unwrap()[0].zz()
}

#[test]
fn forced_response_at_150_hz_matches_the_frequency_response() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let h_sim = simulated_transfer(&sys, Method::default(), 150.0, 2e-5, 1.5);
    let h_frf = frf_zz(&sys, 150.0);
    let (amp_err, phase_err) = ((h_sim.norm() - h_frf.norm()) / h_frf.norm(), (h_sim / h_frf).arg());
    println!(
        "150 Hz: simulated {h_sim:.5}, FRF {h_frf:.5}: amplitude error {amp_err:.2e}, phase error {phase_err:.2e} rad"
    );
    // The trapezoidal rule's error is of the order of its period error (omega dt)^2 / 12 =
    // 3.0e-5 at 150 Hz with dt = 2e-5 s (measured 3.5e-5, and 1.9e-6 rad in phase): bounds 3x
    // the closed form and 5x the measured phase.
    let closed_form = (2.0 * PI * 150.0 * 2e-5f64).powi(2) / 12.0;
    assert!(amp_err.abs() < 3.0 * closed_form && phase_err.abs() < 1e-5, "{amp_err:e}, {phase_err:e}");
}

#[test]
fn large_steps_stay_bounded_and_accurate_at_50_hz() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let h_sim = simulated_transfer(&sys, Method::default(), 50.0, 1e-3, 3.0);
    let h_frf = frf_zz(&sys, 50.0);
    let amp_err = (h_sim.norm() - h_frf.norm()) / h_frf.norm();
    println!(
        "50 Hz with dt = 1 ms: simulated |H| {:.5}, FRF {:.5}: amplitude error {amp_err:.2e}",
        h_sim.norm(),
        h_frf.norm()
    );
    // Measured 6.95e-4, far below the period error (omega dt)^2 / 12 = 8.2e-3 of the resonant
    // part because the 50 Hz response is nearly quasi-static: bound 3x the measured value.
    assert!(amp_err.abs() < 2e-3, "{amp_err:e}");
}

#[test]
fn generalized_alpha_damps_grid_modes_and_keeps_the_audio_band() {
    // (a) Grid-scale content: alternating radial displacement on the unloaded ring.
    let sys = system(unloaded(), Rayleigh::default());
    let n = sys.dim();
    let u0: Vec<f64> =
        (0..n).map(|i| if i % 3 == 0 { 1e-6 * if (i / 3) % 2 == 0 { 1.0 } else { -1.0 } } else { 0.0 }).collect();
    let energy_after = |method: Method| {
        let mut it = Integrator::new(sys.clone(), method, 1e-4, zero(), 0.0).unwrap();
        it.set_motion(&u0, &vec![0.0; n]).unwrap();
        let e0 = it.outputs().energy;
        for _ in 0..50 {
            it.advance(1e-4, &zero()).unwrap();
        }
        it.outputs().energy / e0
    };
    let (e_newmark, e_alpha) =
        (energy_after(Method::default()), energy_after(Method::GeneralizedAlpha { rho_inf: 0.8 }));
    println!("grid-scale energy after 50 steps: Newmark {e_newmark:.3e}, generalised-alpha {e_alpha:.3e}");
    // Newmark conserves the energy to round-off (measured 8.9e-15; bound 1e-13);
    // generalised-alpha leaves 2.0e-4 of it (bound 1e-3).
    assert!((e_newmark - 1.0).abs() < 1e-13);
    assert!(e_alpha < 1e-3);
    // (b) 0-400 Hz response of the loaded ring to a smooth multi-tone base force.
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let run = |method: Method| {
        let dt = 1e-4;
        let mut it = Integrator::new(sys.clone(), method, dt, zero(), 0.0).unwrap();
        let load = sys.matrices.ring.params().F;
        (1..=2000)
            .map(|k| {
                let t = k as f64 * dt;
                let ramp = if t < 0.02 { (0.5 - 0.5 * (PI * t / 0.02).cos()).powi(2) } else { 1.0 };
                let f: f64 = [60.0, 180.0, 330.0, 395.0].iter().map(|fk| (2.0 * PI * fk * t).sin()).sum();
                it.advance(dt, &RingInputs { base_fz: 50.0 * ramp * f, ..zero() }).unwrap();
                it.outputs().hub_fz - load
            })
            .collect::<Vec<f64>>()
    };
    let (a, b) = (run(Method::default()), run(Method::GeneralizedAlpha { rho_inf: 0.8 }));
    let peak = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a.iter().zip(&b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    println!(
        "0-400 Hz hub force: peak {peak:.2} N, max Newmark - generalised-alpha difference {diff:.3} N ({:.3}%)",
        100.0 * diff / peak
    );
    // Measured 7.1e-4 of the peak; bound 3e-3.
    assert!(diff < 3e-3 * peak);
}

#[test]
fn a_static_hub_displacement_moves_the_free_ring_rigidly() {
    // Moving the wheel centre slowly by 1 mm up carries the (base-free) ring along: the
    // springs are not deflected, the hub force returns to the load and the base moves up 1 mm.
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let mut it = Integrator::new(sys.clone(), Method::default(), 1e-4, zero(), 0.0).unwrap();
    let dz = 1e-3;
    for k in 1..=500 {
        let s = (k as f64 / 500.0).min(1.0);
        it.advance(1e-3, &RingInputs { hub_z: dz * s * s * (3.0 - 2.0 * s), ..zero() }).unwrap();
    }
    for _ in 0..1500 {
        it.advance(1e-3, &RingInputs { hub_z: dz, ..zero() }).unwrap();
    }
    let out = it.outputs();
    let q = &sys.matrices.q_stationary;
    let load = sys.matrices.ring.params().F;
    println!("hub force {:.6e} N (load {load}), base u {:.6e} m (stationary {:.6e} m)", out.hub_fz, out.base_u, q[0]);
    // Round-off: measured 6.1e-13 and 1.1e-13 of the load, 3.5e-16 m; bounds about 5x.
    assert!((out.hub_fz - load).abs() < 3e-12 * load, "hub force {}", out.hub_fz);
    assert!(out.hub_fx.abs() < 5e-13 * load);
    assert!((out.base_u - (q[0] - dz)).abs() < 2e-15, "base u {}", out.base_u);
    // Carried along rigidly, the ring holds no vibration energy (the springs are not deflected):
    // the energy is quadratic in the round-off, so compare its square root with that of the
    // spring energy of dz (measured 1.0e-12; bound 1e-11).
    let spring_energy_if_measured_from_rest = 0.5 * sys.s_hub_zz() * dz * dz;
    let ratio = (out.energy / spring_energy_if_measured_from_rest).sqrt();
    assert!(ratio < 1e-11, "energy {} J", out.energy);
}

#[test]
fn sub_steps_and_the_factorisation_cache() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let target = RingInputs { base_fz: 100.0, hub_x: 1e-4, ..zero() };
    // One request of 1 ms with maxStep 0.1 ms ...
    let mut a = Integrator::new(sys.clone(), Method::default(), 1e-4, zero(), 0.0).unwrap();
    a.advance(1e-3, &target).unwrap();
    assert_eq!(a.factorisations(), 1);
    // ... equals ten requests of 0.1 ms along the same linear input ramp.
    let mut b = Integrator::new(sys.clone(), Method::default(), 1e-4, zero(), 0.0).unwrap();
    for j in 1..=10 {
        b.advance(1e-4, &RingInputs::lerp(&zero(), &target, j as f64 / 10.0)).unwrap();
    }
    let scale = a.state().u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a.state().u.iter().zip(&b.state().u).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    // Measured 0 (the same arithmetic); bound: round-off.
    assert!(diff <= 1e-14 * scale, "sub-stepped {diff} vs scale {scale}");
    // Ten additions of 1e-4 are within ten ulp of 1e-3 (measured 0 and 2.2e-19).
    assert!((a.time() - 1e-3).abs() < 1e-18 && (b.time() - 1e-3).abs() < 3e-18);
    // A master alternating two step sizes: two factorisations, then none.
    let mut c = Integrator::new(sys, Method::default(), 1.0, zero(), 0.0).unwrap();
    for k in 0..100 {
        let h = if k % 2 == 0 { 1e-4 } else { 2.5e-4 };
        // Step sizes drifting by a few ULPs (as from a master's clock) reuse the factorisation.
        c.advance(h * (1.0 + (k % 3) as f64 * 2e-16), &target).unwrap();
    }
    assert_eq!(c.factorisations(), 2);
    // The cache keeps the most recently used: one step size used between ten others, one each,
    // stays (1 + 10 factorisations; evicting it would cost ten more).
    let mut d = Integrator::new(c.system().clone(), Method::default(), 1.0, zero(), 0.0).unwrap();
    for k in 1..=10 {
        d.advance(1e-4, &target).unwrap();
        d.advance(1e-4 + k as f64 * 1e-5, &target).unwrap();
    }
    assert_eq!(d.factorisations(), 11);
}

#[test]
fn a_restored_state_reproduces_a_run_with_jittered_step_sizes_bit_for_bit() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let drive = |it: &mut Integrator<LinearRing>, k0: usize, k1: usize| -> Vec<f64> {
        (k0..k1)
            .map(|k| {
                // Step sizes as a master's clock makes them: differences of accumulated times.
                let (t0, t1) = (k as f64 * 1e-3, (k + 1) as f64 * 1e-3);
                it.advance(t1 - t0, &RingInputs { base_fz: 100.0 * (k as f64).sin(), ..zero() }).unwrap();
                it.outputs().hub_fz
            })
            .collect()
    };
    let mut a = Integrator::new(sys.clone(), Method::default(), 1e-4, zero(), 0.0).unwrap();
    drive(&mut a, 0, 20);
    // (Its encoding in FMU states is tested with the codec, in fmu/dynamics.)
    let saved: IntegratorState<RingInputs> = a.state().clone();
    let tail = drive(&mut a, 20, 60);
    // A fresh integrator (empty factorisation cache) continues from the saved state.
    let mut b = Integrator::new(sys, Method::default(), 1e-4, zero(), 0.0).unwrap();
    // A state of another size, or with more step sizes than the cache holds, is refused.
    let n = saved.u.len();
    let short = IntegratorState { v: vec![0.0; n - 3], ..saved.clone() };
    assert!(b.restore(&short).unwrap_err().to_string().contains("wrong size"));
    let many = IntegratorState { steps: vec![1e-4; 7], ..saved.clone() };
    assert!(b.restore(&many).unwrap_err().to_string().contains("7 canonical step sizes"));
    b.restore(&saved).unwrap();
    assert_eq!(drive(&mut b, 20, 60), tail);
}

#[test]
fn an_input_outside_the_linear_range_is_refused() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let mut it = Integrator::new(sys, Method::default(), 1e-4, zero(), 0.0).unwrap();
    it.advance(1e-3, &RingInputs { base_fz: 100.0, ..zero() }).unwrap();
    let before = it.state().clone();
    let e = it.advance(1e-3, &RingInputs { base_fz: 1e7, ..zero() }).unwrap_err();
    assert!(e.to_string().contains("exceeds R/2"), "{e}");
    assert_eq!(it.state(), &before);
    let e = it.advance(1e-3, &RingInputs { base_fz: 1e160, ..zero() }).unwrap_err();
    assert!(e.to_string().contains("R/2") || e.to_string().contains("finite"), "{e}");
    assert_eq!(it.state(), &before);
}

/// The FMU's amplitude check computes the largest deformation only when its bound
/// (max |u| + |hubX| + |hubZ|) exceeds half the warning range: the bound must hold, with the
/// wheel centre moving (the translation fields then enter the deformation) and without.
#[test]
fn the_deformation_bound_bounds_the_deformation() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let mut it = Integrator::new(sys.clone(), Method::default(), 1e-4, zero(), 0.0).unwrap();
    let mut tightest = f64::INFINITY;
    for k in 0..200 {
        let t = k as f64 * 1e-4;
        let hub = 1e-3 * (2.0 * PI * 40.0 * t).sin();
        let inputs =
            RingInputs { base_fz: 500.0 * (2.0 * PI * 90.0 * t).cos(), hub_x: 0.3 * hub, hub_z: hub, ..zero() };
        it.advance(1e-4, &inputs).unwrap();
        let st = it.state();
        let (exact, _) = sys.deformation(&st.u, &st.inputs, false);
        let bound = sys.deformation_bound(&st.u, &st.inputs);
        assert!(exact > 0.0 && bound >= exact, "step {k}: bound {bound:e} < deformation {exact:e}");
        tightest = tightest.min(bound / exact);
    }
    // Not a vacuous bound: within a factor of a few of the deformation somewhere on the run.
    assert!(tightest < 10.0, "the bound is {tightest} times the deformation at best");
}

#[test]
fn bad_settings_are_errors_not_nan_states() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    for method in [
        Method::Newmark { beta: 0.2, gamma: 0.5 },
        Method::Newmark { beta: 0.25, gamma: 0.4 },
        Method::Newmark { beta: f64::NAN, gamma: 0.5 },
        Method::GeneralizedAlpha { rho_inf: 1.5 },
        Method::GeneralizedAlpha { rho_inf: -0.1 },
    ] {
        let e = Integrator::new(sys.clone(), method, 1e-4, zero(), 0.0).err().expect("rejected");
        assert!(e.to_string().contains("beta") || e.to_string().contains("rho_inf"), "{e}");
    }
    assert!(Integrator::new(sys.clone(), Method::default(), 0.0, zero(), 0.0).is_err());
    assert!(
        Integrator::new(sys.clone(), Method::default(), 1e-4, RingInputs { base_fx: f64::NAN, ..zero() }, 0.0).is_err()
    );
    assert!(LinearRing::new(sys.matrices.clone(), Rayleigh { alpha_m: -1.0, beta_k: 0.0 }).is_err());
    let mut it = Integrator::new(sys, Method::default(), 1e-4, zero(), 0.0).unwrap();
    it.advance(1e-4, &RingInputs { base_fz: 10.0, ..zero() }).unwrap();
    let before = it.state().clone();
    for (h, inputs) in [
        (0.0, zero()),
        (-1e-4, zero()),
        (f64::NAN, zero()),
        (1e-4, RingInputs { base_fz: f64::NAN, ..zero() }),
        (1e-4, RingInputs { hub_z: f64::INFINITY, ..zero() }),
    ] {
        let e = it.advance(h, &inputs).unwrap_err();
        assert!(!e.to_string().is_empty());
        assert_eq!(it.state(), &before, "state unchanged after {e}");
    }
    assert!(it.state().u.iter().all(|x| x.is_finite()));
}

/// A damped vibration decays to exact zeros, never into subnormal numbers (whose arithmetic is
/// about a hundred times slower): the state is flushed below `FLUSH_BELOW` after each step.
#[test]
fn a_decayed_vibration_is_exactly_zero_not_subnormal() {
    let p = RingParams { nodes: 32, ..unloaded() };
    // Mass-proportional damping, every mode underdamped (the lowest, 558 rad/s, at a damping
    // ratio of 0.9): all decay at least as e^(-500 t), below 1e-100 of the start by t = 0.5 s.
    // Generalised-alpha removes the grid modes, which the trapezoidal rule barely damps.
    let sys = system(p, Rayleigh { alpha_m: 1000.0, beta_k: 0.0 });
    let method = Method::GeneralizedAlpha { rho_inf: 0.5 };
    let mut it = Integrator::new(sys.clone(), method, 1e-4, zero(), 0.0).unwrap();
    let u0: Vec<f64> = (0..sys.dim()).map(|k| 1e-3 * ((k as f64) * 0.7).sin()).collect();
    it.set_motion(&u0, &vec![0.0; u0.len()]).unwrap();
    let mut smallest_kept = f64::INFINITY;
    for _ in 0..8000 {
        it.advance(1e-4, &zero()).unwrap();
        let st = it.state();
        for x in st.u.iter().chain(&st.v).chain(&st.a) {
            assert!(!x.is_subnormal(), "a subnormal state value {x:e}");
            if *x != 0.0 {
                smallest_kept = smallest_kept.min(x.abs());
            }
        }
    }
    let st = it.state();
    let largest = st.u.iter().chain(&st.v).chain(&st.a).fold(0.0f64, |m, x| m.max(x.abs()));
    assert_eq!(largest, 0.0, "fully decayed to exact zero");
    assert!(smallest_kept >= ringtire::dynamics::FLUSH_BELOW, "values below the flush level were kept");
}

/// A step far below maxStep, down to the smallest positive double, changes nothing it should
/// not: the acceleration form loses no digit as dt -> 0 (the displacement form divided the
/// round-off of u by beta dt^2 = 1e-29 s^2 at 5.7e-15 s). A 1 um wheel-centre jump within the
/// tiny step acts as the impulse of the sidewall dampers, as it does when it is spread over a
/// regular step.
#[test]
fn tiny_steps_leave_the_ring_as_it_was() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let load = sys.matrices.ring.params().F;
    let base = RingInputs { base_fz: 100.0, ..zero() };
    let jump = RingInputs { hub_z: 1e-6, ..base };
    let hub_fz = |it: &Integrator<LinearRing>| it.outputs().hub_fz;
    let plain = tiny_step_run(&sys, Method::default(), base, base, None, hub_fz);
    let jumped = tiny_step_run(&sys, Method::default(), base, jump, None, hub_fz);
    let half_step = half_step_of_the_response(&jumped, &plain);
    for h in TINY_STEPS {
        let d0 = max_difference(&tiny_step_run(&sys, Method::default(), base, base, Some(h), hub_fz), &plain);
        let d1 = max_difference(&tiny_step_run(&sys, Method::default(), base, jump, Some(h), hub_fz), &jumped);
        println!(
            "tiny step {h:e} s: hubFz changed by {:.2e} of the load, with a 1 um hubZ jump {:.2e}",
            d0 / load,
            d1 / load
        );
        // A time shift of h on a response of at most a few hundred N below 400 Hz, plus
        // round-off: measured 6.3e-15 to 2.4e-11 of the load (h = 1e-12); bound 1e-10.
        assert!(d0 < 1e-10 * load, "tiny step {h:e}: {d0:e} N");
        // The jump lands half a step earlier than when ramped over the next step: within twice
        // that half step of the response to it (0.52 N; measured 1.75 times it), and 1e-3 of the
        // load (measured 3.7e-4).
        assert!(d1 < 2.0 * half_step && d1 < 1e-3 * load, "tiny step {h:e} with a hub jump: {d1:e} N");
        // As h -> 0 the jumped runs converge: they differ from the 5e-324 s one by O(h).
        let limit = tiny_step_run(&sys, Method::default(), base, jump, Some(5e-324), hub_fz);
        let d2 = max_difference(&tiny_step_run(&sys, Method::default(), base, jump, Some(h), hub_fz), &limit);
        // Measured 0 to 2.4e-11 of the load (h = 1e-12); bound 1e-10.
        assert!(d2 < 1e-10 * load, "tiny step {h:e} with a hub jump vs the 5e-324 s step: {d2:e} N");
    }
}

/// Vertical momentum of the ring, N s: sum over the nodes of m (v_u e_r + v_w e_theta) . e_z R dtheta.
fn vertical_momentum(sys: &LinearRing, v: &[f64]) -> f64 {
    let ring = &sys.matrices.ring;
    let r_dtheta = ring.params().R * ring.params().dtheta();
    let m = sys.mass();
    (0..ring.nodes())
        .map(|i| {
            let (er, et) = (frame::e_r(ring.theta(i)), frame::e_theta(ring.theta(i)));
            (m[3 * i] * v[3 * i] * er[1] + m[3 * i + 1] * v[3 * i + 1] * et[1]) * r_dtheta
        })
        .sum()
}

/// An input jump in a vanishing step is the impulse of the dampers it drives. A wheel-centre
/// jump dz: the sidewall dampers (betaK times the springs) give the ring the vertical momentum
/// betaK s_zz dz (s_zz = pi R (kR + ktheta), the hub force per metre with the ring held). A road
/// jump dr under a closed contact: the contact damper gives it cContact dr. The springs' own
/// forces act over a vanishing time and add nothing.
#[test]
fn an_input_jump_in_a_vanishing_step_is_the_damper_impulse() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let contact = Contact { stiffness: 2e6, damping: 50.0 };
    let on_road = Arc::new(LinearRing::clone(&sys).with_contact(contact).unwrap());
    let (dz, dr) = (1e-6, 1e-6);
    // The last entry bounds the other forces on the ring (the 100 N base force and the spring
    // and damper forces of its vibration), which act for h: measured 29 N (hubZ) and 1.8 N
    // (roadZ) equivalent.
    let cases = [
        ("hubZ", sys.clone(), RingInputs { hub_z: dz, ..zero() }, LIGHT.beta_k * sys.s_hub_zz() * dz, 150.0),
        ("roadZ", on_road, RingInputs { road_z: dr, ..zero() }, contact.damping * dr, 10.0),
    ];
    for (name, sys, jump, expected, other_forces) in cases {
        for h in TINY_STEPS {
            let mut it = Integrator::new(sys.clone(), Method::default(), 1e-4, zero(), 0.0).unwrap();
            for _ in 0..50 {
                it.advance(1e-4, &RingInputs { base_fz: 100.0, ..zero() }).unwrap();
            }
            let p0 = vertical_momentum(&sys, &it.state().v);
            it.advance(h, &RingInputs { base_fz: 100.0, ..jump }).unwrap();
            let dp = vertical_momentum(&sys, &it.state().v) - p0;
            println!(
                "{name} jump of 1 um in {h:e} s: momentum change {dp:.6e} N s, expected {expected:.6e} N s ({:+.1e})",
                dp / expected - 1.0
            );
            // Round-off of the momentum sum (measured 1.0e-13 and 2.3e-14 of the expected at
            // h = 5e-324; bound 1e-12) and the impulse of the other forces over h.
            assert!(
                (dp - expected).abs() < 1e-12 * expected + h * other_forces,
                "{name}, {h:e} s: {dp:e} vs {expected:e}"
            );
        }
    }
}

/// Generalised-alpha: a vanishing step leaves (u, v) unchanged and re-balances the algorithmic
/// acceleration, (1 - alpha_m) a_{n+1} + alpha_m a_n = M^-1 (f - C v - K u); the change is
/// bounded as h -> 0 (no 1/h anywhere) and far below the method's own departure from the
/// trapezoidal rule on the same run.
#[test]
fn tiny_steps_with_generalised_alpha_stay_bounded() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let load = sys.matrices.ring.params().F;
    let base = RingInputs { base_fz: 100.0, ..zero() };
    let hub_fz = |it: &Integrator<LinearRing>| it.outputs().hub_fz;
    let alpha = Method::GeneralizedAlpha { rho_inf: 0.8 };
    let plain = tiny_step_run(&sys, alpha, base, base, None, hub_fz);
    let own = max_difference(&plain, &tiny_step_run(&sys, Method::default(), base, base, None, hub_fz));
    let limit = tiny_step_run(&sys, alpha, base, base, Some(5e-324), hub_fz);
    for h in TINY_STEPS {
        let run = tiny_step_run(&sys, alpha, base, base, Some(h), hub_fz);
        let (d, to_limit) = (max_difference(&run, &plain), max_difference(&run, &limit));
        println!(
            "generalised-alpha, tiny step {h:e} s: hubFz changed by {:.2e} of the load ({:.2e} of its difference \
             from Newmark, {own:.3} N); {to_limit:.1e} N from the 5e-324 s run",
            d / load,
            d / own
        );
        // Measured 3.9e-2 of its own departure; 0 to 2.4e-11 of the load from the limit
        // (bound 1e-10).
        assert!(d < 0.1 * own, "{h:e}: {d:e} N vs {own:e} N");
        assert!(to_limit < 1e-10 * load, "{h:e}: {to_limit:e} N from the limit");
    }
}

// ------------------------------------------------------------------------------------------
// Inputs set at a communication point (FMI timing, issue 12): jumps and paths.

/// A jump of the inputs at the current time ([`Integrator::set_inputs`]): the displacements do
/// not move, the velocities jump by the dampers' impulse (a wheel-centre jump dz gives the ring
/// the vertical momentum betaK s_zz dz, a road jump dr under a closed contact cContact dr, as a
/// jump within a vanishing step does), and the acceleration is again the balance of the new
/// forces, M a = f - C v - K u, to round-off (Newmark's invariant).
#[test]
fn an_input_jump_is_the_damper_impulse_and_keeps_the_balance() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    let contact = Contact { stiffness: 2e6, damping: 50.0 };
    let on_road = Arc::new(LinearRing::clone(&sys).with_contact(contact).unwrap());
    let (dz, dr) = (1e-6, 1e-6);
    let base = RingInputs { base_fz: 100.0, ..zero() };
    let cases = [
        ("hubZ", sys.clone(), RingInputs { hub_z: dz, ..base }, LIGHT.beta_k * sys.s_hub_zz() * dz),
        ("roadZ", on_road, RingInputs { road_z: dr, ..base }, contact.damping * dr),
        ("baseFz", sys.clone(), RingInputs { base_fz: 150.0, ..base }, 0.0),
    ];
    for (name, sys, jump, expected) in cases {
        let mut it = Integrator::new(sys.clone(), Method::default(), 1e-4, zero(), 0.0).unwrap();
        for _ in 0..50 {
            it.advance(1e-4, &base).unwrap();
        }
        let before = it.state().clone();
        it.set_inputs(&jump).unwrap();
        let st = it.state();
        assert_eq!(st.u, before.u, "{name}: the displacements moved");
        let dp = vertical_momentum(&sys, &st.v) - vertical_momentum(&sys, &before.v);
        println!("{name} jump: momentum change {dp:.6e} N s, expected {expected:.6e} N s");
        // Round-off: measured 0 to 1.0e-13 relative; bound 3e-13.
        assert!((dp - expected).abs() <= 3e-13 * expected.abs().max(1e-9), "{name}: {dp:e} vs {expected:e}");
        // The balance with the new inputs, relative to the largest force term.
        let n = st.u.len();
        let mut r = vec![0.0; n];
        sys.forcing_add(st.mode, 1.0, &jump, &mut r);
        sys.internal_force_add(st.mode, -1.0, &st.u, &st.v, &mut r);
        let scale = r.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = (0..n).map(|i| (sys.mass()[i] * st.a[i] - r[i]).abs()).fold(0.0f64, f64::max);
        // Round-off: measured 1.4e-13 to 2.4e-12; bound 1e-11.
        assert!(worst <= 1e-11 * scale, "{name}: balance off by {worst:e} of {scale:e}");
        // Two jumps add up to the jump to the last value.
        let mut twice = Integrator::new(sys.clone(), Method::default(), 1e-4, zero(), 0.0).unwrap();
        twice.restore(&before).unwrap();
        twice.set_inputs(&RingInputs::lerp(&base, &jump, 0.3)).unwrap();
        twice.set_inputs(&jump).unwrap();
        for (a, b) in [(&twice.state().v, &st.v), (&twice.state().a, &st.a)] {
            let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            // Linear in the jump: equal to a few ulp (measured at most 2.1e-16; bound 2e-15).
            assert!(max_difference(a, b) <= 2e-15 * scale, "{name}: two jumps differ from one");
        }
    }
}

/// Advancing along the line from the inputs in effect to the next values is
/// [`Integrator::advance`] to them, to round-off, with and without sub-steps.
#[test]
fn advancing_along_a_line_is_advancing_to_its_end() {
    let sys = system(RingParams::paper_load_case(), LIGHT);
    for h in [1e-4, 3e-4] {
        let mut a = Integrator::new(sys.clone(), Method::default(), 1e-4, zero(), 0.0).unwrap();
        let mut b = a.clone();
        let mut prev = zero();
        for k in 1..=200 {
            let t = k as f64 * h;
            let next = RingInputs {
                base_fz: 100.0 * (2.0 * PI * 90.0 * t).sin(),
                hub_z: 1e-4 * (2.0 * PI * 30.0 * t).sin(),
                ..zero()
            };
            a.advance(h, &next).unwrap();
            let d1 = RingInputs::from_fn(|j| (next.get(j) - prev.get(j)) / h);
            b.advance_along(h, &InputPath { value: prev, d1, d2: zero() }).unwrap();
            prev = next;
        }
        let (sa, sb) = (a.state(), b.state());
        let scale = sa.u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        // Round-off over 200 steps: measured 8.4e-14 and 3.6e-13; bound 2e-12.
        assert!(max_difference(&sa.u, &sb.u) <= 2e-12 * scale, "h = {h:e}: {:e}", max_difference(&sa.u, &sb.u));
        assert_eq!(sa.time, sb.time);
        // The reported rates (the line's slope) and with them the outputs, which include the
        // sidewall dampers driven by the wheel centre's rate: equal to round-off (measured 0 and
        // 3.8e-16, 6.9e-15 of their sizes; bounds 1e-14 and 5e-14).
        let signals = |x: &RingInputs| (0..RingInputs::NAMES.len()).map(|k| x.get(k)).collect::<Vec<f64>>();
        let (ra, rb) = (signals(&sa.rates), signals(&sb.rates));
        let rate_scale = ra.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(rate_scale > 0.0 && max_difference(&ra, &rb) <= 1e-14 * rate_scale, "rates {ra:?} vs {rb:?}");
        let (oa, ob) = (a.outputs(), b.outputs());
        let damper = LIGHT.beta_k * sys.s_hub_zz() * ra[3].abs().max(ra[2].abs());
        // The dampers' share of hubFz (0.44 and 1.3 N here) is 1e9 times the bound below.
        assert!(damper > 1e-4 * oa.hub_fz.abs(), "the rate must matter: {damper} N");
        assert!((oa.hub_fz - ob.hub_fz).abs() <= 5e-14 * oa.hub_fz.abs(), "{} vs {}", oa.hub_fz, ob.hub_fz);
    }
}

/// A master clock that computes each step as (k + 1) H - k H (fmpy's simulate_fmu) passes H
/// plus or minus a few ulp of t, 2e-12 of H at t = 1 s: the run is that with H exactly, bit for
/// bit, with one factorisation (such a step once split into two half steps, which changed the
/// 350 Hz response by 0.35 % after 4 s).
#[test]
fn a_jittering_master_clock_changes_nothing() {
    let sys = system(RingParams::paper_load_case(), Rayleigh { alpha_m: 0.0, beta_k: 3e-5 });
    let h = 1e-4;
    let w = 2.0 * PI * 350.0;
    let mut exact = Integrator::new(sys.clone(), Method::default(), h, zero(), 0.0).unwrap();
    let mut jittered = exact.clone();
    let mut longest = 0.0f64;
    for k in 0..40_000u64 {
        let v = RingInputs { base_fz: (w * k as f64 * h).cos(), ..zero() };
        exact.advance_along(h, &InputPath::hold(v)).unwrap();
        let hk = (k + 1) as f64 * h - k as f64 * h;
        longest = longest.max(hk / h - 1.0);
        jittered.advance_along(hk, &InputPath::hold(v)).unwrap();
    }
    assert!(longest > 1e-12, "the clock did not jitter above H ({longest:e})");
    // A parabola's slope at the end is reported as the rate.
    let path =
        InputPath { value: zero(), d1: RingInputs { hub_z: 2e-3, ..zero() }, d2: RingInputs { hub_z: -4.0, ..zero() } };
    let mut p = exact.clone();
    p.advance_along(h, &path).unwrap();
    assert_eq!(p.state().rates.hub_z, 2e-3 - 4.0 * h);
    // A motion of the wrong size is refused, whichever part is wrong.
    let n = exact.state().u.len();
    assert!(
        p.set_motion(&vec![0.0; n], &vec![0.0; n - 1]).is_err()
            && p.set_motion(&vec![0.0; n + 1], &vec![0.0; n]).is_err()
    );
    // A held path is its value, flat.
    let probe = RingInputs { base_fz: 1.5, hub_z: -2e-3, ..zero() };
    assert_eq!((InputPath::hold(probe).at(0.7 * h), InputPath::hold(probe).rate(0.7 * h)), (probe, zero()));
    assert_eq!(exact.state().u, jittered.state().u);
    assert_eq!(jittered.factorisations(), 1);
}

/// The sparse-LU fallback of `LinearRing::factorise` (issue 13). The block LU eliminates node
/// by node without pivoting across nodes; choosing a M + K with a = -lambda, lambda an
/// eigenvalue of the first node's block pair (K_00, M_00), makes its first pivot block singular
/// while the whole matrix stays regular. The block LU must refuse it, and the ring must then
/// solve it with the pivoting sparse LU, backward-stably: the componentwise backward error
/// max_i |b - A x|_i / (|A| |x| + |b|)_i (Oettli-Prager) within 32 eps, 4 times the measured
/// 8.1 eps (an unstable elimination gives orders of magnitude more).
#[test]
fn a_singular_pivot_block_falls_back_to_the_sparse_lu() {
    use ringtire::dynamics::block::{BlockCyclicLu, BlockCyclicMat};
    let sys = system(unloaded(), LIGHT);
    let (k, mass) = (sys.matrices.K.to_dense(), sys.matrices.M.to_dense());
    // M_00^-1 K_00 (M diagonal); its eigenvalues are real for the unloaded ring (K symmetric).
    let a00 = faer::Mat::<f64>::from_fn(3, 3, |i, j| k[(i, j)] / mass[(i, i)]);
    let lambdas: Vec<f64> = a00.eigenvalues().unwrap().iter().map(|l| l.re).collect();
    let lambda = lambdas.iter().copied().fold(f64::INFINITY, f64::min);
    let mode = sys.initial_mode(&zero());
    let keff = sys.effective_matrix(mode, -lambda, 0.0, 1.0);
    let layout = sys.matrices.ring.layout();
    let refused = BlockCyclicLu::factor(&BlockCyclicMat::from_csc(layout, &keff));
    assert!(refused.is_err(), "the block LU accepted a singular first pivot block (lambda {lambda:.6e})");
    // A regular system nevertheless: the same factorise call solves it.
    let solver = sys.factorise(mode, -lambda, 0.0, 1.0).unwrap();
    let b: Vec<f64> = (0..sys.dim()).map(|i| (0.37 * i as f64).sin() + 0.5).collect();
    let mut x = b.clone();
    solver.solve_in_place(&mut x).unwrap();
    let mut r = b.clone();
    keff.mul_add_vec(-1.0, &x, &mut r);
    let mut scale = b.iter().map(|v| v.abs()).collect::<Vec<_>>();
    let abs_a = ringtire::sparse::CscMat {
        pattern: keff.pattern.clone(),
        values: keff.values.iter().map(|v| v.abs()).collect(),
    };
    abs_a.mul_add_vec(1.0, &x.iter().map(|v| v.abs()).collect::<Vec<_>>(), &mut scale);
    let backward = r.iter().zip(&scale).fold(0.0f64, |m, (r, s)| m.max(r.abs() / s));
    println!(
        "lambda {lambda:.6e} 1/s^2: {}; fallback backward error {:.2} eps",
        refused.err().unwrap(),
        backward / f64::EPSILON
    );
    assert!(backward <= 32.0 * f64::EPSILON, "backward error {backward:e}");
    assert!(x.iter().all(|v| v.is_finite()));
}
