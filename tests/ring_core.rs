//! Acceptance tests of the ring core (issue 2): frequencies against the continuum, closed
//! forms, convergence, rotation splitting, matrix structure, Newton, exact global equilibrium.
//!
//! Run in release mode (`cargo test --release`): the eigen and Newton solves at N = 1024 are
//! heavy in a debug build.
#![allow(non_snake_case)]

use std::f64::consts::PI;

use faer::prelude::Solve;
use faer::{Mat, Side};
use ringtire::ring::frame;
use ringtire::{Base, Damping, Matrices, Mode, NewtonOptions, Ring, RingParams, Scheme};

fn solve(params: RingParams, scheme: Scheme) -> (Ring, Matrices) {
    let ring = Ring::new(params, scheme).unwrap();
    let st = ring.stationary(&NewtonOptions::default()).unwrap();
    let m = ring.linearise(&st);
    (ring, m)
}

fn modes(params: RingParams, scheme: Scheme, count: usize) -> Vec<Mode> {
    solve(params, scheme).1.modes(count, Base::Free).unwrap()
}

/// Continuum frequencies (Hz) of wave number n of the unloaded, unpressurised, non-rotating
/// ring: the linearised equations (69) about the undeformed state with Fourier modes
/// u = U cos n theta, w = W sin n theta, alpha = Phi sin n theta and exact derivatives,
///   dN = (EA/R + EI/R^3) (u + w') - EI/R^2 alpha',  dV = cV (u' - w + R alpha),
///   dM = -EI/R^2 (u + w') + EI/R alpha',
///   rho A u'' = (dV' - dN)/R - kR u,  rho A w'' = (dN' + dV)/R - ktheta w,
///   rho I alpha'' = dM'/R - dV.
/// For n = 0 the (W, Phi) family (w, alpha constant) and the breathing U family separate.
fn continuum_frequencies(p: &RingParams, n: usize) -> Vec<f64> {
    let (R, E, G, A, I) = (p.R, p.E, p.G(), p.A(), p.I());
    let (EA, EI) = (E * A, E * I);
    let cV = G * A / R + G * I / R.powi(3);
    let cN = EA / R + EI / R.powi(3);
    let nf = n as f64;
    let mass = [p.rho * A, p.rho * A, p.rho * I];
    let k: [[f64; 3]; 3] = if n == 0 {
        // U alone (breathing), and (W, Phi) with w = W, alpha = Phi.
        [[p.kR + cN / R, 0.0, 0.0], [0.0, p.ktheta + cV / R, -cV], [0.0, -cV, cV * R]]
    } else {
        [
            [p.kR + cN / R + nf * nf * cV / R, nf * cN / R + nf * cV / R, -nf * EI / R.powi(3) - nf * cV],
            [nf * cN / R + nf * cV / R, p.ktheta + nf * nf * cN / R + cV / R, -nf * nf * EI / R.powi(3) - cV],
            [-nf * EI / R.powi(3) - nf * cV, -nf * nf * EI / R.powi(3) - cV, nf * nf * EI / R.powi(2) + cV * R],
        ]
    };
    // Symmetric: M^-1/2 K M^-1/2.
    let s = Mat::<f64>::from_fn(3, 3, |i, j| k[i][j] / (mass[i] * mass[j]).sqrt());
    s.self_adjoint_eigenvalues(Side::Lower).unwrap().iter().map(|w2| w2.sqrt() / (2.0 * PI)).collect()
}

