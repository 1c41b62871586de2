//! A toy FMU (a first-order lag y' = (u - y) / tau) exported into this test binary with
//! `export_fmi2!`, driven through the emitted `extern "C"` functions as an importer would.

mod common;

use std::ffi::{CStr, c_char};
use std::ptr;

use common::{Fmu, InstantiateArgs, instantiate};
use fmi2_cs::types::*;
use fmi2_cs::{
    Causality as C, Context, LogCategory, Model, ModelDescription, ModelError, ScalarVariable, Status, Store,
    UnitDefinition, Variability as V, description::BaseUnit,
};

// Real value references.
const TIME: u32 = 0;
const TAU: u32 = 1;
const Y0: u32 = 2;
const U: u32 = 3;
const Y: u32 = 4;
const RATE: u32 = 5;
const MAX_STEP: u32 = 6;
const GAIN: u32 = 7;
const Z: u32 = 8;
// Integer, Boolean, String value references.
const STEPS: u32 = 0;
const HOLD: u32 = 0;
const LABEL: u32 = 0;

static UNITS: &[UnitDefinition] =
    &[UnitDefinition::new("s", BaseUnit::ONE.s(1)), UnitDefinition::new("1/s", BaseUnit::ONE.s(-1))];

static VARS: &[ScalarVariable] = &[
    ScalarVariable::real("time", TIME, C::Independent, V::Continuous).unit("s"),
    ScalarVariable::real("tau", TAU, C::Parameter, V::Fixed)
        .description("time constant")
        .unit("s")
        .start(0.5)
        .min(1e-6),
    ScalarVariable::real("y0", Y0, C::Parameter, V::Fixed).start(0.0),
    ScalarVariable::real("u", U, C::Input, V::Continuous).start(0.0).min(-100.0).max(100.0),
    ScalarVariable::real("y", Y, C::Output, V::Continuous).depends_on(&[]).initially_depends_on(&[Y0]),
    ScalarVariable::real("rate", RATE, C::CalculatedParameter, V::Fixed).unit("1/s").initially_depends_on(&[TAU]),
    ScalarVariable::real("max_step", MAX_STEP, C::Parameter, V::Fixed).start(1.0),
    ScalarVariable::real("gain", GAIN, C::Parameter, V::Tunable).start(1.0),
    ScalarVariable::real("z", Z, C::Output, V::Continuous).depends_on(&[]).initially_depends_on(&[Y0, GAIN]),
    ScalarVariable::integer("steps", STEPS, C::Output, V::Discrete).depends_on(&[]),
    ScalarVariable::boolean("hold", HOLD, C::Input, V::Discrete).start_boolean(false),
    ScalarVariable::string("label", LABEL, C::Parameter, V::Fixed).start_string("lag"),
];

static DESC: ModelDescription = ModelDescription::new("Lag", "Lag", VARS)
    .description("first-order lag")
    .units(UNITS)
    .log_categories(&[LogCategory::new("logModel", "model messages")]);

#[derive(Clone, Debug)]
struct Lag {
    y: f64,
    steps: i32,
}

impl Lag {
    fn publish(&self, v: &mut Store) {
        v.set_real(Y, self.y);
        v.set_real(Z, v.real(GAIN) * self.y);
        v.set_integer(STEPS, self.steps);
    }
}

impl Model for Lag {
    fn description() -> &'static ModelDescription {
        &DESC
    }

    fn new() -> Self {
        Lag { y: 0.0, steps: 0 }
    }

    fn exit_initialization_mode(&mut self, v: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError> {
        self.y = v.real(Y0);
        v.set_real(RATE, 1.0 / v.real(TAU));
        self.publish(v);
        ctx.log("logModel", Status::Ok, &format!("{} initialized: 100% of y0 = {}", ctx.instance_name(), v.real(Y0)));
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
        v.set_real(RATE, 1.0 / v.real(TAU));
        if v.real(TIME) == 0.0 && self.steps == 0 {
            self.y = v.real(Y0);
        }
        self.publish(v);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Store, _t: f64, h: f64, _: &mut Context<'_>) -> Result<(), ModelError> {
        if h > v.real(MAX_STEP) {
            return Err(ModelError::discard(format!("step size {h} exceeds max_step {}", v.real(MAX_STEP))));
        }
        if !v.boolean(HOLD) {
            let u = v.real(U);
            self.y = u + (self.y - u) * (-h / v.real(TAU)).exp();
        }
        self.steps += 1;
        self.publish(v);
        Ok(())
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.y.to_bits().to_le_bytes());
        out.extend_from_slice(&self.steps.to_le_bytes());
    }

    fn restore_state(_: &Store, b: &[u8], _: &mut Context<'_>) -> Result<Self, ModelError> {
        if b.len() != 12 {
            return Err(ModelError::error(format!("state payload has {} bytes, not 12", b.len())));
        }
        Ok(Lag {
            y: f64::from_le_bytes(b[..8].try_into().unwrap()),
            steps: i32::from_le_bytes(b[8..].try_into().unwrap()),
        })
    }
}

