//! The FMU's step through its C ABI (issue 19): `fmi2SetReal(baseFz)`, `fmi2DoStep`,
//! `fmi2GetReal(hubFz)` per communication step, as a co-simulation master calls them, on the
//! default experiment (Rayleigh damping, maxStep = 1e-4 s) at N = 128 and 1024, with one
//! internal step per call (h = maxStep) and with 100; next to the library's own step of the
//! same system (`Integrator::advance`, the same matrices and damping, the outputs without the
//! energy, as the FMU publishes them), which leaves the FMI layer's and the FMU's share. Times
//! are per internal step.
//!
//! `cargo bench -p ringtire-cdylib --bench fmu_step` (criterion medians); with `COUNT=case`
//! (`fmu-128-1`, `fmu-1024-100`, `library-128`, ...) the binary instead runs 0.1 s of simulated
//! time of that case inside `measured_*` functions (after a warm-up outside them, which
//! factorises), for `scripts/callgrind-fmu-step`; with
//! `EXPORT=dir` it writes the library system's M, C (the damped gyroscopic matrix) and K in
//! Matrix Market form, the base force's load vector and the displacement after 1100 steps, for
//! `scripts/bench-scipy-newmark` (SciPy's `splu` Newmark on the same matrices).
use std::hint::black_box;
use std::sync::Arc;

use criterion::{BenchmarkId, Criterion, Throughput};
use fmi2_importer::{Fmu, Instance, Logger, Status};
use ringtire::dynamics::{Integrator, LinearRing, Method, Rayleigh, RingInputs};
use ringtire::{NewtonOptions, Ring, RingParams, Scheme};
use ringtire_fmu::variables::{integer as i, real as r};

const MAX_STEP: f64 = 1e-4;

fn fmu() -> Fmu {
    Fmu::new(fmi2_importer::linked!(ringtire_cdylib), ringtire_fmu::DESCRIPTION.guid(), Logger::Printf)
}

/// The base force of the runs: 300 N at 150 Hz (the long run's), so that the state stays
/// away from subnormal numbers.
fn force(t: f64) -> f64 {
    300.0 * (2.0 * std::f64::consts::PI * 150.0 * t).sin()
}

/// A master's view of the FMU: an initialised instance, its time and communication step.
struct Master {
    inst: Instance,
    t: f64,
    h: f64,
}

impl Master {
    fn new(fmu: &Fmu, nodes: i32, substeps: u32) -> Self {
        let inst = fmu.instantiate("bench", false).expect("instantiate");
        assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(inst.enter_initialization_mode(), Status::Ok);
        assert_eq!(inst.set_integer(&[i::NODES], &[nodes]), Status::Ok);
        assert_eq!(inst.exit_initialization_mode(), Status::Ok, "{}", inst.take_log());
        Self { inst, t: 0.0, h: MAX_STEP * f64::from(substeps) }
    }

    fn step(&mut self) -> f64 {
        self.inst.set_real(&[r::BASE_FZ], &[force(self.t)]);
        let s = self.inst.do_step(self.t, self.h);
        debug_assert_eq!(s, Status::Ok);
        self.t += self.h;
        self.inst.get_real(&[r::HUB_FZ]).1[0]
    }
}

/// The library's integrator on the FMU's system: the default tyre, the FMU's default Rayleigh
/// damping, maxStep.
fn library(nodes: usize) -> Integrator<LinearRing> {
    let ring = Ring::new(RingParams::default().with_nodes(nodes), Scheme::Staggered).expect("ring");
    let st = ring.stationary(&NewtonOptions::default()).expect("stationary state");
    let rayleigh = Rayleigh { alpha_m: ringtire::spec::ALPHA_M.default, beta_k: ringtire::spec::BETA_K.default };
    let sys = Arc::new(LinearRing::new(ring.linearise(&st), rayleigh).expect("system"));
    Integrator::new(sys, Method::default(), MAX_STEP, RingInputs::default(), 0.0).expect("integrator")
}

fn library_step(it: &mut Integrator<LinearRing>) -> f64 {
    let t = it.time();
    it.advance(MAX_STEP, &RingInputs { base_fz: force(t), ..Default::default() }).expect("step");
    it.outputs_lean().hub_fz
}

