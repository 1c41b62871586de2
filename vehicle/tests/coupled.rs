//! The tyre on a road under a quarter car: the monolithic reference (ring + quarter car as one
//! system) against a co-simulation of the separate systems, static equilibrium, coupled modes
//! and lift-off. Run with `cargo test --release`.

use std::sync::Arc;

use faer::Mat;
use ringtire::dynamics::{Contact, Integrator, LinearRing, LinearSystem, Method, Rayleigh, RingInputs};
use ringtire::{NewtonOptions, Ring, RingParams, Scheme};
use ringtire_vehicle::{QuarterCar, QuarterCarInputs, QuarterCarParams, RingQuarterCar, RoadProfile};

const DAMPING: Rayleigh = Rayleigh { alpha_m: 10.0, beta_k: 2e-5 };
const CONTACT: Contact = Contact { stiffness: 2e6, damping: 50.0 };

fn tyre() -> LinearRing {
    let ring = Ring::new(RingParams::paper_load_case(), Scheme::Staggered).unwrap();
    let st = ring.stationary(&NewtonOptions::default()).unwrap();
    LinearRing::new(ring.linearise(&st), DAMPING).unwrap().with_contact(CONTACT).unwrap()
}

fn coupled() -> Arc<RingQuarterCar> {
    Arc::new(RingQuarterCar::new(Arc::new(tyre()), QuarterCarParams::default()).unwrap())
}

fn speed() -> f64 {
    let p = RingParams::paper_load_case();
    p.Omega * p.R
}

fn bump(height: f64) -> RoadProfile {
    RoadProfile::Bump { height, length: 0.2, start: 1.0 }
}

fn peak(x: impl Iterator<Item = f64>) -> f64 {
    x.fold(0.0, |m, v| m.max(v.abs()))
}

#[test]
fn on_a_flat_road_the_car_stays_at_rest() {
    let sys = coupled();
    let run = sys.run_on_road(&RoadProfile::Flat, speed(), 1.0, 1e-4, Method::default()).unwrap();
    let load = 2452.5;
    for o in &run.outputs {
        // An exact equilibrium: measured exactly 0 everywhere; bounds at round-off.
        assert!(o.hub_z.abs() <= 1e-15 && o.body_z.abs() <= 1e-15, "drift {} {}", o.hub_z, o.body_z);
        assert!((o.hub_fz - load).abs() <= 1e-13 * load);
        assert!((o.contact_force - load).abs() <= 1e-13 * load);
    }
}

/// A Jacobi co-simulation of the separate ring and quarter-car systems (the FMUs' input
/// convention: each value set for a step is reached at its end), step h, over the bump.
fn jacobi(h: f64, duration: f64, road: &RoadProfile) -> (Vec<f64>, Vec<f64>) {
    let ring = Arc::new(tyre());
    let car = Arc::new(QuarterCar::new(QuarterCarParams::default()).unwrap());
    let mut tyre_it = Integrator::new(ring, Method::default(), 1e-4, RingInputs::default(), 0.0).unwrap();
    let at_rest = QuarterCarInputs { hub_fz: 2452.5 };
    let mut car_it = Integrator::new(car, Method::default(), 1e-4, at_rest, 0.0).unwrap();
    let steps = (duration / h).round() as usize;
    let (mut fz, mut acc) = (Vec::new(), Vec::new());
    for k in 0..steps {
        let t1 = (k + 1) as f64 * h;
        let (hub_fz, hub_z) = (tyre_it.outputs().hub_fz, car_it.outputs().hub_z);
        tyre_it
            .advance(h, &RingInputs { road_z: road.height_at(speed() * t1), hub_z, ..RingInputs::default() })
            .unwrap();
        car_it.advance(h, &QuarterCarInputs { hub_fz }).unwrap();
        fz.push(tyre_it.outputs().hub_fz - 2452.5);
        acc.push(car_it.outputs().body_acc);
    }
    (fz, acc)
}