fmi2_cs::export_fmi2!(Lag);

fn guid() -> String {
    DESC.guid()
}

/// An instance in Step Complete with tau and u set, started at 0 with stop time 10.
fn running(tau: f64, u: f64) -> Fmu {
    let f = Fmu::new("lag", &guid(), false);
    assert_eq!(f.setup(0.0, Some(10.0)), fmi2OK);
    assert_eq!(f.set_real(&[TAU, U], &[tau, u]), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    assert_eq!(f.exit_init(), fmi2OK);
    f
}

#[test]
fn the_description_is_valid_and_the_xml_carries_the_checked_guid() {
    DESC.validate().unwrap();
    let xml = fmi2_cs::model_description_xml(&DESC);
    assert!(xml.contains(&format!("guid=\"{}\"", guid())));
}

#[test]
fn platform_and_version() {
    // SAFETY: both return pointers to static NUL-terminated strings.
    let (p, v) = unsafe { (CStr::from_ptr(fmi2GetTypesPlatform()), CStr::from_ptr(fmi2GetVersion())) };
    assert_eq!(p.to_str().unwrap(), "default");
    assert_eq!(v.to_str().unwrap(), "2.0");
}

#[test]
fn a_run_matches_the_closed_form() {
    let f = Fmu::new("lag", &guid(), false);
    assert_eq!(f.setup(0.0, Some(2.0)), fmi2OK);
    let (tau, y0, u) = (0.25, 0.5, 2.0);
    assert_eq!(f.set_real(&[TAU, Y0, U], &[tau, y0, u]), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    // The calculated parameter and the outputs are available in Initialization Mode.
    assert_eq!(f.real(RATE), 4.0);
    assert_eq!(f.real(Y), y0);
    assert_eq!(f.exit_init(), fmi2OK);
    let h = 0.01;
    for k in 0..200 {
        // The importer's communication points are k * h, which drift from the layer's
        // t_prev + h by a few ULPs: accepted.
        assert_eq!(f.do_step(k as f64 * h, h), fmi2OK, "{:?}", f.messages());
        let t = (k + 1) as f64 * h;
        let exact = u + (y0 - u) * (-t / tau).exp();
        assert!((f.real(Y) - exact).abs() < 1e-12, "t = {t}");
        assert!((f.real(TIME) - t).abs() < 1e-12, "the independent variable follows time");
    }
    assert_eq!(f.get_integer(&[STEPS]), (fmi2OK, vec![200]));
    // A tunable parameter can be set between steps and takes effect on the next get.
    assert_eq!(f.set_real(&[GAIN], &[3.0]), fmi2OK);
    assert_eq!(f.real(Z), 3.0 * f.real(Y));
    let (s, t) = f.real_status(fmi2LastSuccessfulTime);
    assert_eq!(s, fmi2OK);
    assert!((t - 2.0).abs() < 1e-12);
    // The step that would end past stopTime is refused.
    assert_eq!(f.do_step(t, h), fmi2Error);
    assert!(f.last().contains("ends after stopTime 2"), "{}", f.last());
    assert!(f.records().iter().all(|r| r.instance == "lag"), "messages carry the instance name");
}

#[test]
fn terminate_then_get_then_reset() {
    let f = running(0.5, 1.0);
    assert_eq!(f.do_step(0.0, 0.1), fmi2OK);
    let y = f.real(Y);
    assert_eq!(f.terminate(), fmi2OK);
    assert_eq!(f.real(Y), y, "values can be read after fmi2Terminate");
    assert_eq!(f.do_step(0.1, 0.1), fmi2Error);
    assert!(f.last().contains("not allowed in state Terminated"), "{}", f.last());
    assert_eq!(f.reset(), fmi2OK);
    // Back to Instantiated with start values.
    assert_eq!(f.get_real(&[Y]).0, fmi2Error, "no get in Instantiated");
    // Any fmi2Error puts the instance in the Error state, from which Reset recovers.
    assert_eq!(f.enter_init(), fmi2Error);
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    assert_eq!(f.get_real(&[TAU, U, Y]), (fmi2OK, vec![0.5, 0.0, 0.0]));
    assert_eq!(f.get_integer(&[STEPS]), (fmi2OK, vec![0]));
    assert_eq!(f.exit_init(), fmi2OK);
    assert_eq!(f.do_step(0.0, 0.1), fmi2OK, "time restarted at 0");
}

fn run_recording(f: &Fmu, t0: f64, n: usize) -> Vec<(u64, u64, i32)> {
    let h = 0.05;
    (0..n)
        .map(|k| {
            let u = ((k as f64) * 0.7).sin() * 3.0;
            assert_eq!(f.set_real(&[U], &[u]), fmi2OK);
            assert_eq!(f.do_step(t0 + k as f64 * h, h), fmi2OK, "{:?}", f.messages());
            (f.real(Y).to_bits(), f.real(TIME).to_bits(), f.get_integer(&[STEPS]).1[0])
        })
        .collect()
}

#[test]
fn fmu_state_rewinds_bit_for_bit() {
    let f = running(0.3, 1.0);
    run_recording(&f, 0.0, 4);
    let t0 = f.real_status(fmi2LastSuccessfulTime).1;
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(f.get_fmu_state(&mut state), fmi2OK);
    assert!(!state.is_null());
    let first = run_recording(&f, t0, 20);
    assert_eq!(f.set_fmu_state(state), fmi2OK);
    assert_eq!(f.real_status(fmi2LastSuccessfulTime).1.to_bits(), t0.to_bits());
    assert_eq!(run_recording(&f, t0, 20), first);

    // Overwriting an existing state keeps the pointer and captures the new point.
    let mut same = state;
    assert_eq!(f.get_fmu_state(&mut same), fmi2OK);
    assert_eq!(same, state);
    let t1 = f.real_status(fmi2LastSuccessfulTime).1;
    let later = run_recording(&f, t1, 3);
    assert_eq!(f.set_fmu_state(state), fmi2OK);
    assert_eq!(run_recording(&f, t1, 3), later);

    assert_eq!(f.free_fmu_state(&mut state), fmi2OK);
    assert!(state.is_null());
}

#[test]
fn serialized_state_round_trips_and_corruption_is_rejected() {
    let f = running(0.3, 1.0);
    run_recording(&f, 0.0, 3);
    let t0 = f.real_status(fmi2LastSuccessfulTime).1;
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(f.get_fmu_state(&mut state), fmi2OK);
    let (s, bytes) = f.serialize(state);
    assert_eq!(s, fmi2OK);
    assert_eq!(&bytes[..8], fmi2_cs::STATE_MAGIC.as_slice());
    let first = run_recording(&f, t0, 10);
    assert_eq!(f.free_fmu_state(&mut state), fmi2OK);

    // Restore from bytes in another instance: same trajectory, bit for bit.
    let g = running(0.9, -1.0);
    let mut restored: fmi2FMUstate = ptr::null_mut();
    assert_eq!(g.deserialize(&bytes, &mut restored), fmi2OK, "{:?}", g.messages());
    assert_eq!(g.set_fmu_state(restored), fmi2OK);
    assert_eq!(run_recording(&g, t0, 10), first);
    // Serializing the restored state gives the same bytes.
    assert_eq!(g.serialize(restored), (fmi2OK, bytes.clone()));

    // Corruptions, each named; the instance goes to Error and a good state revives it.
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (
            {
                let mut b = bytes.clone();
                b[bytes.len() / 2] ^= 0x01;
                b
            },
            "checksum mismatch",
        ),
        (bytes[..bytes.len() - 5].to_vec(), "truncated"),
        (bytes[..12].to_vec(), "truncated"),
        (
            {
                let mut b = bytes.clone();
                b[0] = b'X';
                b
            },
            "wrong magic",
        ),
        (
            {
                let mut b = bytes.clone();
                b[8] = 9;
                b
            },
            "unsupported format version 9",
        ),
        (vec![], "truncated"),
    ];
    for (bad, needle) in cases {
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(g.deserialize(&bad, &mut s), fmi2Error);
        assert!(s.is_null());
        let msg = g.last();
        assert!(msg.starts_with("fmi2DeSerializeFMUstate: ") && msg.contains(needle), "{msg}");
        // Error state: only getters, SetFMUstate, Reset, FreeInstance.
        assert_eq!(g.do_step(0.0, 0.1), fmi2Error);
        assert!(g.last().contains("not allowed in state Error"));
        assert_eq!(g.get_real(&[Y]).0, fmi2OK);
        assert_eq!(g.set_fmu_state(restored), fmi2OK, "{:?}", g.messages());
    }
    // A too-small buffer for fmi2SerializeFMUstate.
    let mut small = vec![0u8; 4];
    // SAFETY: `small` has 4 bytes; `restored` is a state of `g`.
    let s = unsafe { fmi2SerializeFMUstate(g.c, restored, small.as_mut_ptr().cast::<c_char>(), small.len()) };
    assert_eq!(s, fmi2Error);
    assert!(g.last().contains("size is 4 but the serialized FMU state has"), "{}", g.last());
    assert_eq!(g.set_fmu_state(restored), fmi2OK);
    // A state handle from another instance is refused.
    let mut mine: fmi2FMUstate = ptr::null_mut();
    assert_eq!(f.get_fmu_state(&mut mine), fmi2OK);
    assert_eq!(g.set_fmu_state(mine), fmi2Error);
    assert!(g.last().contains("was not created by this instance"), "{}", g.last());
}

#[test]
fn discard_then_status_then_rewind_and_retry() {
    let f = running(0.5, 1.0);
    assert_eq!(f.do_step(0.0, 0.5), fmi2OK);
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(f.get_fmu_state(&mut state), fmi2OK);
    let y = f.real(Y);
    // max_step is 1: a longer step is discarded.
    assert_eq!(f.do_step(0.5, 2.0), fmi2Discard);
    assert_eq!(f.last(), "fmi2DoStep: step size 2 exceeds max_step 1");
    assert_eq!(f.last_record().status, fmi2Discard);
    assert_eq!(f.last_record().category, "logStatusDiscard");
    // What fmpy asks after a discard.
    assert_eq!(f.boolean_status(fmi2Terminated), (fmi2OK, fmi2False));
    assert_eq!(f.real_status(fmi2LastSuccessfulTime), (fmi2OK, 0.5));
    assert_eq!(f.real(Y), y, "outputs are those of the last successful step");
    assert_eq!(f.do_step(0.5, 0.5), fmi2Error, "no step in StepFailed");
    // Restore and retry with a smaller step (the master algorithm's way).
    assert_eq!(f.set_fmu_state(state), fmi2OK);
    assert_eq!(f.do_step(0.5, 0.5), fmi2OK);
    let exact = 1.0 - (-1.0f64 / 0.5).exp();
    assert!((f.real(Y) - exact).abs() < 1e-12);
    assert_eq!(f.free_fmu_state(&mut state), fmi2OK);
}

#[test]
fn all_base_types_cross_the_boundary() {
    let f = Fmu::new("types", &guid(), false);
    assert_eq!(f.set_string(&[LABEL], &["hello %s"]), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    assert_eq!(f.get_string(&[LABEL]), (fmi2OK, vec!["hello %s".to_string()]));
    assert_eq!(f.exit_init(), fmi2OK);
    assert_eq!(f.get_boolean(&[HOLD]), (fmi2OK, vec![fmi2False]));
    assert_eq!(f.set_real(&[U], &[1.0]), fmi2OK);
    assert_eq!(f.do_step(0.0, 0.1), fmi2OK);
    let y = f.real(Y);
    assert_eq!(f.set_boolean(&[HOLD], &[7]), fmi2OK, "any non-zero value is true");
    assert_eq!(f.get_boolean(&[HOLD]), (fmi2OK, vec![fmi2True]));
    assert_eq!(f.do_step(0.1, 0.1), fmi2OK);
    assert_eq!(f.real(Y), y, "hold freezes the output");
    assert_eq!(f.get_integer(&[STEPS]), (fmi2OK, vec![2]));
    // Integers, booleans and strings of outputs/fixed parameters cannot be set now.
    assert_eq!(f.set_integer(&[STEPS], &[5]), fmi2Error);
    assert!(f.last().contains("cannot set variable \"steps\" (vr 0)"), "{}", f.last());
}

#[test]
fn two_instances_do_not_share_state() {
    let a = running(0.2, 1.0);
    let b = Fmu::new("other", &guid(), false);
    assert_eq!(b.setup(0.0, None), fmi2OK);
    assert_eq!(b.set_real(&[TAU, U, Y0], &[2.0, -3.0, 1.0]), fmi2OK);
    assert_eq!(b.enter_init(), fmi2OK);
    assert_eq!(b.exit_init(), fmi2OK);
    for k in 0..50 {
        let t = k as f64 * 0.02;
        assert_eq!(a.do_step(t, 0.02), fmi2OK);
        if k % 2 == 0 {
            assert_eq!(b.do_step(t, 0.04), fmi2OK);
        }
    }
    let ya = 1.0 - (-1.0f64 / 0.2).exp();
    let yb = -3.0 + 4.0 * (-1.0f64 / 2.0).exp();
    assert!((a.real(Y) - ya).abs() < 1e-12);
    assert!((b.real(Y) - yb).abs() < 1e-12);
    assert_eq!(a.get_integer(&[STEPS]).1, vec![50]);
    assert_eq!(b.get_integer(&[STEPS]).1, vec![25]);
    // An error in one leaves the other alone, and each logs to its own environment.
    assert_eq!(b.do_step(5.0, 0.1), fmi2Error);
    assert!(a.messages().is_empty(), "{:?}", a.messages());
    assert_eq!(b.records().last().unwrap().instance, "other");
    assert_eq!(a.do_step(1.0, 0.02), fmi2OK);
    drop(b);
    assert_eq!(a.do_step(1.02, 0.02), fmi2OK);
}

fn refuse(args: InstantiateArgs<'_>, needle: &str) {
    let (c, log) = instantiate(args);
    assert!(c.is_null());
    let records = log.records.lock().unwrap().clone();
    if needle.is_empty() {
        assert!(records.is_empty());
    } else {
        let r = records.last().unwrap_or_else(|| panic!("nothing logged for {needle}"));
        assert!(r.message.contains(needle), "{}", r.message);
        assert_eq!(r.status, fmi2Error);
        assert_eq!(r.category, "logStatusError");
    }
}

#[test]
fn instantiate_refusals() {
    let g = guid();
    let mut a = InstantiateArgs::new("x", "{00000000-0000-0000-0000-000000000000}");
    refuse(InstantiateArgs { ..a }, "fmi2Instantiate: wrong GUID {00000000-0000-0000-0000-000000000000}");
    a.guid = None;
    refuse(InstantiateArgs { ..a }, "fmuGUID must not be NULL");
    let mut a = InstantiateArgs::new("x", &g);
    a.name = None;
    refuse(InstantiateArgs { ..a }, "instanceName must not be NULL");
    a.name = Some("");
    refuse(InstantiateArgs { ..a }, "instanceName must not be empty");
    let mut a = InstantiateArgs::new("x", &g);
    a.fmu_type = fmi2ModelExchange;
    refuse(InstantiateArgs { ..a }, "fmuType is 0");
    let mut a = InstantiateArgs::new("x", &g);
    a.with_callbacks = false;
    refuse(InstantiateArgs { ..a }, "");
    // Without a logger, a good call still works and a bad one is still NULL.
    let mut a = InstantiateArgs::new("x", &g);
    a.with_logger = false;
    let (c, _log) = instantiate(InstantiateArgs { ..a });
    assert!(!c.is_null());
    // SAFETY: `c` is a live instance, freed once.
    unsafe { fmi2FreeInstance(c) };
    a.guid = Some("{wrong}");
    assert!(instantiate(a).0.is_null());
}

#[test]
fn illegal_sequences() {
    let f = Fmu::new("seq", &guid(), false);
    assert_eq!(f.do_step(0.0, 0.1), fmi2Error);
    assert_eq!(
        f.last(),
        "fmi2DoStep: illegal call sequence: not allowed in state Instantiated (allowed in: StepComplete)"
    );
    assert_eq!(f.last_record().status, fmi2Error);
    // Error state: EnterInitializationMode is refused, Reset revives.
    assert_eq!(f.enter_init(), fmi2Error);
    assert!(f.last().contains("not allowed in state Error"));
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.exit_init(), fmi2Error);
    assert!(f.last().starts_with("fmi2ExitInitializationMode: illegal call sequence"));
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    assert_eq!(f.setup(0.0, None), fmi2Error);
    assert!(
        f.last().starts_with("fmi2SetupExperiment: illegal call sequence: not allowed in state InitializationMode")
    );
}

#[test]
fn set_rules_by_causality_variability_and_state() {
    let f = running(0.5, 0.0);
    assert_eq!(f.set_real(&[TAU], &[1.0]), fmi2Error);
    assert_eq!(
        f.last(),
        "fmi2SetReal: cannot set variable \"tau\" (vr 1) in state StepComplete: a fixed parameter can only be set in Instantiated or InitializationMode (only inputs and tunable parameters can be set after initialization)"
    );
    for (vr, needle) in [
        (Y, "it is computed by the FMU (causality=\"output\", initial=\"calculated\")"),
        (RATE, "it is computed by the FMU (causality=\"calculatedParameter\""),
        (TIME, "it is the independent variable"),
    ] {
        let g = Fmu::new("rules", &guid(), false);
        assert_eq!(g.set_real(&[vr], &[1.0]), fmi2Error);
        assert!(g.last().contains(needle), "{}", g.last());
    }
    // Tunable and input: fine after initialization.
    let g = running(0.5, 0.0);
    assert_eq!(g.set_real(&[GAIN, U], &[2.0, 1.0]), fmi2OK);
}

#[test]
fn argument_checks() {
    let f = running(0.5, 1.0);
    // Unknown value reference.
    assert_eq!(f.get_real(&[Y, 42]).0, fmi2Error);
    assert_eq!(f.last(), "fmi2GetReal: unknown value reference 42: Lag has no Real variable with it");
    let f = running(0.5, 1.0);
    assert_eq!(f.set_integer(&[9], &[1]), fmi2Error);
    assert!(f.last().contains("unknown value reference 9: Lag has no Integer variable"));

    // NULL arrays: fine with nvr == 0, fmi2Error otherwise.
    let f = running(0.5, 1.0);
    // SAFETY: NULL arrays with the counts given; the layer must not read them when nvr == 0.
    unsafe {
        assert_eq!(fmi2GetReal(f.c, ptr::null(), 0, ptr::null_mut()), fmi2OK);
        assert_eq!(fmi2SetReal(f.c, ptr::null(), 0, ptr::null()), fmi2OK);
        assert_eq!(fmi2GetString(f.c, ptr::null(), 0, ptr::null_mut()), fmi2OK);
        let vr = [Y];
        assert_eq!(fmi2GetReal(f.c, vr.as_ptr(), 1, ptr::null_mut()), fmi2Error);
    }
    assert_eq!(f.last(), "fmi2GetReal: argument value[] must not be NULL or misaligned");
    let f = running(0.5, 1.0);
    // SAFETY: as above.
    unsafe {
        let v = [1.0];
        assert_eq!(fmi2SetReal(f.c, ptr::null(), 1, v.as_ptr()), fmi2Error);
    }
    assert_eq!(f.last(), "fmi2SetReal: argument vr[] must not be NULL or misaligned");
    // A misaligned array (a u32 array starting at an odd byte address) is refused like NULL,
    // never read through a misaligned reference.
    let f = running(0.5, 1.0);
    let bytes = [0u8; 16];
    let odd = bytes.as_ptr().wrapping_add(if bytes.as_ptr().align_offset(4) == 0 { 1 } else { 0 });
    assert!(!odd.cast::<u32>().is_aligned());
    let mut out = [0.0f64; 1];
    // SAFETY: the pointer is misaligned on purpose; the layer must refuse it without reading.
    unsafe {
        assert_eq!(fmi2GetReal(f.c, odd.cast(), 1, out.as_mut_ptr()), fmi2Error);
    }
    assert_eq!(f.last(), "fmi2GetReal: argument vr[] must not be NULL or misaligned");
    let f = running(0.5, 1.0);
    // SAFETY: a NULL output pointer for the status value.
    unsafe {
        assert_eq!(fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, ptr::null_mut()), fmi2Error);
    }
    assert_eq!(f.last(), "fmi2GetRealStatus: argument value must not be NULL or misaligned");
    let f = running(0.5, 1.0);
    // SAFETY: a NULL FMU-state output pointer.
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, ptr::null_mut()), fmi2Error);
    }
    assert_eq!(f.last(), "fmi2GetFMUstate: argument FMUstate must not be NULL or misaligned");
    // A NULL instance is an error too (nobody to log to).
    // SAFETY: NULL is handled without being dereferenced.
    unsafe {
        assert_eq!(fmi2DoStep(ptr::null_mut(), 0.0, 0.1, fmi2True), fmi2Error);
        assert_eq!(fmi2Reset(ptr::null_mut()), fmi2Error);
        fmi2FreeInstance(ptr::null_mut());
    }
}

