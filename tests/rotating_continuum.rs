//! An independent reference for the loaded physics (issue 13): the continuum (Fourier) problem
//! of the inflated, rotating, unloaded ring, written from the paper's equations and not from
//! the discrete scheme, against the discrete stationary state, M, C, K and modes.
//!
//! The unloaded ring (F = 0) inflated at p and turning at Omega expands uniformly: u = u0,
//! w = alpha = 0, with the hoop force N0 of (B.2) at b = R + u0. The radial balance of (61)
//! at that state reads
//!   -N0 / R + p b (R + u0) / R - kR u0 + rho A Omega^2 (R + u0) = 0,
//! so N0 = p b (R + u0) + rho A Omega^2 R (R + u0) - kR R u0, the N0 = p b R +
//! rho A Omega^2 R^2 corrected for the share the radial springs carry.
//!
//! About that state the linearised equations have constant coefficients, so the Fourier modes
//! (u, w, alpha) = (U, W, Phi) exp(i (n theta + omega t)) separate. With D = i n standing for
//! d/dtheta, the paper's dynamic forces (E.1) at a = u' - w = 0, b = b0 = R + u0, alpha = 0 are
//!   dN = cN (U + D W) + cNa D Phi,   cN = (EA/R^2 + 3 EI/R^4) b0 - 2 EI/R^3,
//!                                    cNa = EI/R^2 - 2 EI b0/R^3,
//!   dV = cV (D U - W + b0 Phi),      cV = GA/R + GI/R^3,
//!   dM = cNa (U + D W) + cMa D Phi,  cMa = EI b0/R^2,
//! the section force Rot(alpha) (V, N) turns by the rotation: dF_R = dV - N0 Phi, dF_T = dN,
//! and the linearised (61), with the vector derivative d/dtheta (F_R e_R + F_T e_theta) =
//! (F_R' - F_T) e_R + (F_T' + F_R) e_theta, the follower pressure, the springs (57), the
//! centripetal terms (59)-(60) and the gyroscopic terms (75)-(76), is
//!   -omega^2 M Q + i omega C(n) Q + K(n) Q = 0,  K(n) = -L(n),
//!   L_R = (D dF_R - dF_T)/R + p b (U + D W)/R - kR U - rho A Omega^2 (D^2 U - 2 D W - U),
//!   L_T = (D dF_T + dF_R)/R - p b (D U - W)/R - ktheta W - rho A Omega^2 (D^2 W + 2 D U - W),
//!   L_M = D dM/R + (N0 (D U - W) - b0 (dV - N0 Phi))/R - rho I Omega^2 D^2 Phi,
//!   C(n) Q = (2 rho A Omega (D U - W), 2 rho A Omega (U + D W), 2 rho I Omega D Phi).
//! For each n >= 0 the six roots give the three branches in both travelling directions (a
//! root omega < 0 at +n is the wave at -n).
//!
//! Run in release mode (`cargo test --release`).
#![allow(non_snake_case)]

use std::f64::consts::PI;

use faer::{Mat, c64};
use ringtire::{Base, Matrices, NewtonOptions, Ring, RingParams, Scheme};

/// The uniform expansion u0 (m) and hoop force N0 (N) of the unloaded ring, by Newton on the
/// radial balance above with N0(b0) of (B.2) at a = 0, alpha = 0, alpha' = 0.
fn uniform_state(p: &RingParams) -> (f64, f64) {
    let (R, E, A, I) = (p.R, p.E, p.A(), p.I());
    let (EA, EI) = (E * A, E * I);
    // (B.2): N = (b^2 - R^2) EA/(2R^2) + b^2 3EI/(2R^4) - b 2EI/R^3 + EI/(2R^2).
    let hoop = |b: f64| {
        (b * b - R * R) * EA / (2.0 * R * R) + b * b * 3.0 * EI / (2.0 * R.powi(4)) - b * 2.0 * EI / R.powi(3)
            + EI / (2.0 * R * R)
    };
    let dhoop = |b: f64| b * EA / (R * R) + b * 3.0 * EI / R.powi(4) - 2.0 * EI / R.powi(3);
    let rhoAO2 = p.rho * A * p.Omega * p.Omega;
    let balance = |u: f64| -hoop(R + u) / R + p.p * p.b * (R + u) / R - p.kR * u + rhoAO2 * (R + u);
    let dbalance = |u: f64| -dhoop(R + u) / R + p.p * p.b / R - p.kR + rhoAO2;
    let mut u0 = 0.0;
    for _ in 0..50 {
        let du = -balance(u0) / dbalance(u0);
        u0 += du;
        if du.abs() < 1e-16 * R {
            break;
        }
    }
    (u0, hoop(R + u0))
}