#[test]
fn co_simulation_converges_to_the_monolithic_reference() {
    let road = bump(0.01);
    let sys = coupled();
    let mut errors = Vec::new();
    for h in [1e-4, 5e-5] {
        let reference = sys.run_on_road(&road, speed(), 0.3, h, Method::default()).unwrap();
        let (ref_fz, ref_acc) = (
            peak(reference.outputs.iter().map(|o| o.hub_fz - 2452.5)),
            peak(reference.outputs.iter().map(|o| o.body_acc)),
        );
        let (fz, acc) = jacobi(h, 0.3, &road);
        let (e_fz, e_acc) = (peak(fz.into_iter()) / ref_fz - 1.0, peak(acc.into_iter()) / ref_acc - 1.0);
        println!(
            "h = {h:e}: peak hub force {ref_fz:.2} N, body acceleration {ref_acc:.4} m/s2; co-simulation errors {:.3}%, {:.3}%",
            100.0 * e_fz,
            100.0 * e_acc
        );
        // Measured 0.38 % / 0.24 % (h = 1 ms) and 0.75 % / 0.47 % (2 ms).
        assert!(e_fz.abs() < 0.02 && e_acc.abs() < 0.02);
        errors.push((e_fz.abs(), e_acc.abs()));
    }
    // First order in the coupling delay: halving the step halves the error (measured ratios
    // 0.4995 and 0.5017).
    let ratios = (errors[1].0 / errors[0].0, errors[1].1 / errors[0].1);
    assert!((ratios.0 - 0.5).abs() < 0.02 && (ratios.1 - 0.5).abs() < 0.02, "{errors:?}");
}

#[test]
fn coupled_modes_match_a_dense_eigen_solve() {
    let sys = coupled();
    let lambdas = sys.eigenvalues(2).unwrap();
    // Dense oracle: lambda of (lambda^2 M + lambda C + K) u = 0 with the contact closed, from the
    // first-order form [[0, I], [-M^-1 K, -M^-1 C]] built by applying the operators to unit vectors.
    let n = sys.dim();
    let mass = sys.mass().to_vec();
    let column = |f: &dyn Fn(&[f64], &mut [f64]), j: usize| {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        let mut y = vec![0.0; n];
        f(&e, &mut y);
        y
    };
    let k_cols: Vec<Vec<f64>> = (0..n).map(|j| column(&|x, y| sys.stiffness_mul_add(1, 1.0, x, y), j)).collect();
    let c_cols: Vec<Vec<f64>> = (0..n).map(|j| column(&|x, y| sys.damping_mul_add(1, 1.0, x, y), j)).collect();
    // Mass-scaled, with the velocity in units of w0 (well conditioned for the lowest modes).
    let w0 = 2.0 * std::f64::consts::PI * 10.0;
    let sq: Vec<f64> = mass.iter().map(|m| m.sqrt()).collect();
    let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => {
            if j - n == i {
                w0
            } else {
                0.0
            }
        }
        (false, true) => -k_cols[j][i - n] / (sq[i - n] * sq[j]) / w0,
        (false, false) => -c_cols[j - n][i - n] / (sq[i - n] * sq[j - n]),
    });
    let mut dense: Vec<faer::c64> = a.eigenvalues().unwrap().into_iter().filter(|l| l.im > 0.0).collect();
    dense.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
    for (l, d) in lambdas.iter().zip(&dense) {
        println!(
            "coupled mode {:.4} Hz, damping ratio {:.4} (dense {:.4} Hz)",
            l.norm() / std::f64::consts::TAU,
            -l.re / l.norm(),
            d.norm() / std::f64::consts::TAU
        );
        // Both eigen solvers are accurate to round-off: measured 3.9e-12 and 2.1e-11; bound 1e-10.
        assert!((l - d).norm() <= 1e-10 * d.norm(), "{l} vs {d}");
    }
    // Body mode near the quarter car's ride frequency, wheel hop near the unsprung mass on the
    // tyre's vertical stiffness.
    assert!((1.0..2.0).contains(&(lambdas[0].norm() / std::f64::consts::TAU)));
    assert!((10.0..30.0).contains(&(lambdas[1].norm() / std::f64::consts::TAU)));
}

#[test]
fn the_tyre_lifts_off_a_large_bump_and_lands_again() {
    let sys = coupled();
    let run = sys.run_on_road(&bump(0.04), speed(), 1.0, 1e-4, Method::default()).unwrap();
    let f: Vec<f64> = run.outputs.iter().map(|o| o.contact_force).collect();
    assert!(f.iter().all(|&x| x >= 0.0), "the contact never pulls");
    let airborne: Vec<usize> = (0..f.len()).filter(|&k| f[k] == 0.0).collect();
    // Measured 505 steps of 0.1 ms.
    assert!(airborne.len() > 400, "airborne for {} steps", airborne.len());
    let (first, last) = (airborne[0], *airborne.last().unwrap());
    println!("airborne from {:.4} s to {:.4} s ({} steps)", run.time[first], run.time[last], airborne.len());
    // After touchdown the contact carries load again and the car settles back.
    assert!(f[last + 1..].iter().any(|&x| x > 0.5 * 2452.5));
    let end = run.outputs.last().unwrap();
    // Settled to 1.6e-3 of the load after the run's end (bound 1e-2).
    assert!(end.hub_fz.is_finite() && (end.contact_force - 2452.5).abs() < 1e-2 * 2452.5, "{end:?}");
}