/// Continuum frequencies below `f_max` with multiplicity (n >= 1 modes are double), as
/// (frequency, n).
fn continuum_spectrum(p: &RingParams, f_max: f64) -> Vec<(f64, usize)> {
    let mut out = Vec::new();
    for n in 0..60 {
        for f in continuum_frequencies(p, n) {
            if f < f_max {
                out.push((f, n));
                if n > 0 {
                    out.push((f, n));
                }
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[test]
fn unloaded_modes_match_the_continuum_below_700_hz() {
    let p = RingParams::table2();
    let discrete = modes(p, Scheme::Staggered, 40);
    let f_max = 700.0;
    assert!(discrete.last().unwrap().frequency_hz > f_max, "ask for more modes");
    let discrete: Vec<&Mode> = discrete.iter().filter(|m| m.frequency_hz < f_max).collect();
    let continuum = continuum_spectrum(&p, f_max * 1.01);
    let continuum_below: Vec<_> = continuum.iter().filter(|c| c.0 < f_max).collect();
    assert_eq!(discrete.len(), continuum_below.len(), "mode count below {f_max} Hz");
    let mut worst: f64 = 0.0;
    for (d, c) in discrete.iter().zip(&continuum_below) {
        let err = (d.frequency_hz - c.0).abs() / c.0;
        worst = worst.max(err);
        assert_eq!(d.wave_number, c.1, "wave number of the {} Hz mode", d.frequency_hz);
        assert!(
            err < 0.005,
            "{:.3} Hz (n = {}) vs continuum {:.3} Hz: {:.3}%",
            d.frequency_hz,
            d.wave_number,
            c.0,
            100.0 * err
        );
    }
    println!("{} modes below {f_max} Hz, worst relative error {:.4}%", discrete.len(), 100.0 * worst);
}

#[test]
fn closed_forms_and_the_papers_eighth_mode() {
    let p = RingParams::table2();
    let m = modes(p, Scheme::Staggered, 24);
    let rhoA = p.rho * p.A();
    // n = 0 tangential mode: the ring turning on its tangential springs.
    let f_t = (p.ktheta / rhoA).sqrt() / (2.0 * PI);
    // 90.5 Hz is the value quoted to 0.1 Hz (the closed form gives 90.4995 Hz).
    assert!((f_t - 90.5).abs() < 0.05, "closed form {f_t}");
    assert_eq!(m[0].wave_number, 0);
    // The closed form leaves out the coupling of w with the section rotation through the shear
    // (the continuum n = 0 (W, Phi) family): measured 5.1e-5 at any N; bound 4x that.
    assert!((m[0].frequency_hz - f_t).abs() / f_t < 2e-4, "{} vs {f_t}", m[0].frequency_hz);
    // Breathing mode: radial springs plus hoop stiffness.
    let f_b = ((p.kR + p.E * p.A() / (p.R * p.R)) / rhoA).sqrt() / (2.0 * PI);
    // 909 Hz quoted to 1 Hz (the closed form gives 909.21 Hz).
    assert!((f_b - 909.0).abs() < 0.5, "closed form {f_b}");
    let breathing = m.iter().find(|x| x.wave_number == 0 && x.frequency_hz > 500.0).expect("breathing mode");
    // The closed form leaves out the bending part EI/R^4 of the hoop stiffness, a relative
    // I / (2 A R^2) = 5.1e-5 of the frequency; measured 4.4e-5, bound 4x that.
    assert!((breathing.frequency_hz - f_b).abs() / f_b < 2e-4, "{} vs {f_b}", breathing.frequency_hz);
    // The 8th mode is n = 4 between the paper's 346 Hz (Abaqus) and 350 Hz (its Matlab code).
    assert_eq!(m[7].wave_number, 4);
    assert!((346.0..=350.0).contains(&m[7].frequency_hz), "8th mode {}", m[7].frequency_hz);
}

/// Frequency of the lowest n = 6 mode.
fn f_n6(nodes: usize, scheme: Scheme) -> f64 {
    let m = modes(RingParams::table2().with_nodes(nodes), scheme, 30);
    m.iter().find(|x| x.wave_number == 6).expect("an n = 6 mode").frequency_hz
}

#[test]
fn staggered_scheme_converges_at_second_order_and_collocated_locks() {
    let exact = continuum_frequencies(&RingParams::table2(), 6)[0];
    let e64 = (f_n6(64, Scheme::Staggered) - exact).abs() / exact;
    let e128 = (f_n6(128, Scheme::Staggered) - exact).abs() / exact;
    let c64 = (f_n6(64, Scheme::Collocated) - exact).abs() / exact;
    let c128 = (f_n6(128, Scheme::Collocated) - exact).abs() / exact;
    println!(
        "n = 6, continuum {exact:.3} Hz: staggered error {:.4}% (N=64), {:.4}% (N=128), ratio {:.2}",
        100.0 * e64,
        100.0 * e128,
        e64 / e128
    );
    println!("collocated error {:.2}% (N=64), {:.2}% (N=128)", 100.0 * c64, 100.0 * c128);
    assert!(e64 / e128 >= 3.5, "error ratio {}", e64 / e128);
    // The README's figures, to the digits it prints: 0.76 % (N = 64) and 0.18 % (N = 128)
    // staggered, 45 % collocated at N = 128 (measured 0.7581 %, 0.1836 %, 45.41 %).
    assert!((100.0 * e64 - 0.76).abs() < 0.005 && (100.0 * e128 - 0.18).abs() < 0.005, "{e64} {e128}");
    assert!((100.0 * c128 - 45.0).abs() < 0.5, "collocated {c128}");
    // The paper's scheme locks: far less accurate at the same N (measured 247x).
    assert!(c128 > 100.0 * e128, "collocated {c128} vs staggered {e128}");
}

#[test]
fn rotation_splits_pairs_by_the_ring_estimate() {
    let omega = 100.0;
    let p = RingParams { p: 2.5e5, Omega: omega, F: 0.0, ..RingParams::table2() };
    let m = modes(p, Scheme::Staggered, 30);
    let by_n = |n: usize| -> Vec<f64> {
        m.iter().filter(|x| x.wave_number == n && x.frequency_hz < 800.0).map(|x| x.frequency_hz).collect()
    };
    // n = 0: a single mode, no partner.
    assert_eq!(by_n(0).len(), 1, "n = 0 modes below 800 Hz: {:?}", by_n(0));
    // n = 1: the pair stays together (the inextensible estimate gives zero splitting).
    let f1 = by_n(1);
    assert_eq!(f1.len(), 2);
    let split1 = (f1[1] - f1[0]).abs();
    // Measured 3.4e-4 (0.083 Hz); the continuum gives the same (tests/rotating_continuum.rs).
    assert!(split1 / f1[0] < 1e-3, "n = 1 split {split1} Hz");
    for n in 2..=6usize {
        let f = by_n(n);
        assert_eq!(f.len(), 2, "n = {n}: {f:?}");
        let nf = n as f64;
        let predicted = 2.0 * nf * omega * (nf * nf - 1.0) / (nf * nf + 1.0); // rad/s
        let split = 2.0 * PI * (f[1] - f[0]);
        println!("n = {n}: {:.3} / {:.3} Hz, split {split:.2} rad/s, estimate {predicted:.2} rad/s", f[0], f[1]);
        // The inextensible estimate is not exact (extension, shear, pre-tension): measured
        // 0.60 % to 1.38 % off for n = 2..6; bound 2 %. The exact splitting is checked against
        // the continuum in tests/rotating_continuum.rs.
        assert!((split - predicted).abs() / predicted < 0.02, "n = {n}: split {split} vs {predicted}");
        // Measured split1 / split 7.4e-5 to 3.5e-4.
        assert!(split1 < 1e-3 * split);
    }
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn matrix_structure() {
    // Loaded rotating state: M diagonal positive, C skew-symmetric.
    let (_, m) = solve(RingParams::paper_load_case(), Scheme::Staggered);
    let (M, C) = (m.M.to_dense(), m.C.to_dense());
    let n = M.nrows();
    for i in 0..n {
        for j in 0..n {
            if i == j {
                assert!(M[(i, j)] > 0.0);
            } else {
                assert_eq!(M[(i, j)], 0.0);
            }
        }
    }
    let c_scale = max_abs((0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| C[(i, j)]));
    assert!(c_scale > 0.0);
    let skew = max_abs((0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| C[(i, j)] + C[(j, i)]));
    assert!(skew <= 1e-15 * c_scale, "C + C^T = {skew}");
    // The gyroscopic term 2 rho A Omega dx/dtheta vanishes for a rigid translation of the ring
    // (x' = 0), on any mesh: here also on one whose node count is not a power of two (the
    // neighbour indices wrap differently). Exact to round-off (measured 5.8e-16 and 1.0e-15 of
    // |C|); bound 1e-14.
    for nodes in [128, 100] {
        let (ring, m) = solve(RingParams::paper_load_case().with_nodes(nodes), Scheme::Staggered);
        let (C, dim) = (m.C.to_dense(), ring.dim());
        let scale = max_abs((0..dim).flat_map(|i| (0..dim).map(move |j| (i, j))).map(|(i, j)| C[(i, j)]));
        for dir in [[1.0, 0.0], [0.0, 1.0]] {
            // Node i's velocity components of the translation: (e_r . d, e_theta . d).
            let v: Vec<f64> = (0..nodes)
                .flat_map(|i| {
                    let (er, et) = (frame::e_r(ring.theta(i)), frame::e_theta(ring.theta(i)));
                    [er[0] * dir[0] + er[1] * dir[1], et[0] * dir[0] + et[1] * dir[1], 0.0]
                })
                .collect();
            let cv = max_abs((0..dim).map(|i| (0..dim).map(|j| C[(i, j)] * v[j]).sum::<f64>()));
            assert!(cv <= 1e-14 * scale, "N = {nodes}: C v = {cv:e} for a translation");
        }
    }
    // K symmetric for the unloaded staggered ring, with and without pressure and rotation.
    for p in [RingParams::table2(), RingParams { F: 0.0, ..RingParams::paper_load_case() }] {
        let (_, m) = solve(p, Scheme::Staggered);
        let K = m.K.to_dense();
        let k_scale = max_abs((0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| K[(i, j)]));
        let asym = max_abs((0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| K[(i, j)] - K[(j, i)]));
        // Round-off: measured 1.6e-19 and 7.7e-18 of the scale; bound 1e-16.
        assert!(asym <= 1e-16 * k_scale, "K - K^T = {asym} (scale {k_scale})");
    }
}

#[test]
fn jacobian_equals_central_differences_at_a_loaded_rotating_state() {
    for scheme in [Scheme::Staggered, Scheme::Collocated] {
        let ring = Ring::new(RingParams::paper_load_case().with_nodes(48), scheme).unwrap();
        let st = ring.stationary(&NewtonOptions::default()).unwrap();
        assert!(st.q[0] < -1e-4, "the state is deformed: u(0) = {}", st.q[0]);
        let (_, jac) = ring.residual_and_jacobian(&st.q, 1.0);
        let J = jac.to_dense();
        let dim = ring.dim();
        let mut worst: f64 = 0.0;
        for j in 0..dim {
            // u, w in metres, alpha in radians: steps of 1e-7 m and 1e-7 rad.
            let d = if j % 3 == 2 { 1e-7 } else { 1e-7 * ring.params().R };
            let (mut qp, mut qm) = (st.q.clone(), st.q.clone());
            qp[j] += d;
            qm[j] -= d;
            let (rp, rm) = (ring.residual(&qp, 1.0), ring.residual(&qm, 1.0));
            let col_scale = max_abs((0..dim).map(|i| J[(i, j)]));
            for i in 0..dim {
                let fd = (rp[i] - rm[i]) / (2.0 * d);
                worst = worst.max((fd - J[(i, j)]).abs() / col_scale);
            }
        }
        println!("{scheme:?}: max |J_fd - J| / column scale = {worst:.2e}");
        // Central differences with steps of 1e-7 are at their round-off floor here (the
        // truncation error, ~d^2 |J''|, is far below): measured 3.3e-10 (staggered) and 1.9e-11
        // (collocated); bounds 15x those. Switching rotation off changes J by 9.2e-4 of the
        // column scale and pressure off by 2.2e-4, so a 0.01 % error in those terms fails.
        let bound = if scheme == Scheme::Staggered { 5e-9 } else { 3e-10 };
        assert!(worst < bound, "{scheme:?}: {worst}");
    }
}

#[test]
fn newton_converges_quadratically_on_the_paper_load_case() {
    for nodes in [128, 1024] {
        let ring = Ring::new(RingParams::paper_load_case().with_nodes(nodes), Scheme::Staggered).unwrap();
        let st = ring.stationary(&NewtonOptions::default()).unwrap();
        // Newton stops at round-off: measured 4.2e-13 (N = 128) and 4.4e-13 (N = 1024).
        assert!(st.residual_relative < 2e-12, "N = {nodes}: residual {}", st.residual_relative);
        // Increments of the final continuation step.
        let last = st.log.last().unwrap().lambda;
        assert_eq!(last, 1.0);
        let inc: Vec<f64> =
            st.log.iter().filter(|r| r.lambda == last && r.iteration > 0).map(|r| r.increment).collect();
        println!("N = {nodes}: {} iterations, increments {inc:?}", st.iterations);
        // Quadratic convergence: d_{k+1} <= C d_k^2 on the last iterations above round-off
        // (measured C 3.9 to 7.8 at N = 128 and 1024; bound 20).
        let pairs: Vec<(f64, f64)> =
            inc.windows(2).map(|w| (w[0], w[1])).filter(|&(a, b)| a < 1e-2 && b > 1e-15).collect();
        assert!(pairs.len() >= 2, "N = {nodes}: too few iterations in the asymptotic range: {inc:?}");
        for (a, b) in pairs {
            assert!(b <= 20.0 * a * a, "N = {nodes}: increment {b:e} after {a:e} is not quadratic");
        }
    }
}

#[test]
fn an_impossible_load_ends_in_a_clear_error() {
    let ring = Ring::new(RingParams { F: 1e7, ..RingParams::paper_load_case() }, Scheme::Staggered).unwrap();
    let err = ring.stationary(&NewtonOptions::default()).unwrap_err();
    let ringtire::Error::Newton(e) = &err else { panic!("not a Newton error: {err}") };
    assert!(e.load_fraction_reached < 1.0);
    assert!(e.load_fraction_attempted > e.load_fraction_reached);
    assert!(e.last_residual.is_finite());
    let msg = err.to_string();
    assert!(msg.contains("load fraction") && msg.contains("residual"), "{msg}");
    // Continuation steps must be in (0, 1] and tolerances > 0: zero is refused by name.
    for (name, opts, range) in [
        ("initial_step", NewtonOptions { initial_step: 0.0, ..Default::default() }, "(0, 1]"),
        ("min_step", NewtonOptions { min_step: 0.0, ..Default::default() }, "(0, 1]"),
        ("tol_residual", NewtonOptions { tol_residual: 0.0, ..Default::default() }, "> 0"),
    ] {
        let e = ring.stationary(&opts).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(range), "{e}");
    }
}

#[test]
fn global_equilibrium_is_exact_for_the_staggered_scheme() {
    for nodes in [16, 128, 1024] {
        let (ring, m) = solve(RingParams::paper_load_case().with_nodes(nodes), Scheme::Staggered);
        let [fx, fz] = ring.hub_force(&m.q_stationary);
        let load = ring.params().F;
        // Exact up to the round-off of the sum over the nodes and of Newton's residual:
        // measured 3.7e-15 at most; bound 3e-14.
        assert!((fz - load).abs() <= 3e-14 * load, "N = {nodes}: hub {fz} vs load {load}");
        assert!(fx.abs() <= 3e-14 * load, "N = {nodes}: horizontal hub force {fx}");
        // The static transfer is one up to the round-off of a solve with K, which grows with
        // its condition number: measured 1.2e-14 (N = 16), 9.5e-13 (128), 8.5e-12 (1024);
        // bounds about 4x those.
        let tol = match nodes {
            16 => 1e-13,
            128 => 4e-12,
            _ => 3e-11,
        };
        let h = m.frf(&[0.0], &Damping::default()).unwrap()[0];
        assert!((h.zz().re - 1.0).abs() <= tol && h.zz().im.abs() <= tol, "N = {nodes}: H_zz(0) = {}", h.zz());
        assert!((h.xx().re - 1.0).abs() <= tol, "N = {nodes}: H_xx(0) = {}", h.xx());
        assert!(h.xz().norm() <= tol && h.zx().norm() <= tol);
        // With damping, the static transfer is still exactly one (measured 1.2e-14, 1.1e-13,
        // 3.9e-12).
        let d = Damping { loss_factor: 0.05, alpha_m: 10.0, beta_k: 1e-5 };
        let hd = m.frf(&[0.0], &d).unwrap()[0];
        assert!((hd.zz() - faer::c64::new(1.0, 0.0)).norm() <= tol, "damped H_zz(0) = {}", hd.zz());
    }
    let mut imbalance = Vec::new();
    for nodes in [64, 128] {
        let (ring, m) = solve(RingParams::paper_load_case().with_nodes(nodes), Scheme::Collocated);
        let fz = ring.hub_force(&m.q_stationary)[1];
        let h = m.frf(&[0.0], &Damping::default()).unwrap()[0].zz();
        println!(
            "collocated N = {nodes}: hub / load - 1 = {:.3e}, H_zz(0) - 1 = {:.3e}",
            fz / ring.params().F - 1.0,
            h.re - 1.0
        );
        imbalance.push((fz / ring.params().F - 1.0).abs());
    }
    // The paper's collocated scheme does not balance the load (measured 1.7e-2 at N = 64,
    // 2.4e-3 at 128: it falls by 7x per doubling) where the staggered one is exact to 1e-10.
    assert!(imbalance[0] > 1e-2 && imbalance[1] > 1e-3, "{imbalance:?}");
    assert!(imbalance[0] / imbalance[1] > 4.0, "{imbalance:?}");
}

#[test]
fn sparse_modes_match_a_dense_state_space_solve() {
    for base in [Base::Free, Base::Fixed] {
        let (_, m) = solve(RingParams::paper_load_case().with_nodes(32), Scheme::Staggered);
        let sparse = m.modes(20, base).unwrap();
        let keep = m.free_dofs(base);
        let (M, C, K) =
            (m.M.restrict(&keep).to_dense(), m.C.restrict(&keep).to_dense(), m.K.restrict(&keep).to_dense());
        let n = keep.len();
        // The inverse of the first-order form, in mass-scaled coordinates (x -> M^1/2 x) and
        // with the velocity scaled by w0: A^-1 = [[-Kt^-1 Ct w0, -Kt^-1 w0^2], [I, 0]] with
        // Kt = M^-1/2 K M^-1/2, Ct = M^-1/2 C M^-1/2. Its eigenvalues are w0 / lambda; dense QR
        // resolves the largest (the lowest frequencies) to working precision.
        let w0 = 2.0 * PI * 100.0;
        let sq: Vec<f64> = (0..n).map(|i| M[(i, i)].sqrt()).collect();
        let Kt = Mat::<f64>::from_fn(n, n, |i, j| K[(i, j)] / (sq[i] * sq[j]));
        let Ct = Mat::<f64>::from_fn(n, n, |i, j| C[(i, j)] / (sq[i] * sq[j]) * w0);
        let lu = Kt.partial_piv_lu();
        let Kinv_C = lu.solve(&Ct);
        let Kinv = lu.solve(Mat::<f64>::identity(n, n) * (w0 * w0));
        let A_inv = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => -Kinv_C[(i, j)],
            (true, false) => -Kinv[(i, j - n)],
            (false, true) => {
                if i - n == j {
                    1.0
                } else {
                    0.0
                }
            }
            (false, false) => 0.0,
        });
        let mut dense: Vec<f64> = A_inv
            .eigenvalues()
            .unwrap()
            .iter()
            .map(|mu| faer::c64::new(w0, 0.0) / *mu)
            .filter(|l| l.im > 0.0)
            .map(|l| l.im / (2.0 * PI))
            .collect();
        dense.sort_by(f64::total_cmp);
        // Both solves are accurate to round-off: measured 2.3e-13 at worst; bound 2e-12.
        for (s, d) in sparse.iter().zip(&dense) {
            assert!((s.frequency_hz - d).abs() <= 2e-12 * d, "{base:?}: sparse {} vs dense {d}", s.frequency_hz);
        }
    }
}

#[test]
fn frequency_response_peaks_at_the_modes_and_is_symmetric_without_rotation() {
    let p = RingParams { Omega: 0.0, ..RingParams::paper_load_case() };
    let (_, m) = solve(p, Scheme::Staggered);
    let modes = m.modes(12, Base::Free).unwrap();
    let mut peaks = 0;
    for md in &modes {
        // Modes with radial motion at the base show up in the vertical transfer.
        if md.shape[0].norm() < 0.05 {
            continue;
        }
        let f = md.frequency_hz;
        let h = m.frf(&[f * (1.0 - 1e-6)], &Damping::default()).unwrap()[0].zz().norm();
        // Undamped, 1e-6 off resonance: measured 1.7e3 to 4.5e5 (a finite static transfer is 1).
        assert!(h > 500.0, "|H_zz| = {h} next to the {f} Hz mode");
        peaks += 1;
    }
    assert!(peaks >= 3, "only {peaks} modes move the base radially");
    // Without rotation the loaded ring is symmetric: a vertical base force gives no horizontal
    // hub force.
    let freqs: Vec<f64> = (0..=40).map(|k| 10.0 * k as f64 + 0.5).collect();
    for pt in m.frf(&freqs, &Damping { loss_factor: 0.02, ..Default::default() }).unwrap() {
        // Round-off: measured 1.2e-12 at worst; bound 1e-11. With rotation the ratio is 1.5e-5
        // and more (below).
        assert!(pt.xz().norm() <= 1e-11 * pt.zz().norm().max(1.0), "{} Hz: H_xz = {}", pt.frequency_hz, pt.xz());
    }
    // With rotation it does not vanish, and at low speed it grows linearly with Omega (the
    // gyroscopic coupling).
    let cross = |omega: f64| {
        let (_, mr) = solve(RingParams { Omega: omega, ..RingParams::paper_load_case() }, Scheme::Staggered);
        let pt = mr.frf(&[150.0], &Damping { loss_factor: 0.02, ..Default::default() }).unwrap()[0];
        pt.xz().norm() / pt.zz().norm()
    };
    let (c50, c100) = (cross(50.0), cross(100.0));
    println!("|H_xz / H_zz| at 150 Hz: {c50:.3e} (50 rad/s), {c100:.3e} (100 rad/s)");
    assert!(c50 > 1e-6, "{c50}");
    // Linear up to the Omega^2 terms (centripetal pre-tension): measured ratio 2.047; bound
    // +-0.1.
    assert!((c100 / c50 - 2.0).abs() < 0.1, "ratio {}", c100 / c50);
}

#[test]
fn linear_and_nonlinear_states_agree_for_a_small_load() {
    // Without pressure and rotation the nonlinear state tends to the linear one as the load
    // vanishes; with them the nonlinear state is pre-stressed (the paper's Fig. 7 comparison)
    // and the two differ at any load.
    let small = RingParams { F: 10.0, p: 0.0, Omega: 0.0, ..RingParams::table2() };
    // Small load: the nonlinear correction is of the order of deflection / R = 6e-5 (measured
    // difference 4.7e-5; bound 2e-4).
    for (p, max_diff) in [(small, Some(2e-4)), (RingParams::paper_load_case(), None)] {
        let ring = Ring::new(p, Scheme::Staggered).unwrap();
        let lin = ring.stationary(&NewtonOptions { linear: true, ..Default::default() }).unwrap();
        let nl = ring.stationary(&NewtonOptions::default()).unwrap();
        // The linear state solves r(0) + J(0) q = 0.
        let (r0, j0) = ring.residual_and_jacobian(&vec![0.0; ring.dim()], 1.0);
        let mut res = r0.clone();
        j0.mul_add_vec(1.0, &lin.q, &mut res);
        // Round-off of the linear solve: measured 8.3e-14 and 5.5e-14; bound 1e-12. The state
        // reports the same, relative to its force scale.
        assert!(max_abs(res.iter().copied()) <= 1e-12 * ring.force_scale());
        assert_eq!(lin.force_scale, ring.force_scale());
        assert!((lin.residual_relative - lin.residual / lin.force_scale).abs() <= 1e-15 * lin.residual_relative);
        assert!(lin.residual_relative <= 1e-12, "{}", lin.residual_relative);
        // Both carry the load exactly (measured 3.3e-13 and 4.8e-14; bound 3e-12).
        assert!((ring.hub_force(&lin.q)[1] - p.F).abs() <= 3e-12 * p.F);
        // The base deflection relative to the top node (removes the uniform inflation).
        let dn = |q: &[f64]| q[0] - q[3 * (ring.nodes() / 2)];
        let diff = (dn(&lin.q) - dn(&nl.q)).abs() / dn(&nl.q).abs();
        println!(
            "p = {} Pa, load {} N: base deflection linear {:.4e} m, nonlinear {:.4e} m, difference {:.3e}",
            p.p,
            p.F,
            dn(&lin.q),
            dn(&nl.q),
            diff
        );
        match max_diff {
            Some(m) => assert!(diff < m, "load {}: {diff}", p.F),
            // The pre-stressed paper case: the states differ by 13.2 % (asserted > 5 %).
            None => assert!(diff > 0.05, "paper case: linear and nonlinear differ by only {diff}"),
        }
    }
}

/// The paper's collocated scheme locks but is consistent: under the paper's load its stationary
/// state converges at second order to the staggered one. e(N) is the relative difference of the
/// base deflection (relative to the top node) between the schemes at N nodes, where the
/// staggered error is far smaller (7.6e-5 at N = 1024): measured e = -9.2e-2, -2.8e-2, -7.3e-3
/// at N = 256, 512, 1024, ratios 3.33 and 3.79; asserted: the last ratio within [3.5, 4.3] and
/// the Richardson extrapolations of both schemes (512, 1024) within 1.5e-3 (measured 5.1e-4).
/// (Flipping the sign of N' sin(alpha) in the collocated radial row, which the unloaded ring
/// cannot see, gives the ratio 2.8 and 4.2e-3.)
#[test]
fn collocated_loaded_state_converges_to_the_staggered_one() {
    let deflection = |nodes: usize, scheme: Scheme| {
        let ring = Ring::new(RingParams::paper_load_case().with_nodes(nodes), scheme).unwrap();
        let q = ring.stationary(&NewtonOptions::default()).unwrap().q;
        q[0] - q[3 * (nodes / 2)]
    };
    let (mut e, mut stag, mut coll) = (Vec::new(), Vec::new(), Vec::new());
    for nodes in [256, 512, 1024] {
        let (s, c) = (deflection(nodes, Scheme::Staggered), deflection(nodes, Scheme::Collocated));
        e.push((c - s) / s);
        stag.push(s);
        coll.push(c);
    }
    let richardson = |x: &[f64]| (4.0 * x[2] - x[1]) / 3.0;
    let gap = (richardson(&coll) - richardson(&stag)) / richardson(&stag);
    println!(
        "collocated - staggered: {:.3e} {:.3e} {:.3e}, ratios {:.2} {:.2}; Richardson gap {gap:.2e}",
        e[0],
        e[1],
        e[2],
        e[0] / e[1],
        e[1] / e[2]
    );
    assert!((3.5..=4.3).contains(&(e[1] / e[2])), "ratio {}", e[1] / e[2]);
    assert!(gap.abs() < 1.5e-3, "Richardson gap {gap:e}");
}

/// Load continuation: from a first step of 1/10 of the load the secant predictor carries
/// Newton through four continuation steps (0.1, 0.3, 0.7, 1: the step doubles after each easy
/// one) to the state of a single step, to round-off (measured 2.0e-15 of max |q|; bound
/// 1e-12, Newton's tolerance); the steps are counted; and a state that leaves the allowed range
/// (|u| > max_displacement_ratio R) is refused with the reason.
#[test]
fn load_continuation_reaches_the_single_step_state() {
    let ring = Ring::new(RingParams::paper_load_case(), Scheme::Staggered).unwrap();
    let one = ring.stationary(&NewtonOptions::default()).unwrap();
    let cont = ring.stationary(&NewtonOptions { initial_step: 0.1, ..Default::default() }).unwrap();
    let mut lambdas: Vec<f64> = cont.log.iter().map(|r| r.lambda).collect();
    lambdas.dedup();
    let per_step: Vec<usize> =
        lambdas.iter().map(|&l| cont.log.iter().filter(|r| r.lambda == l && r.iteration > 0).count()).collect();
    println!(
        "single step: {} iterations; continuation: lambdas {lambdas:?}, iterations {per_step:?} ({} in all)",
        one.iterations, cont.iterations
    );
    assert_eq!(cont.continuation_steps, lambdas.len());
    assert_eq!(one.continuation_steps, 1);
    let scale = max_abs(one.q.iter().copied());
    let diff = max_abs(one.q.iter().zip(&cont.q).map(|(a, b)| a - b));
    println!("single step vs continuation: {:.1e} of max |q|", diff / scale);
    assert!(diff <= 1e-12 * scale, "{diff:e}");
    // The secant predictor: each step after the first starts nearer its solution than the last
    // accepted state would (the state at lambda solves the ring with p, F and Omega scaled by
    // lambda).
    let p = *ring.params();
    let at = |l: f64| {
        let r = ring.with_params(RingParams { p: l * p.p, F: l * p.F, Omega: l * p.Omega, ..p }).unwrap();
        r.stationary(&NewtonOptions::default()).unwrap().q
    };
    for k in 1..lambdas.len() {
        let predicted = cont.log.iter().find(|r| r.lambda == lambdas[k] && r.iteration == 0).unwrap().residual;
        let plain = max_abs(ring.residual(&at(lambdas[k - 1]), lambdas[k]));
        println!("lambda {:.1}: start residual {predicted:.3e} (predictor) vs {plain:.3e} (last state)", lambdas[k]);
        // Measured ratios 0.11, 0.21, 0.20.
        assert!(predicted < 0.4 * plain, "lambda {}: {predicted:e} vs {plain:e}", lambdas[k]);
    }
    assert_eq!(one.node(5), [one.q[15], one.q[16], one.q[17]]);
    // A heavy load (6e4 N, the base 8.8 cm in): the full step fails, a quarter step and two
    // more succeed, to the state a gentle start reaches.
    let heavy = Ring::new(RingParams { F: 6e4, ..RingParams::paper_load_case() }, Scheme::Staggered).unwrap();
    let hard = heavy.stationary(&NewtonOptions::default()).unwrap();
    let gentle = heavy.stationary(&NewtonOptions { initial_step: 0.05, ..Default::default() }).unwrap();
    let mut attempts: Vec<f64> = hard.log.iter().map(|r| r.lambda).collect();
    attempts.dedup();
    println!("F = 6e4 N: attempts {attempts:?}, {} steps", hard.continuation_steps);
    assert_eq!(attempts[..2], [1.0, 0.25], "{attempts:?}");
    assert_eq!(hard.continuation_steps, attempts.len() - 1);
    let scale = max_abs(hard.q.iter().copied());
    assert!(max_abs(hard.q.iter().zip(&gentle.q).map(|(a, b)| a - b)) <= 1e-12 * scale);
    // The base deflects by 4e-3 m: a range of 1e-3 R = 2.9e-4 m refuses it, 0.02 R accepts it.
    let Err(e) = ring.stationary(&NewtonOptions { max_displacement_ratio: 1e-3, ..Default::default() }) else {
        panic!("a state beyond 1e-3 R was accepted");
    };
    assert!(e.to_string().contains("leaves the model's range"), "{e}");
    assert!(ring.stationary(&NewtonOptions { max_displacement_ratio: 0.02, ..Default::default() }).is_ok());
}

/// The static contact stiffness (the FMU's longitudinal and vertical stiffness outputs): a point
/// force at the base over the displacement of the base node along it, with the wheel centre
/// held, against a dense LU solve of K (faer's partial-pivoting LU, not the sparse one) and the
/// frame's unit vectors: equal to the round-off of two solves with K (measured 5.9e-13 and
/// 1.2e-13; bound 3e-12).
#[test]
fn contact_stiffness_is_the_inverse_base_compliance() {
    let (ring, m) = solve(RingParams::paper_load_case(), Scheme::Staggered);
    let k = m.contact_stiffness().unwrap();
    let lu = m.K.to_dense().partial_piv_lu();
    for (dir, (fx, fz)) in [(1.0, 0.0), (0.0, 1.0)].into_iter().enumerate() {
        let f = ring.base_force_vector(fx, fz);
        let x = lu.solve(Mat::<f64>::from_fn(f.len(), 1, |i, _| f[i]));
        let (er, et) = (frame::e_r(0.0), frame::e_theta(0.0));
        let along = x[(0, 0)] * er[dir] + x[(1, 0)] * et[dir];
        let expected = 1.0 / along;
        println!(
            "contact stiffness [{dir}]: {:.6e} N/m, dense {expected:.6e} N/m ({:.1e})",
            k[dir],
            (k[dir] - expected).abs() / expected
        );
        assert!(expected > 0.0 && (k[dir] - expected).abs() <= 3e-12 * expected, "{} vs {expected}", k[dir]);
    }
}
