//! The footprint contact (issue 15): the ring standing and rolling on the road.
use std::f64::consts::PI;
use std::sync::Arc;

use ringtire::contact::{Control, Footprint, OnRoad, RoadCurve, RoadState};
use ringtire::dynamics::{FootprintRing, Integrator, Method, Rayleigh, RingInputs};
use ringtire::{Base, NewtonOptions, Ring, RingParams, Scheme};

const LOAD: f64 = 2452.5;

fn ring(nodes: usize, omega: f64) -> Ring {
    Ring::new(RingParams { Omega: omega, ..RingParams::paper_load_case() }.with_nodes(nodes), Scheme::Staggered)
        .unwrap()
}

/// A rectangular cleat of `height` and `length` starting at s = `start`.
fn cleat(start: f64, height: f64, length: f64) -> Arc<RoadCurve> {
    let (a, b) = (start, start + length);
    Arc::new(RoadCurve::tabulated(vec![-50.0, a, a, b, b, 50.0], vec![0.0, 0.0, height, height, 0.0, 0.0]).unwrap())
}

fn on(road: Arc<RoadCurve>, points: usize, s: f64) -> OnRoad {
    OnRoad { footprint: Footprint { points, ..Default::default() }, road, s }
}

fn loaded(ring: &Ring, on_road: &OnRoad) -> RoadState {
    ring.stationary_on_road(on_road, Control::Load(LOAD), &NewtonOptions::default()).unwrap()
}

/// Flat road, the paper's load case: exact balance at every mesh, and convergence of the
/// deflection and the contact length with N and with the contact points per element.
#[test]
fn flat_road_balance_and_convergence() {
    let mut rows = Vec::new();
    for (n, pts) in [(64, 4), (128, 4), (256, 4), (512, 4), (128, 16)] {
        let st = loaded(&ring(n, 100.0), &OnRoad::flat(Footprint { points: pts, ..Default::default() }));
        // The contact carries the load and the sidewalls carry it to the wheel centre: both exact
        // to the Newton tolerance (the staggered scheme's forces telescope).
        assert!((st.contact_force[1] - LOAD).abs() <= 1e-10 * LOAD, "N = {n}: contact force {:?}", st.contact_force);
        assert!((st.hub_force[1] - st.contact_force[1]).abs() <= 1e-10 * LOAD, "N = {n}: hub {:?}", st.hub_force);
        assert!(st.contact_force[0].abs() <= 1e-10 * LOAD && st.hub_force[0].abs() <= 1e-10 * LOAD);
        assert!((st.loaded_radius() + st.deflection() - st.free_radius).abs() < 1e-15);
        eprintln!(
            "N = {n:4}, {pts:2} points: deflection {:.4} mm, contact length {:.3} mm, vertical stiffness {:.1} kN/m",
            st.deflection() * 1e3,
            st.contact_length() * 1e3,
            st.vertical_stiffness / 1e3
        );
        rows.push((st.deflection(), st.contact_length(), st.vertical_stiffness));
    }
    // Differences fall with refinement (second order: each halving of h about a quarter), and
    // are below 1% between N = 256 and 512.
    for q in [0, 1] {
        let v = |k: usize| if q == 0 { rows[k].0 } else { rows[k].1 };
        let d: Vec<f64> = (0..3).map(|k| (v(k + 1) - v(k)).abs()).collect();
        assert!(d[1] < 0.6 * d[0] && d[2] < 0.6 * d[1], "quantity {q}: differences {d:?}");
        assert!(d[2] < 0.01 * v(3), "quantity {q}: {} against {}", d[2], v(3));
    }
    // 4 against 16 points per element at N = 128: within 1%.
    assert!((rows[1].0 - rows[4].0).abs() < 0.01 * rows[4].0);
    assert!((rows[1].1 - rows[4].1).abs() < 0.01 * rows[4].1);
    // The footprint is softer than the point force's contact stiffness (663.9 kN/m): it adds the
    // tread layer and spreads the load.
    let point = ring(128, 100.0);
    let st = point.stationary(&NewtonOptions::default()).unwrap();
    let k_point = point.linearise(&st).contact_stiffness().unwrap()[1];
    assert!((k_point - 663.9e3).abs() < 0.1e3, "{k_point}");
    assert!(rows[1].2 < k_point && rows[1].2 > 0.8 * k_point, "{} against {k_point}", rows[1].2);
}