#[test]
fn a_road_outside_the_linear_range_stops_the_reference_with_an_error() {
    let e = coupled().run_on_road(&bump(0.3), speed(), 0.2, 1e-4, Method::default()).unwrap_err();
    assert!(e.to_string().contains("exceeds R/2"), "{e}");
}

/// The eigenvalues with Im > 0 of M x'' + C x' + K x = 0 (dense, small), by |lambda|.
fn small_modes(m: &[f64], c: &[Vec<f64>], k: &[Vec<f64>]) -> Vec<faer::c64> {
    let n = m.len();
    let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(j - n == i),
        (false, true) => -k[i - n][j] / m[i - n],
        (false, false) => -c[i - n][j - n] / m[i - n],
    });
    let mut l: Vec<faer::c64> = a.eigenvalues().unwrap().into_iter().filter(|l| l.im > 0.0).collect();
    l.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
    l
}

/// Closed forms for the coupled modes. The body mode is that of the 2-DOF quarter car on the
/// tyre's static vertical stiffness k_v in series with kContact, 1 / kt = 1 / k_v + 1 / kContact
/// (the ring's own modes are above 80 Hz, so it acts as a massless spring there): frequency and
/// damping ratio within 1e-4 and 1e-6 (measured 7.1e-6 and 1.1e-7; the issue asks for 1e-3). The
/// wheel hop needs the ring's mass:
/// the 3-DOF estimate hangs the ring's rigid mass 2 pi R rho A on the sidewall stiffness
/// S = pi R (kR + kTheta) under the hub and on the rest of k_v (1 / kb = 1 / k_v - 1 / S) in series
/// with kContact; its frequency is within 0.3 % (measured 17.669 against 17.655 Hz, 8e-4; the
/// 2-DOF's 17.970 Hz is 1.8 % high, which this test also pins). The ring's Rayleigh damping adds
/// to the hop's damping ratio (0.1126 against 0.1100 without it), so that is not asserted.
#[test]
fn coupled_modes_match_the_quarter_car_closed_forms() {
    let sys = coupled();
    let lambdas = sys.eigenvalues(2).unwrap();
    let qc = QuarterCarParams::default();
    let ring = sys.ring();
    let p = ring.matrices.ring.params();
    let k_v = ring.matrices.contact_stiffness().unwrap()[1];
    let s = ring.s_hub_zz();
    let m_ring = std::f64::consts::TAU * p.R * p.rho * p.e * p.b;
    let (ms, mu, ks, cs) = (qc.ms, qc.mu, qc.ks, qc.cs);
    let kt = 1.0 / (1.0 / k_v + 1.0 / CONTACT.stiffness);
    let two = small_modes(&[ms, mu], &[vec![cs, -cs], vec![-cs, cs]], &[vec![ks, -ks], vec![-ks, ks + kt]]);
    let kr = 1.0 / ((1.0 / k_v - 1.0 / s) + 1.0 / CONTACT.stiffness);
    let three = small_modes(
        &[ms, mu, m_ring],
        &[vec![cs, -cs, 0.0], vec![-cs, cs, 0.0], vec![0.0, 0.0, 0.0]],
        &[vec![ks, -ks, 0.0], vec![-ks, ks + s, -s], vec![0.0, -s, s + kr]],
    );
    let f = |l: &faer::c64| l.norm() / std::f64::consts::TAU;
    let zeta = |l: &faer::c64| -l.re / l.norm();
    println!(
        "body {:.6} Hz, zeta {:.5} (2-DOF {:.6} Hz, {:.5}); wheel hop {:.4} Hz (3-DOF {:.4} Hz, 2-DOF {:.4} Hz)",
        f(&lambdas[0]),
        zeta(&lambdas[0]),
        f(&two[0]),
        zeta(&two[0]),
        f(&lambdas[1]),
        f(&three[1]),
        f(&two[1])
    );
    assert!((f(&lambdas[0]) / f(&two[0]) - 1.0).abs() < 1e-4);
    // Measured 7.1e-6 (frequency), 1.1e-7 (damping ratio), 8.3e-4 (wheel hop against the 3-DOF
    // estimate, which lumps the ring's participating mass) and 1.79 % (2-DOF hop high).
    assert!((zeta(&lambdas[0]) / zeta(&two[0]) - 1.0).abs() < 1e-6);
    assert!((f(&lambdas[1]) / f(&three[1]) - 1.0).abs() < 3e-3);
    assert!(f(&two[1]) / f(&lambdas[1]) - 1.0 > 0.01, "the ring's mass lowers the wheel hop");
}