#[test]
fn step_argument_checks() {
    for (t, h, needle) in [
        (0.0, 0.0, "communicationStepSize must be finite and > 0, but is 0"),
        (0.0, -0.1, "communicationStepSize must be finite and > 0, but is -0.1"),
        (0.0, f64::INFINITY, "communicationStepSize must be finite and > 0, but is inf"),
        (f64::NAN, 0.1, "currentCommunicationPoint must be finite, but is NaN"),
        (0.3, 0.1, "currentCommunicationPoint 0.3 is not the end of the previous communication step, 0"),
        (1e-9, 0.1, "currentCommunicationPoint 0.000000001 is not the end"),
    ] {
        let f = running(0.5, 1.0);
        assert_eq!(f.do_step(t, h), fmi2Error);
        assert!(f.last().starts_with("fmi2DoStep: ") && f.last().contains(needle), "{}", f.last());
        assert_eq!(f.get_real(&[Y]).0, fmi2OK, "getters work in Error");
    }
    // A few ULPs of drift are accepted.
    let f = running(0.5, 1.0);
    assert_eq!(f.do_step(0.0, 0.1), fmi2OK);
    assert_eq!(f.do_step(f64::from_bits(0.1f64.to_bits() + 2), 0.1), fmi2OK);
}

#[test]
fn value_checks() {
    let f = running(0.5, 1.0);
    assert_eq!(f.set_real(&[U], &[f64::NAN]), fmi2Error);
    assert_eq!(
        f.last(),
        "fmi2SetReal: value NaN for variable \"u\" (vr 3) is not a number (allowed: finite values in [min, max] = [-100, 100])"
    );
    let f = running(0.5, 1.0);
    assert_eq!(f.set_real(&[U], &[150.0]), fmi2Error);
    assert_eq!(
        f.last(),
        "fmi2SetReal: value 150 for variable \"u\" (vr 3) is outside its range [min, max] = [-100, 100]"
    );
    // The refused value was not applied.
    assert_eq!(f.real(U), 1.0);
    let g = Fmu::new("v", &guid(), false);
    assert_eq!(g.set_real(&[TAU], &[0.0]), fmi2Error);
    assert!(g.last().contains("outside its range [min, max] = [0.000001, inf]"), "{}", g.last());
}