#[inline(never)]
fn measured_fmu(m: &mut Master, calls: usize) -> f64 {
    (0..calls).map(|_| m.step()).sum()
}

#[inline(never)]
fn measured_library(it: &mut Integrator<LinearRing>, steps: usize) -> f64 {
    (0..steps).map(|_| library_step(it)).sum()
}

fn bench(c: &mut Criterion) {
    let fmu = fmu();
    let mut g = c.benchmark_group("fmu_step");
    for nodes in [128usize, 1024] {
        for substeps in [1u32, 100] {
            let mut m = Master::new(&fmu, nodes as i32, substeps);
            g.throughput(Throughput::Elements(u64::from(substeps)));
            g.bench_with_input(BenchmarkId::new(format!("fmi2DoStep-{substeps}-substeps"), nodes), &nodes, |b, _| {
                b.iter(|| black_box(m.step()))
            });
        }
        let mut it = library(nodes);
        g.throughput(Throughput::Elements(1));
        g.bench_with_input(BenchmarkId::new("library", nodes), &nodes, |b, _| {
            b.iter(|| black_box(library_step(&mut it)))
        });
    }
    g.finish();
}

/// A matrix in Matrix Market coordinate form (1-based, general, real).
fn matrix_market(a: &ringtire::sparse::CscMat<f64>) -> String {
    let p = &a.pattern;
    let mut out = format!("%%MatrixMarket matrix coordinate real general\n{} {} {}\n", p.dim(), p.dim(), p.nnz());
    for j in 0..p.dim() {
        for k in p.col_ptr()[j]..p.col_ptr()[j + 1] {
            out += &format!("{} {} {:e}\n", p.row_idx()[k] + 1, j + 1, a.values[k]);
        }
    }
    out
}

/// The systems of `library(nodes)` for an independent integrator (see the module documentation).
fn export(dir: &std::path::Path) {
    std::fs::create_dir_all(dir).expect("export folder");
    for nodes in [128usize, 1024] {
        let mut it = library(nodes);
        let sys = it.system().clone();
        let write = |name: &str, text: String| {
            let (stem, ext) = name.split_once('.').expect("a file name with an extension");
            std::fs::write(dir.join(format!("{stem}-{nodes}.{ext}")), text).expect("write")
        };
        write("M.mtx", matrix_market(&sys.matrices.M));
        write("C.mtx", matrix_market(sys.damped_gyroscopic()));
        write("K.mtx", matrix_market(&sys.matrices.K));
        // The force per newton of base force (x, z) at the base node's (u, w).
        let mut f = vec![0.0; sys.matrices.M.dim()];
        f[..2].copy_from_slice(&sys.base_unit()[1]);
        let lines = |x: &[f64]| x.iter().map(|v| format!("{v:e}\n")).collect::<String>();
        write("f.txt", lines(&f));
        measured_library(&mut it, 1100);
        write("u.txt", lines(&it.state().u));
    }
}

fn main() {
    if let Ok(dir) = std::env::var("EXPORT") {
        export(std::path::Path::new(&dir));
        return;
    }
    if let Ok(case) = std::env::var("COUNT") {
        // 0.1 s of simulated time after 100 warm-up steps (the first factorisation), which are not
        // counted.
        let parts: Vec<&str> = case.split('-').collect();
        let nodes: usize =
            parts.get(1).and_then(|n| n.parse().ok()).expect("COUNT=fmu-<nodes>-<substeps> or library-<nodes>");
        let total = 1000;
        let sum = match parts[0] {
            "fmu" => {
                let substeps: u32 = parts.get(2).and_then(|n| n.parse().ok()).expect("substeps");
                let mut m = Master::new(&fmu(), nodes as i32, substeps);
                // (the warm-up, outside the measured_* functions callgrind counts in)
                (0..(100 / substeps as usize).max(1)).for_each(|_| _ = m.step());
                measured_fmu(&mut m, total / substeps as usize)
            }
            "library" => {
                let mut it = library(nodes);
                (0..100).for_each(|_| _ = library_step(&mut it));
                measured_library(&mut it, total)
            }
            other => panic!("COUNT={other}: fmu-<nodes>-<substeps> or library-<nodes>"),
        };
        println!("{case}: {total} internal steps, sum of hubFz {sum:.6e} N");
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