/// The vertical stiffness is the slope of the force-deflection curve: a stationary state under
/// 2% more load deflects by about 2% of the load over the stiffness more.
#[test]
fn vertical_stiffness_is_the_slope_of_the_load_curve() {
    let r = ring(128, 100.0);
    let on_road = OnRoad::flat(Footprint::default());
    let a = loaded(&r, &on_road);
    let b = r.stationary_on_road(&on_road, Control::Load(1.02 * LOAD), &NewtonOptions::default()).unwrap();
    let secant = 0.02 * LOAD / (b.deflection() - a.deflection());
    assert!((secant - a.vertical_stiffness).abs() < 0.03 * secant, "{secant} against {}", a.vertical_stiffness);
    // Deflection control at the loaded radius gives back the load.
    let c =
        r.stationary_on_road(&on_road, Control::LoadedRadius(a.loaded_radius()), &NewtonOptions::default()).unwrap();
    assert!((c.contact_force[1] - LOAD).abs() < 1e-6 * LOAD, "{:?}", c.contact_force);
}

/// SAE J2705-like enveloping: fixed axle height, quasi-static roll (Omega = 0.01 rad/s) over a
/// 10 mm x 20 mm cleat.
#[test]
fn quasi_static_enveloping_of_a_cleat() {
    let r = ring(128, 0.01);
    let flat = loaded(&r, &OnRoad::flat(Footprint::default()));
    let radius = flat.loaded_radius();
    let (h, len, centre) = (0.01, 0.02, 1.0);
    let road = cleat(centre - 0.5 * len, h, len);
    // Wheel positions symmetric about the cleat centre: s = centre + d.
    let step = 0.004;
    let ds: Vec<f64> = (-32..=32).map(|k| k as f64 * step).collect();
    let mut fx = Vec::new();
    let mut fz = Vec::new();
    for &d in &ds {
        let st = r
            .stationary_on_road(
                &on(road.clone(), 4, centre + d),
                Control::AxleHeight(radius),
                &NewtonOptions::default(),
            )
            .unwrap();
        assert!(st.contacts.iter().all(|c| c.force > 0.0));
        fx.push(st.hub_force[0]);
        fz.push(st.hub_force[1]);
    }
    let dfz: Vec<f64> = fz.iter().map(|f| f - LOAD).collect();
    let peak = dfz.iter().fold(0.0f64, |m, x| m.max(*x));
    let k = ds.len() / 2;
    for j in 1..=k {
        assert!(
            (dfz[k + j] - dfz[k - j]).abs() <= 0.01 * peak,
            "asymmetric at d = {}: {} {}",
            ds[k + j],
            dfz[k + j],
            dfz[k - j]
        );
    }
    // The wheel at s < centre has the cleat ahead (x > 0): the road pushes back, Fx < 0 (the
    // force of the ring on the wheel centre follows the contact's), then forward.
    let (imin, imax) = (
        (0..fx.len()).min_by(|&a, &b| fx[a].total_cmp(&fx[b])).unwrap(),
        (0..fx.len()).max_by(|&a, &b| fx[a].total_cmp(&fx[b])).unwrap(),
    );
    assert!(ds[imin] < 0.0 && ds[imax] > 0.0 && fx[imin] < 0.0 && fx[imax] > 0.0, "Fx {fx:?}");
    let integral: f64 = fx.iter().sum::<f64>() * step;
    let magnitude: f64 = fx.iter().map(|f| f.abs()).sum::<f64>() * step;
    assert!(integral.abs() < 0.02 * magnitude, "{integral} against {magnitude}");
    // The single-point contact with the same static vertical stiffness would feel the whole
    // cleat height: k_v h.
    let single = flat.vertical_stiffness * h;
    assert!(peak < single, "peak {peak} N against {single} N");
    // Wider than the footprint: the force rises where the free ring, lowered by the deflection,
    // meets the cleat's top: |x| between sqrt(2 R h) and sqrt(2 R (h + deflection)).
    let first = (0..ds.len()).find(|&j| dfz[j] > 0.005 * peak).unwrap();
    let onset = -ds[first] - 0.5 * len;
    let (lo, hi) = ((2.0 * radius * h).sqrt(), (2.0 * flat.free_radius * (h + flat.deflection())).sqrt());
    eprintln!("peak {peak:.1} N (single point {single:.1} N), onset |x| = {onset:.4} m in [{lo:.4}, {hi:.4}]");
    assert!(onset > 0.9 * lo && onset < hi + step, "onset {onset}");
    assert!(2.0 * onset > flat.contact_length() + len);
}