#[test]
fn unsupported_functions_say_why() {
    let f = running(0.5, 1.0);
    let vr = [Y];
    let known = [U];
    let seed = [1.0];
    let mut out = [0.0];
    let order = [1];
    // SAFETY: distinct arrays of one element with count 1.
    unsafe {
        assert_eq!(
            fmi2GetDirectionalDerivative(f.c, vr.as_ptr(), 1, known.as_ptr(), 1, seed.as_ptr(), out.as_mut_ptr()),
            fmi2Error
        );
    }
    assert!(f.last().contains("providesDirectionalDerivative=\"false\""), "{}", f.last());
    for which in 0..3 {
        let f = running(0.5, 1.0);
        // SAFETY: arrays of one element with count 1.
        let s = unsafe {
            match which {
                0 => fmi2SetRealInputDerivatives(f.c, vr.as_ptr(), 1, order.as_ptr(), seed.as_ptr()),
                1 => fmi2GetRealOutputDerivatives(f.c, vr.as_ptr(), 1, order.as_ptr(), out.as_mut_ptr()),
                _ => fmi2CancelStep(f.c),
            }
        };
        assert_eq!(s, fmi2Error);
        let needle = [
            "canInterpolateInputs=\"false\"",
            "maxOutputDerivativeOrder=\"0\"",
            "fmi2CancelStep: can only be called while fmi2DoStep is pending",
        ][which];
        assert!(f.last().contains(needle), "{}", f.last());
    }
    // Status kinds that need a pending step.
    let f = running(0.5, 1.0);
    let mut s = fmi2OK;
    let mut p: fmi2String = ptr::null();
    // SAFETY: valid output pointers.
    unsafe {
        assert_eq!(fmi2GetStatus(f.c, fmi2DoStepStatus, &mut s), fmi2Discard);
        assert!(f.last().starts_with("fmi2GetStatus: fmi2DoStepStatus is not available"));
        assert_eq!(fmi2GetStringStatus(f.c, fmi2PendingStatus, &mut p), fmi2Discard);
        let mut i = 0;
        assert_eq!(fmi2GetIntegerStatus(f.c, fmi2LastSuccessfulTime, &mut i), fmi2Discard);
    }
    assert_eq!(f.do_step(0.0, 0.1), fmi2OK, "a Discard from a status query changes no state");
}

