//! Benchmarks of the speed sweeps (issue 6): the FRF map of Fig. 15 and the Campbell diagram of
//! Figs. 11-12 at N = 128, on the available cores. Run: `cargo bench --bench sweeps`.
use criterion::{Criterion, criterion_group, criterion_main};
use ringtire::analysis::{campbell, frf_map, grid};
use ringtire::{Base, Damping, NewtonOptions, RingParams, Scheme};

fn sweeps(c: &mut Criterion) {
    let p = RingParams::paper_load_case();
    let speeds = grid(0.0, 200.0, 41).unwrap();
    let freqs = grid(0.0, 400.0, 401).unwrap();
    let d = Damping { loss_factor: 0.02, ..Default::default() };
    let newton = NewtonOptions::default();
    c.bench_function("frf map N=128, 401 frequencies x 41 speeds", |b| {
        b.iter(|| frf_map(&p, Scheme::Staggered, &newton, &speeds, &freqs, &d, &|| {}).unwrap())
    });
    c.bench_function("campbell N=128, 20 modes x 41 speeds", |b| {
        b.iter(|| campbell(&p, Scheme::Staggered, &newton, &speeds, 20, Base::Free, &|| {}).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = sweeps
}
criterion_main!(benches);
