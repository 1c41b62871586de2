//! One Newmark step of the linearised ring (issue 3): the integrator (block-cyclic sparse LU),
//! the same step with faer's general sparse LU, and with a dense LU of the effective matrix.
//! Run: `cargo bench --bench step`.
use std::sync::Arc;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use faer::linalg::solvers::SolveCore;
use faer::{Conj, MatMut};
use ringtire::dynamics::{
    Extrapolation, InputSamples, Integrator, LinearRing, LinearSystem, Method, Rayleigh, RingInputs,
};
use ringtire::sparse::{CscMat, SparseLu};
use ringtire::{NewtonOptions, Ring, RingParams, Scheme};

const DT: f64 = 1e-4;

fn system(nodes: usize) -> Arc<LinearRing> {
    let ring = Ring::new(RingParams::paper_load_case().with_nodes(nodes), Scheme::Staggered).unwrap();
    let st = ring.stationary(&NewtonOptions::default()).unwrap();
    Arc::new(LinearRing::new(ring.linearise(&st), Rayleigh { alpha_m: 10.0, beta_k: 2e-5 }).unwrap())
}

/// A reference Newmark (beta = 1/4, gamma = 1/2) step with a pluggable solver, same arithmetic
/// as the integrator (acceleration form): (M + dt/2 Cd + dt^2/4 K) a_new = f - Cd v~ - K u~ with
/// u~ = u + dt v + dt^2/4 a, v~ = v + dt/2 a.
struct Reference {
    cd: CscMat<f64>,
    k: CscMat<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    u_p: Vec<f64>,
    v_p: Vec<f64>,
    rhs: Vec<f64>,
}

impl Reference {
    fn new(sys: &LinearRing) -> Self {
        let n = sys.dim();
        let mt = &sys.matrices;
        let cd = CscMat::linear_combination(&[(1.0, &mt.C), (10.0, &mt.M), (2e-5, &mt.K)]);
        let u = (0..n).map(|i| 1e-6 * (i as f64).sin()).collect();
        let z = vec![0.0; n];
        Self { cd, k: mt.K.clone(), u, v: z.clone(), a: z.clone(), u_p: z.clone(), v_p: z.clone(), rhs: z }
    }
    fn step(&mut self, solve: &mut dyn FnMut(&mut [f64])) {
        for i in 0..self.u.len() {
            self.u_p[i] = self.u[i] + DT * self.v[i] + 0.25 * DT * DT * self.a[i];
            self.v_p[i] = self.v[i] + 0.5 * DT * self.a[i];
            self.rhs[i] = 0.0;
        }
        // A constant base force keeps the state away from denormal numbers.
        self.rhs[0] = 1e4;
        self.cd.mul_add_vec(-1.0, &self.v_p, &mut self.rhs);
        self.k.mul_add_vec(-1.0, &self.u_p, &mut self.rhs);
        solve(&mut self.rhs);
        for i in 0..self.u.len() {
            self.a[i] = self.rhs[i];
            self.u[i] = self.u_p[i] + 0.25 * DT * DT * self.a[i];
            self.v[i] = self.v_p[i] + 0.5 * DT * self.a[i];
        }
    }
}