#[test]
fn debug_logging_and_percent_escaping() {
    // loggingOn = false: the model's debug message is not reported.
    let f = Fmu::new("quiet", &guid(), false);
    f.enter_init();
    f.exit_init();
    assert!(f.messages().is_empty(), "{:?}", f.messages());
    // loggingOn = true: it is, with every '%' doubled for printf-style loggers.
    let f = Fmu::new("loud", &guid(), true);
    f.enter_init();
    f.exit_init();
    let r = f.last_record();
    assert_eq!(r.message, "loud initialized: 100%% of y0 = 0");
    assert_eq!((r.status, r.category.as_str(), r.instance.as_str()), (fmi2OK, "logModel", "loud"));
    // Categories: enable one, all, none; unknown names are errors.
    let f = Fmu::new("cats", &guid(), false);
    assert_eq!(f.set_debug_logging(true, &["logModel"]), fmi2OK);
    f.enter_init();
    f.exit_init();
    assert_eq!(f.messages().len(), 1);
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.set_debug_logging(false, &[]), fmi2OK);
    f.enter_init();
    f.exit_init();
    assert_eq!(f.messages().len(), 1, "all off");
    assert_eq!(f.set_debug_logging(true, &["logNope%s"]), fmi2Error);
    assert!(f.last().starts_with("fmi2SetDebugLogging: unknown log category \"logNope%%s\""), "{}", f.last());
}