/// Long wavelength: a road sine of 4 m wavelength at 1 m/s (0.25 Hz, three orders below the
/// tyre's first vertical mode) is followed quasi-statically: the hub force equals that of the
/// stationary states at the same road positions, within 1% of k_v times the amplitude, at 0.1 mm
/// (where it is k_v times the road height) and at 5 mm (more than the 4.6 mm static deflection
/// of this ring: the tyre lifts off at the trough).
#[test]
fn long_wavelength_road_is_followed_statically() {
    let v = 1.0;
    let r = ring(128, v / 0.285);
    for amplitude in [0.1e-3, 5e-3] {
        let (s, z): (Vec<f64>, Vec<f64>) = (0..=6000)
            .map(|k| {
                let s = -1.0 + k as f64 * 1e-3;
                (s, if s < 0.0 { 0.0 } else { amplitude * (2.0 * PI * s / 4.0).sin() })
            })
            .unzip();
        let road = Arc::new(RoadCurve::tabulated(s, z).unwrap());
        let st = loaded(&r, &on(road.clone(), 4, 0.0));
        let kv = st.vertical_stiffness;
        let radius0 = st.loaded_radius();
        let sys = Arc::new(FootprintRing::new(st, Rayleigh { alpha_m: 10.0, beta_k: 2e-5 }, Some(v)).unwrap());
        let dt = 1e-3;
        let mut it = Integrator::new(sys, Method::default(), dt, RingInputs::default(), 0.0).unwrap();
        let mut history = Vec::new();
        for _ in 0..4000 {
            it.advance(dt, &RingInputs::default()).unwrap();
            history.push((it.time(), it.outputs().ring.hub_fz));
        }
        // The stationary states at the same road positions and axle height (an independent
        // computation: no time stepping), every half second.
        let mut worst_static = 0.0f64;
        let mut worst_linear = 0.0f64;
        for k in 1..8 {
            let (t, fz) = history[500 * k - 1];
            let stat = r
                .stationary_on_road(
                    &on(road.clone(), 4, v * t),
                    Control::AxleHeight(radius0),
                    &NewtonOptions::default(),
                )
                .unwrap();
            worst_static = worst_static.max((fz - stat.hub_force[1]).abs());
            worst_linear = worst_linear.max((fz - LOAD - kv * road.height(v * t)).abs());
            if amplitude > 1e-3 && road.height(v * t) < -0.99 * amplitude {
                assert!(fz.abs() < 1e-3 * LOAD, "lift-off at the trough: {fz} N");
            }
        }
        eprintln!(
            "amplitude {amplitude} m: largest difference to the stationary states {worst_static:.3} N, to k_v z {worst_linear:.3} N \
             (k_v A = {:.1} N)",
            kv * amplitude
        );
        // 1% at 0.1 mm; 2% at 5 mm, where the tyre leaves the road and lands again (a landing is
        // an impact, whose ringing the stationary states do not have).
        let tol = if amplitude < 1e-3 { 0.01 } else { 0.02 };
        assert!(worst_static < tol * kv * amplitude, "{worst_static} N against {} N", kv * amplitude);
        if amplitude < 1e-3 {
            // k_v is the secant over +-2% of the deflection of a curve with a kink at each
            // contact point's entry: within 2%.
            assert!(worst_linear < 0.02 * kv * amplitude, "{worst_linear} N against {} N", kv * amplitude);
        }
    }
}