/// The continuum M, C(n), K(n) (3 x 3, complex) of the header, per unit length.
fn continuum_operators(p: &RingParams, n: i32) -> ([f64; 3], [[c64; 3]; 3], [[c64; 3]; 3]) {
    let (R, E, G, A, I) = (p.R, p.E, p.G(), p.A(), p.I());
    let (EA, EI) = (E * A, E * I);
    let (u0, N0) = uniform_state(p);
    let b0 = R + u0;
    let cN = (EA / (R * R) + 3.0 * EI / R.powi(4)) * b0 - 2.0 * EI / R.powi(3);
    let cNa = EI / (R * R) - 2.0 * EI * b0 / R.powi(3);
    let cMa = EI * b0 / (R * R);
    let cV = G * A / R + G * I / R.powi(3);
    let pb = p.p * p.b;
    let (rA, rI) = (p.rho * A, p.rho * I);
    let O = p.Omega;
    let D = c64::new(0.0, n as f64);
    let one = c64::new(1.0, 0.0);
    // The residual L applied to the unit vectors U, W, Phi: column j of L.
    let apply = |Q: [c64; 3]| -> [c64; 3] {
        let [U, W, Phi] = Q;
        let e = U + D * W; // u + w'
        let g = D * U - W; // u' - w
        let dN = e * cN + D * Phi * cNa;
        let dV = (g + Phi * b0) * cV;
        let dM = e * cNa + D * Phi * cMa;
        let dFR = dV - Phi * N0;
        let dFT = dN;
        let LR = (D * dFR - dFT) / R + e * (pb / R) - U * p.kR - (D * D * U - D * W * 2.0 - U) * (rA * O * O);
        let LT = (D * dFT + dFR) / R - g * (pb / R) - W * p.ktheta - (D * D * W + D * U * 2.0 - W) * (rA * O * O);
        let LM = D * dM / R + (g * N0 - (dV - Phi * N0) * b0) / R - D * D * Phi * (rI * O * O);
        [LR, LT, LM]
    };
    let gyro = |Q: [c64; 3]| -> [c64; 3] {
        let [U, W, Phi] = Q;
        [(D * U - W) * (2.0 * rA * O), (U + D * W) * (2.0 * rA * O), D * Phi * (2.0 * rI * O)]
    };
    let zero = c64::new(0.0, 0.0);
    let mut K = [[zero; 3]; 3];
    let mut C = [[zero; 3]; 3];
    for j in 0..3 {
        let mut Q = [zero; 3];
        Q[j] = one;
        let (l, c) = (apply(Q), gyro(Q));
        for i in 0..3 {
            K[i][j] = -l[i];
            C[i][j] = c[i];
        }
    }
    ([rA, rA, rI], C, K)
}

/// The continuum frequencies (Hz) of wave number n >= 0, in both travelling directions:
/// the six roots of -omega^2 M + i omega C(n) + K(n), as |omega| / (2 pi), ascending.
/// For n = 0 the two directions coincide and each frequency is given once.
fn continuum_frequencies(p: &RingParams, n: usize) -> Vec<f64> {
    let (M, C, K) = continuum_operators(p, n as i32);
    quadratic_frequencies(&M, &C, &K, n == 0)
}

