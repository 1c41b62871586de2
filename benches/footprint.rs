//! The footprint contact's time step (issue 15) next to the point-force model's, at N = 128 and
//! 512: a step on a flat road (the active set holds still) and the steps of a cleat passage (the
//! active set and the normals change every step). Run: `cargo bench --bench footprint`.
use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ringtire::contact::{Control, Footprint, OnRoad, RoadCurve};
use ringtire::dynamics::{FootprintRing, Integrator, LinearRing, Method, Rayleigh, RingInputs};
use ringtire::{NewtonOptions, Ring, RingParams, Scheme};

const DT: f64 = 1e-4;
const RAYLEIGH: Rayleigh = Rayleigh { alpha_m: 10.0, beta_k: 2e-5 };
/// 20 km/h.
const SPEED: f64 = 20.0 / 3.6;
/// The cleat (10 mm x 20 mm) starts 0.1 m ahead of the wheel centre.
const CLEAT: f64 = 0.1;

fn ring(nodes: usize) -> Ring {
    let p = RingParams { Omega: SPEED / 0.285, ..RingParams::paper_load_case() }.with_nodes(nodes);
    Ring::new(p, Scheme::Staggered).unwrap()
}

fn footprint(nodes: usize, cleat: bool) -> Integrator<FootprintRing> {
    let road = if cleat {
        RoadCurve::tabulated(
            vec![-10.0, CLEAT, CLEAT, CLEAT + 0.02, CLEAT + 0.02, 10.0],
            vec![0.0, 0.0, 0.01, 0.01, 0.0, 0.0],
        )
        .unwrap()
    } else {
        RoadCurve::flat()
    };
    let on = OnRoad { footprint: Footprint::default(), road: Arc::new(road), s: 0.0 };
    let st = ring(nodes).stationary_on_road(&on, Control::Load(2452.5), &NewtonOptions::default()).unwrap();
    let sys = Arc::new(FootprintRing::new(st, RAYLEIGH, None).unwrap());
    Integrator::new(sys, Method::default(), DT, RingInputs::default(), 0.0).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("footprint step");
    for nodes in [128usize, 512] {
        let r = ring(nodes);
        let st = r.stationary(&NewtonOptions::default()).unwrap();
        let point = Arc::new(LinearRing::new(r.linearise(&st), RAYLEIGH).unwrap());
        let mut it = Integrator::new(point, Method::default(), DT, RingInputs::default(), 0.0).unwrap();
        let inputs = RingInputs { base_fz: 10.0, ..Default::default() };
        group.bench_with_input(BenchmarkId::new("point force", nodes), &nodes, |b, _| {
            b.iter(|| it.advance(DT, &inputs).unwrap())
        });
        // A flat road (the footprint at rest in the rolling frame).
        let mut flat = footprint(nodes, false);
        group.bench_with_input(BenchmarkId::new("footprint, flat road", nodes), &nodes, |b, _| {
            b.iter(|| flat.advance(DT, &RingInputs::default()).unwrap())
        });
        let start = footprint(nodes, true);
        // The cleat passage: from the cleat's arrival at the front of the footprint (x = 0.04 m)
        // until it leaves at the rear, each sample a run over it.
        let mut at_cleat = start.clone();
        while (CLEAT - SPEED * at_cleat.time()) > 0.04 {
            at_cleat.advance(DT, &RingInputs::default()).unwrap();
        }
        let passage = (0.1 / SPEED / DT) as u64;
        group.bench_with_input(BenchmarkId::new("footprint, cleat passage", nodes), &nodes, |b, _| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut done = 0;
                while done < iters {
                    let mut run = at_cleat.clone();
                    let n = passage.min(iters - done);
                    let t = Instant::now();
                    for _ in 0..n {
                        run.advance(DT, &RingInputs::default()).unwrap();
                    }
                    total += t.elapsed();
                    done += n;
                    assert_eq!(run.factorisations(), 1);
                }
                total
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