/// The hub force after the cleat, identified by its spectrum's peaks.
fn spectral_peaks(x: &[f64], dt: f64) -> Vec<f64> {
    let n = x.len();
    let spectrum: Vec<(f64, f64)> = (80..2400)
        .map(|k| {
            let f = 0.25 * k as f64;
            let (mut re, mut im) = (0.0, 0.0);
            for (j, v) in x.iter().enumerate() {
                let w = 0.5 - 0.5 * (2.0 * PI * j as f64 / (n - 1) as f64).cos();
                let ph = 2.0 * PI * f * j as f64 * dt;
                re += w * v * ph.cos();
                im -= w * v * ph.sin();
            }
            (f, re.hypot(im))
        })
        .collect();
    let max = spectrum.iter().fold(0.0f64, |m, s| m.max(s.1));
    (1..spectrum.len() - 1)
        .filter(|&k| {
            spectrum[k].1 > spectrum[k - 1].1 && spectrum[k].1 >= spectrum[k + 1].1 && spectrum[k].1 > 0.2 * max
        })
        .map(|k| spectrum[k].0)
        .collect()
}

/// SAE J2730-like cleat test at fixed axle height: the free vibration after the cleat rings at
/// the modes of the ring standing on the road, at 20, 40 and 60 km/h; no factorisation after the
/// first step.
#[test]
fn cleat_test_rings_at_the_modes_on_the_road() {
    for kmh in [20.0, 40.0, 60.0] {
        let v = kmh / 3.6;
        let r = ring(128, v / 0.285);
        let start = 0.2;
        let st = loaded(&r, &on(cleat(start, 0.01, 0.02), 4, 0.0));
        let modes = st.linearise().modes(12, Base::Free).unwrap();
        let sys = Arc::new(FootprintRing::new(st, Rayleigh { alpha_m: 10.0, beta_k: 2e-5 }, None).unwrap());
        let dt = 1e-4;
        let mut it = Integrator::new(sys, Method::default(), dt, RingInputs::default(), 0.0).unwrap();
        // Until the cleat is 0.1 m behind the wheel, then 0.3 s of free vibration.
        let after = (start + 0.12) / v;
        let (mut fx, mut fz) = (Vec::new(), Vec::new());
        let mut peak = 0.0f64;
        while it.time() < after + 0.3 {
            it.advance(dt, &RingInputs::default()).unwrap();
            let o = it.outputs();
            peak = peak.max(o.ring.hub_fz);
            if it.time() > after {
                fx.push(o.ring.hub_fx);
                fz.push(o.ring.hub_fz - LOAD);
            }
        }
        assert_eq!(it.factorisations(), 1);
        assert!(peak > 1.5 * LOAD, "{kmh} km/h: peak {peak}");
        for (name, x) in [("Fx", &fx), ("Fz", &fz)] {
            let peaks = spectral_peaks(x, dt);
            assert!(!peaks.is_empty());
            for f in peaks {
                let nearest = modes
                    .iter()
                    .map(|m| m.frequency_hz)
                    .min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs()))
                    .unwrap();
                eprintln!("{kmh} km/h, {name}: peak at {f} Hz, nearest mode {nearest:.2} Hz");
                assert!((f - nearest).abs() < 0.02 * nearest, "{kmh} km/h {name}: {f} Hz against {nearest} Hz");
            }
        }
    }
}

/// A cleat narrower than the node spacing (5 mm long, 5 mm high; spacing 14 mm at N = 128) is
/// felt smoothly:
/// the hub force's peak changes by less than 2% between 4 and 16 contact points per element.
#[test]
fn narrow_cleat_is_felt_smoothly() {
    let v = 20.0 / 3.6;
    let r = ring(128, v / 0.285);
    let mut peaks = Vec::new();
    for pts in [4, 16] {
        let st = loaded(&r, &on(cleat(0.2, 0.005, 0.005), pts, 0.0));
        let sys = Arc::new(FootprintRing::new(st, Rayleigh { alpha_m: 10.0, beta_k: 2e-5 }, None).unwrap());
        let dt = 1e-4;
        let mut it = Integrator::new(sys, Method::default(), dt, RingInputs::default(), 0.0).unwrap();
        let mut peak = 0.0f64;
        while it.time() < 0.3 / v {
            it.advance(dt, &RingInputs::default()).unwrap();
            peak = peak.max(it.outputs().ring.hub_fz - LOAD);
        }
        peaks.push(peak);
    }
    eprintln!("peak increments {peaks:?}");
    assert!((peaks[0] - peaks[1]).abs() < 0.02 * peaks[1], "{peaks:?}");
}