/// The roots omega (as |omega| / (2 pi), Hz, ascending) of -omega^2 M + i omega C + K with a
/// diagonal M. Balanced first-order form: with Kt = M^-1/2 K M^-1/2, Ct = M^-1/2 C M^-1/2,
/// y = (x, s x / w) and s = i omega, y' = A y with A = [[0, w I], [-Kt / w, -Ct]], where w is
/// the square root of Kt's largest diagonal entry, so that both blocks have the size of the
/// largest root (unbalanced, the 1183 Hz root of n = 1 comes out 0.3 Hz off).
fn quadratic_frequencies(M: &[f64; 3], C: &[[c64; 3]; 3], K: &[[c64; 3]; 3], pairs: bool) -> Vec<f64> {
    let sc = |i: usize, j: usize| 1.0 / (M[i] * M[j]).sqrt();
    let w = (0..3).map(|i| K[i][i].re * sc(i, i)).fold(0.0, f64::max).sqrt();
    let A = Mat::<c64>::from_fn(6, 6, |i, j| match (i < 3, j < 3) {
        (true, true) => c64::new(0.0, 0.0),
        (true, false) => c64::new(if j - 3 == i { w } else { 0.0 }, 0.0),
        (false, true) => -K[i - 3][j] * (sc(i - 3, j) / w),
        (false, false) => -C[i - 3][j - 3] * sc(i - 3, j - 3),
    });
    let s = A.eigenvalues().unwrap();
    let scale = s.iter().map(|l| l.norm()).fold(0.0, f64::max);
    for l in &s {
        // Conservative gyroscopic system: purely imaginary roots, to round-off (measured
        // 1.6e-16 of the largest root; bound 2e-15).
        assert!(l.re.abs() <= 2e-15 * scale, "root {l}");
    }
    let mut f: Vec<f64> = s.iter().map(|l| l.im.abs() / (2.0 * PI)).collect();
    f.sort_by(f64::total_cmp);
    if pairs {
        // n = 0: roots +-omega, keep one of each pair.
        f = f.chunks(2).map(|c| 0.5 * (c[0] + c[1])).collect();
    }
    f
}

fn linearise(p: RingParams) -> (Ring, Vec<f64>, Matrices) {
    linearise_with(p, Scheme::Staggered)
}

fn linearise_with(p: RingParams, scheme: Scheme) -> (Ring, Vec<f64>, Matrices) {
    let ring = Ring::new(p, scheme).unwrap();
    let st = ring.stationary(&NewtonOptions::default()).unwrap();
    let m = ring.linearise(&st);
    (ring, st.q, m)
}

/// Discrete modes by wave number: for each n in 0..=n_max the frequencies (Hz) below f_max.
fn discrete_by_wave_number(m: &Matrices, n_max: usize, f_max: f64, count: usize) -> Vec<Vec<f64>> {
    let modes = m.modes(count, Base::Free).unwrap();
    assert!(modes.last().unwrap().frequency_hz > f_max, "ask for more than {count} modes");
    (0..=n_max)
        .map(|n| {
            modes.iter().filter(|x| x.wave_number == n && x.frequency_hz < f_max).map(|x| x.frequency_hz).collect()
        })
        .collect()
}

/// The load cases: inflated and rotating as users run them (the paper's p and Omega), a hard
/// case (higher pressure and speed), and pressure or rotation alone.
fn cases() -> Vec<(&'static str, RingParams)> {
    let base = RingParams::table2();
    vec![
        ("p = 2.5 bar, Omega = 100 rad/s", RingParams { p: 2.5e5, Omega: 100.0, ..base }),
        ("p = 3.5 bar, Omega = 150 rad/s", RingParams { p: 3.5e5, Omega: 150.0, ..base }),
        ("p = 2.5 bar, Omega = 0", RingParams { p: 2.5e5, ..base }),
        ("p = 0, Omega = 120 rad/s", RingParams { Omega: 120.0, ..base }),
    ]
}

/// Bound on the departure of the discrete uniform state from the continuum's (measured up to
/// 2.7e-13 of u0: Newton's round-off).
const UNIFORM: f64 = 1e-12;

#[test]
fn uniform_expansion_and_hoop_force_match_the_continuum() {
    for (name, p) in cases() {
        for nodes in [128, 256] {
            let (_, q, _) = linearise(p.with_nodes(nodes));
            let (u0, N0) = uniform_state(&p);
            // The staggered scheme represents the circle exactly (chord times kappa/h, exact
            // pressure hoop force): the uniform state agrees to Newton's tolerance.
            let du = (0..nodes).map(|i| (q[3 * i] - u0).abs()).fold(0.0, f64::max) / u0.abs();
            let dw =
                (0..nodes).map(|i| q[3 * i + 1].abs().max(q[3 * i + 2].abs() * p.R)).fold(0.0, f64::max) / u0.abs();
            println!("{name}, N = {nodes}: max |u - u0| / u0 = {du:.1e}, max(|w|, R |alpha|) / u0 = {dw:.1e}");
            assert!(du <= UNIFORM && dw <= UNIFORM, "{name}, N = {nodes}: {du:e}, {dw:e}");
            let approx = p.p * p.b * p.R + p.rho * p.A() * p.Omega * p.Omega * p.R * p.R;
            if nodes == 128 {
                println!("{name}: u0 = {:.4e} m, N0 = {N0:.2} N (p b R + rho A Omega^2 R^2 = {approx:.2} N)", u0);
            }
        }
    }
}

