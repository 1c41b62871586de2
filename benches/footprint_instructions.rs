//! The cleat passage of `benches/footprint.rs` (the footprint contact's steps, N = 128 and 512,
//! 10 x 20 mm cleat at 20 km/h, h = 1e-4 s, from the cleat's arrival at the front of the patch
//! until it has passed 0.1 m further), as many steps on a flat road and as many point-force
//! steps, each in a function of its
//! own, so that `scripts/callgrind-footprint` counts their instructions with callgrind (a count
//! that a noisy machine does not change). Run natively (`cargo bench --bench
//! footprint_instructions`), it prints the fastest of 15 passages per step (`PASSAGES`: how
//! many; `NODES`: one ring size only).
use std::sync::Arc;
use std::time::Instant;

use ringtire::contact::{Control, Footprint, OnRoad, RoadCurve};
use ringtire::dynamics::{FootprintRing, Integrator, LinearRing, Method, Rayleigh, RingInputs};
use ringtire::{NewtonOptions, Ring, RingParams, Scheme};

const DT: f64 = 1e-4;
const RAYLEIGH: Rayleigh = Rayleigh { alpha_m: 10.0, beta_k: 2e-5 };
/// 20 km/h.
const SPEED: f64 = 20.0 / 3.6;
/// The cleat (10 mm x 20 mm) starts 0.1 m ahead of the wheel centre.
const CLEAT: f64 = 0.1;

/// The steps of one cleat passage.
fn passage_steps() -> usize {
    (0.1 / SPEED / DT) as usize
}

#[inline(never)]
fn measured_cleat(run: &mut Integrator<FootprintRing>) {
    for _ in 0..passage_steps() {
        run.advance(DT, &RingInputs::default()).unwrap();
    }
}

#[inline(never)]
fn measured_flat(run: &mut Integrator<FootprintRing>) {
    for _ in 0..passage_steps() {
        run.advance(DT, &RingInputs::default()).unwrap();
    }
}

#[inline(never)]
fn measured_point(run: &mut Integrator<LinearRing>, inputs: &RingInputs) {
    for _ in 0..passage_steps() {
        run.advance(DT, inputs).unwrap();
    }
}

fn main() {
    let reps = std::env::var("PASSAGES").map_or(15, |r| r.parse().expect("PASSAGES: a number of passages"));
    let sizes = std::env::var("NODES").map_or(vec![128usize, 512], |n| vec![n.parse().expect("NODES: a ring size")]);
    for nodes in sizes {
        let p = RingParams { Omega: SPEED / 0.285, ..RingParams::paper_load_case() }.with_nodes(nodes);
        let ring = Ring::new(p, Scheme::Staggered).unwrap();
        let cleat = RoadCurve::tabulated(
            vec![-10.0, CLEAT, CLEAT, CLEAT + 0.02, CLEAT + 0.02, 10.0],
            vec![0.0, 0.0, 0.01, 0.01, 0.0, 0.0],
        )
        .unwrap();
        let on_road = |road: RoadCurve| {
            let on = OnRoad { footprint: Footprint::default(), road: Arc::new(road), s: 0.0 };
            let st = ring.stationary_on_road(&on, Control::Load(2452.5), &NewtonOptions::default()).unwrap();
            let sys = Arc::new(FootprintRing::new(st, RAYLEIGH, None).unwrap());
            Integrator::new(sys, Method::default(), DT, RingInputs::default(), 0.0).unwrap()
        };
        let mut flat = on_road(RoadCurve::flat());
        // (past the first step, which factorises the effective matrix and forms G)
        for _ in 0..100 {
            flat.advance(DT, &RingInputs::default()).unwrap();
        }
        let mut at_cleat = on_road(cleat);
        while (CLEAT - SPEED * at_cleat.time()) > 0.04 {
            at_cleat.advance(DT, &RingInputs::default()).unwrap();
        }
        let st0 = ring.stationary(&NewtonOptions::default()).unwrap();
        let point = Arc::new(LinearRing::new(ring.linearise(&st0), RAYLEIGH).unwrap());
        let mut point = Integrator::new(point, Method::default(), DT, RingInputs::default(), 0.0).unwrap();
        let inputs = RingInputs { base_fz: 10.0, ..Default::default() };
        // (past the step at which the force jumps from 0)
        for _ in 0..100 {
            point.advance(DT, &inputs).unwrap();
        }
        let (mut cleat_us, mut flat_us, mut point_us) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
        let per_step = 1e6 / passage_steps() as f64;
        for _ in 0..reps {
            let mut run = at_cleat.clone();
            let t = Instant::now();
            measured_cleat(&mut run);
            cleat_us = cleat_us.min(t.elapsed().as_secs_f64() * per_step);
            assert_eq!(run.factorisations(), 1);
            let t = Instant::now();
            measured_flat(&mut flat);
            flat_us = flat_us.min(t.elapsed().as_secs_f64() * per_step);
            let t = Instant::now();
            measured_point(&mut point, &inputs);
            point_us = point_us.min(t.elapsed().as_secs_f64() * per_step);
        }
        println!(
            "N = {nodes}: a step of the cleat passage {cleat_us:.2} us ({:.2}x the point force's), on the flat road \
             {flat_us:.2} us ({:.2}x), of the point force {point_us:.2} us (fastest of {reps} passages of {} steps)",
            cleat_us / point_us,
            flat_us / point_us,
            passage_steps()
        );
    }
}