#[test]
fn bad_input_is_refused_by_name() {
    let r = ring(64, 100.0);
    let opts = NewtonOptions::default();
    let e = r
        .stationary_on_road(
            &OnRoad::flat(Footprint { stiffness: -1.0, ..Default::default() }),
            Control::Load(LOAD),
            &opts,
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("kFootprint") && e.contains("-1") && e.contains("(0, 1e12] N/m2"), "{e}");
    let e = r
        .stationary_on_road(&OnRoad::flat(Footprint { points: 0, ..Default::default() }), Control::Load(LOAD), &opts)
        .unwrap_err()
        .to_string();
    assert!(e.contains("contactPoints") && e.contains("[1, 64]"), "{e}");
    // A load far beyond what the footprint can carry within the model's range.
    let e =
        r.stationary_on_road(&OnRoad::flat(Footprint::default()), Control::Load(1e6), &opts).unwrap_err().to_string();
    assert!(e.contains("cannot carry load = 1000000 N"), "{e}");
    // A cleat taller than the free radius.
    let e =
        r.stationary_on_road(&on(cleat(0.5, 0.4, 0.02), 4, 0.0), Control::Load(LOAD), &opts).unwrap_err().to_string();
    assert!(e.contains("road height 0.4 m is outside the allowed range"), "{e}");
    let e = r
        .stationary_on_road(&OnRoad::flat(Footprint::default()), Control::LoadedRadius(-0.1), &opts)
        .unwrap_err()
        .to_string();
    assert!(e.contains("loaded radius = -0.1 m"), "{e}");
    assert!(RoadCurve::tabulated(vec![0.0, -1.0], vec![0.0, 0.0]).is_err());
    assert!(RoadCurve::tabulated(vec![0.0, 1.0], vec![0.0, f64::NAN]).is_err());
}

/// The wheel centre moved by the hub inputs over a fixed road: raised slowly by 0.5 mm (over
/// 0.5 s, three orders of magnitude slower than the first vertical mode) and held, the ring
/// on the road settles where the stationary state with the axle 0.5 mm higher is.
#[test]
fn wheel_centre_moved_by_the_hub_inputs() {
    let r = ring(128, 100.0);
    let st = loaded(&r, &OnRoad::flat(Footprint::default()));
    let h0 = st.loaded_radius();
    let sys = Arc::new(FootprintRing::new(st, Rayleigh { alpha_m: 10.0, beta_k: 2e-5 }, None).unwrap());
    let dt = 1e-3;
    let mut it = Integrator::new(sys, Method::default(), dt, RingInputs::default(), 0.0).unwrap();
    let lift = 0.5e-3;
    for k in 1..=1500 {
        let hub_z = lift * (k as f64 / 500.0).min(1.0);
        it.advance(dt, &RingInputs { hub_z, ..Default::default() }).unwrap();
    }
    let o = it.outputs();
    let higher = r
        .stationary_on_road(
            &OnRoad::flat(Footprint::default()),
            Control::AxleHeight(h0 + lift),
            &NewtonOptions::default(),
        )
        .unwrap();
    eprintln!(
        "contact force {:.3} N, hub force {:.3} N, stationary {:.3} N",
        o.contact_force[1], o.ring.hub_fz, higher.contact_force[1]
    );
    // The linearised ring about the first state against the nonlinear state 0.5 mm higher: the
    // force falls by k_v * 0.5 mm = 309 N; the two agree within 1% of that fall.
    let fall = LOAD - higher.contact_force[1];
    assert!(fall > 0.8 * 618e3 * lift, "{fall}");
    assert!((o.contact_force[1] - higher.contact_force[1]).abs() < 0.01 * fall, "{:?}", o.contact_force);
    assert!((o.ring.hub_fz - o.contact_force[1]).abs() < 0.01 * fall, "{} {}", o.ring.hub_fz, o.contact_force[1]);
}