/// The symbol of a block-cyclic matrix at wave number n: sum over j of the 3x3 block (0, j)
/// times exp(i n theta_j), i.e. what the matrix does to (U, W, Phi) exp(i n theta).
fn symbol(a: &Mat<f64>, nodes: usize, n: i32) -> [[c64; 3]; 3] {
    let mut s = [[c64::new(0.0, 0.0); 3]; 3];
    for j in 0..nodes {
        let phase = 2.0 * PI * (n as f64) * j as f64 / nodes as f64;
        let z = c64::new(phase.cos(), phase.sin());
        for r in 0..3 {
            for c in 0..3 {
                s[r][c] += z * a[(r, 3 * j + c)];
            }
        }
    }
    s
}

/// The Richardson combination (4 X_256 - X_128) / 3 of a second-order quantity leaves the
/// fourth-order term, which for wave number n grows like ((n^2 + 1) h^2)^2 (h = 2 pi / 128).
/// Bounds on the constant in front of it, each about 4 times the worst measured over the four
/// load cases and n = 0..8 (entries of K and C: 4.9e-3 and 1.0e-2; frequencies: 1.3e-3).
const RICHARDSON_SYMBOL: f64 = 0.05;
const RICHARDSON_MODES: f64 = 5e-3;

/// The coarse mesh's node spacing h, rad.
const H128: f64 = 2.0 * PI / 128.0;

/// ((n^2 + 1) h^2)^2 at h = H128: the size of the fourth-order term left by Richardson.
fn fourth_order(n: usize) -> f64 {
    (((n * n + 1) as f64) * H128 * H128).powi(2)
}

/// Every entry of the discrete K, C, M at wave number n against the continuum operators. The
/// staggered scheme's symbols differ from the continuum by O((n h)^2) (mid-point differences
/// 2 sin(n h / 2) / h for d/dtheta, averages cos(n h / 2)), so the Richardson combination must
/// agree to RICHARDSON_SYMBOL ((n^2 + 1) h^2)^2 of each entry's own size (of 1e-6 of the
/// block's largest entry where the continuum entry vanishes): 1.2e-6 at n = 1, 1.2e-3 at
/// n = 8. A 1 % change in a term moves the entries it enters by up to 1e-2 of their size.

#[test]
fn stiffness_gyroscopic_and_mass_symbols_converge_to_the_continuum() {
    symbols_converge(Scheme::Staggered);
}

/// The paper's collocated scheme locks (its modes converge slowly), but its operators are
/// consistent: the same entry-wise check holds.
#[test]
fn collocated_symbols_converge_to_the_continuum() {
    symbols_converge(Scheme::Collocated);
}