/// The sound alternative to a non-variadic logger: a real variadic C logger that formats the
/// message with vsnprintf, compiled with the system C compiler and loaded with dlopen. If the
/// layer passed an unescaped '%', vsnprintf would read a variadic argument that is not there.
#[cfg(target_os = "linux")]
#[test]
fn c_variadic_logger() {
    use std::ffi::{CString, c_void};
    use std::process::Command;
    let dir = std::env::temp_dir().join(format!("fmi2cs-clogger-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = dir.join("logger.c");
    std::fs::write(
        &src,
        r#"
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
static char text[1 << 16];
static size_t used;
void c_logger(void *env, const char *instance, int status, const char *category, const char *message, ...) {
    char line[4096];
    va_list ap;
    va_start(ap, message);
    vsnprintf(line, sizeof line, message, ap);
    va_end(ap);
    if (used < sizeof text)
        used += snprintf(text + used, sizeof text - used, "%s|%d|%s|%s|%s\n",
                         instance, status, category, line, env ? "env" : "noenv");
}
const char *c_log_text(void) { return text; }
"#,
    )
    .unwrap();
    let lib = dir.join("libfmi2cslogger.so");
    let out = Command::new("cc")
        .args(["-shared", "-fPIC", "-O1", "-o"])
        .arg(&lib)
        .arg(&src)
        .output()
        .expect("a C compiler (cc) is needed for this test");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    let path = CString::new(lib.to_str().unwrap()).unwrap();
    // SAFETY: dlopen/dlsym with valid NUL-terminated strings; the symbols have exactly the
    // C types they are cast to (the logger is the variadic fmi2CallbackLogger type).
    unsafe {
        let h = libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
        assert!(!h.is_null());
        let sym = libc::dlsym(h, c"c_logger".as_ptr());
        let text = libc::dlsym(h, c"c_log_text".as_ptr());
        assert!(!sym.is_null() && !text.is_null());
        type Variadic =
            unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
        let logger: Variadic = std::mem::transmute::<*mut c_void, Variadic>(sym);
        let log_text: unsafe extern "C" fn() -> *const c_char =
            std::mem::transmute::<*mut c_void, unsafe extern "C" fn() -> *const c_char>(text);
        let functions = fmi2CallbackFunctions {
            logger: Some(logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::dangling_mut::<c_void>(),
        };
        let name = CString::new("c%sname").unwrap();
        let g = CString::new(guid()).unwrap();
        let c =
            fmi2Instantiate(name.as_ptr(), fmi2CoSimulation, g.as_ptr(), ptr::null(), &functions, fmi2False, fmi2True);
        assert!(!c.is_null());
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        let cat = CString::new("log%n%s%s").unwrap();
        let cats = [cat.as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, fmi2True, 1, cats.as_ptr()), fmi2Error);
        fmi2FreeInstance(c);
        let logged = CStr::from_ptr(log_text()).to_string_lossy().into_owned();
        let lines: Vec<&str> = logged.lines().collect();
        assert_eq!(lines.len(), 2, "{logged}");
        assert_eq!(lines[0], "c%sname|0|logModel|c%sname initialized: 100% of y0 = 0|env");
        assert!(
            lines[1].starts_with("c%sname|3|logStatusError|fmi2SetDebugLogging: unknown log category \"log%n%s%s\""),
            "{}",
            lines[1]
        );
        libc::dlclose(h);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