fn median_ns(mut f: impl FnMut(), reps: usize) -> f64 {
    let mut samples: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..reps {
                f();
            }
            t.elapsed().as_nanos() as f64 / reps as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("newmark step");
    for nodes in [128usize, 1024] {
        let sys = system(nodes);
        let mut it = Integrator::new(sys.clone(), Method::default(), DT, RingInputs::default(), 0.0).unwrap();
        let inputs = RingInputs { base_fz: 10.0, ..Default::default() };
        group.bench_with_input(BenchmarkId::new("integrator (block LU)", nodes), &nodes, |b, _| {
            b.iter(|| it.advance(DT, &inputs).unwrap())
        });
        // As in co-simulation with a suspension: the wheel centre moves every step (its
        // sidewall dampers receive an impulse each step).
        let mut moving = it.clone();
        let mut k = 0u64;
        group.bench_with_input(BenchmarkId::new("integrator, moving wheel centre", nodes), &nodes, |b, _| {
            b.iter(|| {
                k += 1;
                let hub_z = 1e-5 * (1e-2 * k as f64).sin();
                moving.advance(DT, &RingInputs { hub_z, ..inputs }).unwrap()
            })
        });
        // The same, as the FMU does it (FMI timing): the value at the step's start, continued
        // by the quadratic extrapolation, so that each step starts with the jump from the
        // extrapolated value to the set one (an impulse of the sidewall dampers and a change
        // of the acceleration), then follows the parabola.
        let mut fmi = it.clone();
        let mut samples = InputSamples::default();
        let mut k2 = 0u64;
        group.bench_with_input(
            BenchmarkId::new("integrator, moving wheel centre, FMI timing", nodes),
            &nodes,
            |b, _| {
                b.iter(|| {
                    k2 += 1;
                    let t = k2 as f64 * DT;
                    let value = RingInputs { hub_z: 1e-5 * (1e-2 * k2 as f64).sin(), ..inputs };
                    let path = samples.path(t, &value, &[None; 5], &[None; 5], DT, Extrapolation::Quadratic);
                    fmi.advance_along(DT, &path).unwrap();
                    samples.record(t, &value, &[None; 5]);
                })
            },
        );
        let (a, b, c) = it.effective_weights(DT);
        let keff = sys.effective_matrix(0, a, b, c);
        let mut sparse = SparseLu::new(&keff).unwrap();
        let mut r1 = Reference::new(&sys);
        group.bench_with_input(BenchmarkId::new("faer sparse LU", nodes), &nodes, |b, _| {
            b.iter(|| r1.step(&mut |x| sparse.solve_in_place(x).unwrap()))
        });
        let dense = keff.to_dense().partial_piv_lu();
        let mut r2 = Reference::new(&sys);
        let mut dense_solve = |x: &mut [f64]| {
            let n = x.len();
            dense.solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(x, n, 1));
        };
        group
            .bench_with_input(BenchmarkId::new("dense LU", nodes), &nodes, |b, _| b.iter(|| r2.step(&mut dense_solve)));
        // The ratio asked for by the issue, from medians of plain timing loops.
        let reps = if nodes > 500 { 200 } else { 2000 };
        let t_block = median_ns(|| it.advance(DT, &inputs).unwrap(), reps);
        let t_dense = median_ns(|| r2.step(&mut dense_solve), reps / 10 + 1);
        println!(
            "N = {nodes}: block-LU step {:.2} us, dense-LU step {:.2} us, ratio dense / block = {:.1}",
            t_block / 1e3,
            t_dense / 1e3,
            t_dense / t_block
        );
    }
    group.finish();
}

/// The step's two largest parts alone (the time side of `scripts/callgrind-fmu-step`'s
/// breakdown): the solve with the block-cyclic factors of the effective matrix, and the
/// internal forces K u + (C + alphaM M + betaK K) v.
fn parts(c: &mut Criterion) {
    let mut group = c.benchmark_group("step parts");
    for nodes in [128usize, 1024] {
        let sys = system(nodes);
        let it = Integrator::new(sys.clone(), Method::default(), DT, RingInputs::default(), 0.0).unwrap();
        let (a, b, c) = it.effective_weights(DT);
        let factor = sys.factorise(0, a, b, c).unwrap();
        let n = sys.dim();
        let rhs: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin()).collect();
        let mut x = rhs.clone();
        group.bench_with_input(BenchmarkId::new("block-cyclic solve", nodes), &nodes, |bch, _| {
            bch.iter(|| {
                x.copy_from_slice(&rhs);
                factor.solve_in_place(&mut x).unwrap();
            })
        });
        let u: Vec<f64> = (0..n).map(|i| 1e-6 * (0.37 * i as f64).sin()).collect();
        let v: Vec<f64> = (0..n).map(|i| 1e-3 * (0.71 * i as f64).cos()).collect();
        let mut y = vec![0.0; n];
        group.bench_with_input(BenchmarkId::new("internal forces", nodes), &nodes, |bch, _| {
            bch.iter(|| sys.internal_force_add(0, -1.0, &u, &v, &mut y))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench, parts
}
criterion_main!(benches);