fn symbols_converge(scheme: Scheme) {
    for (name, p) in cases() {
        let discrete: Vec<(usize, [Mat<f64>; 3])> = [128usize, 256]
            .iter()
            .map(|&nodes| {
                let (_, _, m) = linearise_with(p.with_nodes(nodes), scheme);
                (nodes, [m.K.to_dense(), m.C.to_dense(), m.M.to_dense()])
            })
            .collect();
        let mut worst = [0.0f64; 3];
        let mut worst_raw = [0.0f64; 3];
        for n in 0..=8i32 {
            let (M, C, K) = continuum_operators(&p, n);
            let mut Md = [[c64::new(0.0, 0.0); 3]; 3];
            for i in 0..3 {
                Md[i][i] = c64::new(M[i], 0.0);
            }
            for (which, reference) in [K, C, Md].iter().enumerate() {
                let coarse = symbol(&discrete[0].1[which], discrete[0].0, n);
                let fine = symbol(&discrete[1].1[which], discrete[1].0, n);
                let big = reference.iter().flatten().map(|z| z.norm()).fold(0.0, f64::max);
                if big == 0.0 {
                    // C at Omega = 0.
                    let d = fine.iter().flatten().map(|z| z.norm()).fold(0.0, f64::max);
                    assert!(d == 0.0, "{scheme:?}, {name}: C at Omega = 0 is {d}");
                    continue;
                }
                for r in 0..3 {
                    for c in 0..3 {
                        let exact = reference[r][c];
                        let richardson = (fine[r][c] * 4.0 - coarse[r][c]) / 3.0;
                        let scale = exact.norm().max(1e-6 * big);
                        let nh4 = fourth_order(n as usize);
                        let err = (richardson - exact).norm() / scale / nh4;
                        let raw = (fine[r][c] - exact).norm() / scale;
                        worst[which] = worst[which].max(err);
                        worst_raw[which] = worst_raw[which].max(raw);
                        assert!(
                            err < RICHARDSON_SYMBOL,
                            "{scheme:?}, {name}: {} ({r}, {c}) at n = {n}: Richardson {richardson} vs continuum {exact} ({err:.2e})",
                            ["K", "C", "M"][which]
                        );
                    }
                }
            }
        }
        println!(
            "{scheme:?}, {name}: worst entry error, Richardson / ((n^2 + 1) h^2)^2 and N = 256 alone: K {:.1e}, {:.1e}; C {:.1e}, {:.1e}; M {:.1e}, {:.1e}",
            worst[0], worst_raw[0], worst[1], worst_raw[1], worst[2], worst_raw[2]
        );
    }
}

/// The discrete modes of wave number n = 0..8 (all branches below 2 kHz, both directions: 22
/// frequencies per case) against the continuum roots, at N = 128 and 256. Second order: the
/// error at N = 128 is 4 times the error at 256 (measured ratios 3.81 to 4.10, asserted within
/// [3.7, 4.3] where the error at 256 exceeds 1e-6), each error at N = 128 is below
/// 0.2 (max(n, 1) h)^2 (measured constant 0.139 at worst, the n = 1 branch near 1.26 kHz), and the
/// Richardson extrapolation agrees within RICHARDSON_MODES ((n^2 + 1) h^2)^2 (1.2e-7 at n = 1,
/// 1.2e-4 at n = 8).
#[test]
fn rotating_pressurised_modes_converge_to_the_continuum() {
    let (n_max, f_max) = (8usize, 2000.0);
    for (name, p) in cases() {
        let expected: Vec<Vec<f64>> =
            (0..=n_max).map(|n| continuum_frequencies(&p, n).into_iter().filter(|&f| f < f_max).collect()).collect();
        let count: usize =
            (0..=60).map(|n| continuum_frequencies(&p, n).iter().filter(|&&f| f < f_max).count()).sum::<usize>() + 4;
        let by_n: Vec<Vec<Vec<f64>>> = [128usize, 256]
            .iter()
            .map(|&nodes| discrete_by_wave_number(&linearise(p.with_nodes(nodes)).2, n_max, f_max, count))
            .collect();
        let (mut worst_c, mut worst_rich) = (0.0f64, 0.0f64);
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for n in 0..=n_max {
            let exact = &expected[n];
            for (k, nodes) in [128usize, 256].iter().enumerate() {
                assert_eq!(
                    by_n[k][n].len(),
                    exact.len(),
                    "{name}, N = {nodes}, n = {n}: {:?} vs {exact:?}",
                    by_n[k][n]
                );
            }
            for (j, &fc) in exact.iter().enumerate() {
                let (f128, f256) = (by_n[0][n][j], by_n[1][n][j]);
                let (e128, e256) = ((f128 - fc) / fc, (f256 - fc) / fc);
                let nh2 = ((n.max(1) as f64) * H128).powi(2);
                worst_c = worst_c.max(e128.abs() / nh2);
                assert!(e128.abs() < 0.2 * nh2, "{name}, n = {n}: {f128} Hz at N = 128 vs {fc} Hz ({e128:.2e})");
                let rich = ((4.0 * f256 - f128) / 3.0 - fc) / fc;
                let nh4 = fourth_order(n);
                worst_rich = worst_rich.max(rich.abs() / nh4);
                assert!(
                    rich.abs() < RICHARDSON_MODES * nh4,
                    "{name}, n = {n}: Richardson {} vs {fc} Hz ({rich:.2e})",
                    (4.0 * f256 - f128) / 3.0
                );
                if e256.abs() > 1e-6 {
                    let ratio = e128 / e256;
                    lo = lo.min(ratio);
                    hi = hi.max(ratio);
                    assert!((3.7..=4.3).contains(&ratio), "{name}, n = {n}, {fc} Hz: error ratio {ratio}");
                }
            }
        }
        println!(
            "{name}: worst |error| / (n h)^2 at N = 128 {worst_c:.3}, error ratio N = 128 / 256 in [{lo:.3}, {hi:.3}], Richardson {worst_rich:.1e}"
        );
    }
}

