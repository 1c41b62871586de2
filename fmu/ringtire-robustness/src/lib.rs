//! Evidence that the RingTire FMU survives what a simulator (or a careless user) can do to it.
//!
//! - [`RINGTIRE`]: the FMU as the in-process importer (`fmi2-importer`) sees it: the very
//!   `fmi2*` functions that `RingTire.so` exports (linked here as the `ringtire-cdylib` rlib, so
//!   the code under test is exactly the exported code), with the printf-style C logger that
//!   records every message;
//! - [`fuzz`]: the libFuzzer harness (`fuzz/`, `cargo fuzz run fmi_calls`), which decodes bytes
//!   into sequences of FMI calls with arbitrary arguments and checks the FMU's promises after
//!   each call; its corpus and every crash it found are replayed by `tests/fuzz_corpus.rs`;
//! - the tests in `tests/`: threads, bad parameters, corrupt states, numerical faults, memory
//!   (a C driver under valgrind) and long runs; `src/bin/long_run.rs` is the 10^6-step run.
//!
//! The physics and the FMI layer know nothing of this crate. Its only `unsafe` code is one
//! `mallinfo2` call; the importer's side of the C boundary is `fmi2-importer`'s.
#![deny(unsafe_code)]

pub mod fuzz;
pub mod long_run;

use std::sync::LazyLock;

pub use fmi2_importer::{Fmu, Instance, InstantiateArgs, Logger, Message, Status};
use ringtire_fmu::variables::{integer as i, real as r};

/// The RingTire FMU linked into this crate: its exported functions, its GUID, and the
/// printf-style C logger for every instance.
pub static RINGTIRE: LazyLock<Fmu> = LazyLock::new(|| {
    Fmu::new(fmi2_importer::linked!(ringtire_cdylib), ringtire_fmu::DESCRIPTION.guid(), Logger::Printf)
});

/// The vehicle load of the default experiment (start value of `load`), N.
pub const DEFAULT_LOAD: f64 = ringtire::spec::LOAD.default;

/// Instantiates, sets `reals` and `integers` in Initialization Mode and initialises: the
/// instance in Step Complete, or the failing status and the log.
pub fn initialised(name: &str, reals: &[(u32, f64)], integers: &[(u32, i32)]) -> Result<Instance, (Status, String)> {
    let mut inst = RINGTIRE.instantiate(name, false).map_err(|m| (Status::Error, format!("{m:?}")))?;
    let steps: [&dyn Fn(&mut Instance) -> Status; 2] =
        [&|i| i.setup_experiment(None, 0.0, None), &|i| i.enter_initialization_mode()];
    for step in steps {
        let s = step(&mut inst);
        if s != Status::Ok {
            return Err((s, inst.take_log()));
        }
    }
    for (vr, x) in reals {
        let s = inst.set_real(&[*vr], &[*x]);
        if s != Status::Ok {
            return Err((s, inst.take_log()));
        }
    }
    for (vr, x) in integers {
        let s = inst.set_integer(&[*vr], &[*x]);
        if s != Status::Ok {
            return Err((s, inst.take_log()));
        }
    }
    let s = inst.exit_initialization_mode();
    if s != Status::Ok {
        return Err((s, inst.take_log()));
    }
    Ok(inst)
}

/// A normal initialisation with `nodes` nodes from Instantiated (after fmi2Instantiate or
/// fmi2Reset): it must succeed and balance the load (to 1e-10 relative, as the ring-core
/// tests). Panics naming `case` otherwise.
pub fn assert_initialises(inst: &mut Instance, nodes: i32, case: &str) {
    let steps = [
        ("fmi2SetupExperiment", inst.setup_experiment(None, 0.0, None)),
        ("fmi2EnterInitializationMode", inst.enter_initialization_mode()),
        ("fmi2SetInteger(nodes)", inst.set_integer(&[i::NODES], &[nodes])),
        ("fmi2ExitInitializationMode", inst.exit_initialization_mode()),
    ];
    for (what, s) in steps {
        assert_eq!(s, Status::Ok, "{case}: after the failure, {what}: {}", inst.take_log());
    }
    let (s, y) = inst.get_real(&[r::HUB_FZ]);
    assert_eq!(s, Status::Ok);
    assert!((y[0] - DEFAULT_LOAD).abs() <= 1e-10 * DEFAULT_LOAD, "{case}: hub force {} after fmi2Reset", y[0]);
}

/// fmi2Reset, then [`assert_initialises`] and a step.
pub fn assert_recovers(inst: &mut Instance, nodes: i32, case: &str) {
    assert_eq!(inst.reset(), Status::Ok, "{case}: fmi2Reset after the failure: {}", inst.take_log());
    assert_initialises(inst, nodes, case);
    assert_eq!(inst.do_step(0.0, 1e-4), Status::Ok, "{case}: a step after fmi2Reset: {}", inst.take_log());
}

/// The outputs read by the tests, in this order.
pub const OUTPUTS: [u32; 6] = [r::HUB_FX, r::HUB_FZ, r::BASE_U, r::BASE_W, r::ENERGY, r::CONTACT_FORCE];

/// A deterministic forcing of the base (N), different per `seed`: two sines and a step.
pub fn forcing(seed: usize, t: f64) -> [f64; 2] {
    let s = seed as f64;
    let w = 2.0 * std::f64::consts::PI;
    let fz = 150.0 * (w * (40.0 + 7.0 * s) * t).sin() + if t > 0.01 { 50.0 + 5.0 * s } else { 0.0 };
    let fx = 80.0 * (w * (95.0 + 3.0 * s) * t).cos();
    [fx, fz]
}

/// Steps `inst` `n` times by `h` from `t0` with [`forcing`]`(seed)` and records the outputs
/// after each step, as raw bits. Panics with the log on any status other than fmi2OK.
pub fn drive(inst: &mut Instance, seed: usize, t0: f64, h: f64, n: usize) -> Vec<[u64; 6]> {
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let t = t0 + k as f64 * h;
        let f = forcing(seed, t); // FMI timing: the value at the step's start
        let s = inst.set_real(&[r::BASE_FX, r::BASE_FZ], &f);
        assert_eq!(s, Status::Ok, "set at step {k}: {}", inst.take_log());
        let s = inst.do_step(t, h);
        assert_eq!(s, Status::Ok, "step {k}: {}", inst.take_log());
        let (s, y) = inst.get_real(&OUTPUTS);
        assert_eq!(s, Status::Ok, "get at step {k}: {}", inst.take_log());
        out.push(std::array::from_fn(|j| y[j].to_bits()));
    }
    out
}

/// Value references of the parameters a test may want to shrink for speed.
pub mod vr {
    pub use super::i::NODES;
    pub use super::r::{HUB_FZ, LOAD, MAX_STEP};
}
