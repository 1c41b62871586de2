//! Benchmarks of the ring core (issue 2): stationary solve and modes.
//! Run: `cargo bench --bench core`.
use criterion::{Criterion, criterion_group, criterion_main};
use ringtire::{Base, NewtonOptions, Ring, RingParams, Scheme};

fn stationary(c: &mut Criterion) {
    for nodes in [128usize, 1024] {
        let ring = Ring::new(RingParams::paper_load_case().with_nodes(nodes), Scheme::Staggered).unwrap();
        c.bench_function(&format!("stationary paper load case N={nodes}"), |b| {
            b.iter(|| ring.stationary(&NewtonOptions::default()).unwrap())
        });
    }
}

fn modes(c: &mut Criterion) {
    let ring = Ring::new(RingParams::paper_load_case().with_nodes(256), Scheme::Staggered).unwrap();
    let m = ring.linearise(&ring.stationary(&NewtonOptions::default()).unwrap());
    c.bench_function("20 lowest modes N=256", |b| b.iter(|| m.modes(20, Base::Free).unwrap()));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = stationary, modes
}
criterion_main!(benches);