/// How pressure and speed move the n = 2..6 bending pairs: the shift of each frequency from
/// the standing, uninflated ring, discrete (Richardson of N = 128 and 256) against the continuum,
/// over a grid of pressures and speeds. The shifts are 0.55 to 232 Hz; the bound,
/// 1e-3 ((n^2 + 1) h^2)^2 (f + f0), is 3 times the worst measured (3.2e-4).
#[test]
fn pressure_and_speed_dependence_of_the_bending_pairs() {
    let richardson = |p: RingParams| -> Vec<Vec<f64>> {
        let [coarse, fine] =
            [128usize, 256].map(|nodes| discrete_by_wave_number(&linearise(p.with_nodes(nodes)).2, 6, 1000.0, 40));
        coarse.iter().zip(&fine).map(|(c, f)| c.iter().zip(f).map(|(c, f)| (4.0 * f - c) / 3.0).collect()).collect()
    };
    let base = RingParams::table2();
    let reference = richardson(base);
    let (mut worst, mut smallest, mut largest) = (0.0f64, f64::INFINITY, 0.0f64);
    for (pressure, omega) in [(1.0e5, 80.0), (2.0e5, 0.0), (2.5e5, 100.0), (3.0e5, 40.0), (3.5e5, 150.0)] {
        let p = RingParams { p: pressure, Omega: omega, ..base };
        let d = richardson(p);
        for n in 2..=6 {
            let (c0, c) = (continuum_frequencies(&base, n), continuum_frequencies(&p, n));
            let nh4 = fourth_order(n);
            for j in 0..2 {
                let (shift_d, shift_c) = (d[n][j] - reference[n][j], c[j] - c0[j]);
                let err = (shift_d - shift_c).abs() / (nh4 * (c[j] + c0[j]));
                worst = worst.max(err);
                smallest = smallest.min(shift_c.abs());
                largest = largest.max(shift_c.abs());
                assert!(
                    err <= 1e-3,
                    "p = {pressure} Pa, Omega = {omega} rad/s, n = {n}: shift {shift_d:.5} Hz vs continuum {shift_c:.5} Hz"
                );
            }
        }
    }
    println!("shifts {smallest:.2} to {largest:.2} Hz; worst error / ((n^2 + 1)^2 h^4 (f + f0)) {worst:.2e}");
}

/// The rotation and pressure terms of the residual, alone. Rotation and pressure enter the
/// stationary equations only through (59)-(60) and the follower pressure of (61), all linear in
/// (u, w, alpha); so for a state q of wave number n, r(q; Omega) - r(q; 0) - (r(0; Omega) -
/// r(0; 0)) must be the centripetal forces of q,
///   -rho A Omega^2 (u'' - 2 w' - u), -rho A Omega^2 (w'' + 2 u' - w), -rho I Omega^2 alpha'',
/// and the same difference in p the pressure forces p b (u + w') / R, -p b (u' - w) / R, 0,
/// with the exact derivatives of the Fourier fields; the elastic and spring terms cancel. The
/// uniform parts are rho A Omega^2 R and p b radially. This isolates terms too small to move a
/// frequency: rho I Omega^2 is 1e-7 of the shear stiffness in the moment row.
///
/// The discrete derivatives of wave number n differ from the exact ones by O((n h)^2): at
/// N = 1024, n = 3 ((n h)^2 = 3.4e-4) each row within 0.5 (n h)^2 of its largest value
/// (measured 0.08 to 0.30 (n h)^2, the moment row's 1/12 being the three-point second
/// difference's), both schemes; a 1 % change of a term is 29 (n h)^2. The pressure puts no
/// moment (measured 0) and the uniform parts are exact to 1e-12.
#[test]
fn rotation_and_pressure_terms_of_the_residual_are_the_papers() {
    let (n, nodes) = (3usize, 1024usize);
    let (U, W, Phi) = (1e-3, 7e-4, 2e-3);
    let nh2 = (n as f64 * 2.0 * PI / nodes as f64).powi(2);
    for scheme in [Scheme::Staggered, Scheme::Collocated] {
        let base = RingParams { F: 0.0, ..RingParams::table2() }.with_nodes(nodes);
        let q: Vec<f64> = (0..nodes)
            .flat_map(|i| {
                let t = n as f64 * 2.0 * PI * i as f64 / nodes as f64;
                [U * t.cos(), W * t.sin(), Phi * t.cos()]
            })
            .collect();
        let zero = vec![0.0; q.len()];
        let residual = |p: RingParams, q: &[f64]| Ring::new(p, scheme).unwrap().residual(q, 1.0);
        // The part linear in q and the uniform part of the difference between p and base.
        let difference = |p: RingParams| {
            let (rq, r0, bq, b0) = (residual(p, &q), residual(p, &zero), residual(base, &q), residual(base, &zero));
            let linear: Vec<f64> = (0..q.len()).map(|k| (rq[k] - r0[k]) - (bq[k] - b0[k])).collect();
            let uniform: Vec<f64> = (0..q.len()).map(|k| r0[k] - b0[k]).collect();
            (linear, uniform)
        };
        let (O, pr) = (120.0, 2.5e5);
        let (rA, rI, pb, R) = (base.rho * base.A(), base.rho * base.I(), pr * base.b, base.R);
        let nf = n as f64;
        // Exact fields and derivatives at node i: u = U cos, w = W sin, alpha = Phi cos.
        let exact = |i: usize, rotation: bool| -> [f64; 3] {
            let t = nf * 2.0 * PI * i as f64 / nodes as f64;
            let (c, s) = (t.cos(), t.sin());
            let (u, u1, u2) = (U * c, -nf * U * s, -nf * nf * U * c);
            let (w, w1, w2) = (W * s, nf * W * c, -nf * nf * W * s);
            let a2 = -nf * nf * Phi * c;
            if rotation {
                [-rA * O * O * (u2 - 2.0 * w1 - u), -rA * O * O * (w2 + 2.0 * u1 - w), -rI * O * O * a2]
            } else {
                [pb * (u + w1) / R, -pb * (u1 - w) / R, 0.0]
            }
        };
        for (rotation, p, uniform_radial) in
            [(true, RingParams { Omega: O, ..base }, rA * O * O * R), (false, RingParams { p: pr, ..base }, pb)]
        {
            let (linear, uniform) = difference(p);
            let mut worst = [0.0f64; 3];
            let mut size = [0.0f64; 3];
            for i in 0..nodes {
                let e = exact(i, rotation);
                for row in 0..3 {
                    worst[row] = worst[row].max((linear[3 * i + row] - e[row]).abs());
                    size[row] = size[row].max(e[row].abs());
                }
                let expected_uniform = [uniform_radial, 0.0, 0.0];
                for row in 0..3 {
                    assert!(
                        (uniform[3 * i + row] - expected_uniform[row]).abs() <= 1e-12 * uniform_radial,
                        "{scheme:?}, rotation {rotation}: uniform part {} at node {i}, row {row}",
                        uniform[3 * i + row]
                    );
                }
            }
            let rel: Vec<f64> =
                (0..3).map(|r| if size[r] > 0.0 { worst[r] / size[r] / nh2 } else { worst[r] }).collect();
            println!(
                "{scheme:?}, {}: row errors / (n h)^2 of the row's size: radial {:.3}, tangential {:.3}, moment {:.3}",
                if rotation { "rotation" } else { "pressure" },
                rel[0],
                rel[1],
                rel[2]
            );
            for r in 0..3 {
                if size[r] > 0.0 {
                    assert!(rel[r] < 0.5, "{scheme:?}, rotation {rotation}, row {r}: {:e}", rel[r]);
                } else {
                    assert!(worst[r] <= 1e-12 * size[0], "{scheme:?}, pressure moment {:e}", worst[r]);
                }
            }
        }
    }
}
