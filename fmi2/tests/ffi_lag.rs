//! A toy FMU (a first-order lag y' = (u - y) / tau) exported into this test binary with
//! `export_fmi2!`, driven through the emitted `extern "C"` functions as an importer would.

use std::ffi::CString;
use std::ptr;
use std::sync::LazyLock;

use fmi2_cs::types::*;
use fmi2_cs::{
    Causality as C, Context, LogCategory, Model, ModelDescription, ModelError, ScalarVariable, Status, Store,
    UnitDefinition, Variability as V, description::BaseUnit,
};
use fmi2_importer::{Fmu, Instance, InstantiateArgs, Logger};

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

/// The FMU exported above, as an importer sees it.
static FMU: LazyLock<Fmu> = LazyLock::new(|| Fmu::new(fmi2_importer::linked!(crate), DESC.guid(), Logger::Verbatim));

fn guid() -> String {
    DESC.guid()
}

/// An instance in Step Complete with tau and u set, started at 0 with stop time 10.
fn running(tau: f64, u: f64) -> Instance {
    let f = FMU.instance("lag", false);
    assert_eq!(f.setup_experiment(None, 0.0, Some(10.0)), Status::Ok);
    assert_eq!(f.set_real(&[TAU, U], &[tau, u]), Status::Ok);
    assert_eq!(f.enter_initialization_mode(), Status::Ok);
    assert_eq!(f.exit_initialization_mode(), Status::Ok);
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
    let (p, v) = (FMU.functions.types_platform(), FMU.functions.version());
    assert_eq!(p, "default");
    assert_eq!(v, "2.0");
}

#[test]
fn a_run_matches_the_closed_form() {
    let f = FMU.instance("lag", false);
    assert_eq!(f.setup_experiment(None, 0.0, Some(2.0)), Status::Ok);
    let (tau, y0, u) = (0.25, 0.5, 2.0);
    assert_eq!(f.set_real(&[TAU, Y0, U], &[tau, y0, u]), Status::Ok);
    assert_eq!(f.enter_initialization_mode(), Status::Ok);
    // The calculated parameter and the outputs are available in Initialization Mode.
    assert_eq!(f.real(RATE), 4.0);
    assert_eq!(f.real(Y), y0);
    assert_eq!(f.exit_initialization_mode(), Status::Ok);
    let h = 0.01;
    for k in 0..200 {
        // The importer's communication points are k * h, which drift from the layer's
        // t_prev + h by a few ULPs: accepted.
        assert_eq!(f.do_step(k as f64 * h, h), Status::Ok, "{:?}", f.messages());
        let t = (k + 1) as f64 * h;
        let exact = u + (y0 - u) * (-t / tau).exp();
        assert!((f.real(Y) - exact).abs() < 1e-12, "t = {t}");
        assert!((f.real(TIME) - t).abs() < 1e-12, "the independent variable follows time");
    }
    assert_eq!(f.get_integer(&[STEPS]), (Status::Ok, vec![200]));
    // A tunable parameter can be set between steps and takes effect on the next get.
    assert_eq!(f.set_real(&[GAIN], &[3.0]), Status::Ok);
    assert_eq!(f.real(Z), 3.0 * f.real(Y));
    let (s, t) = f.real_status(fmi2LastSuccessfulTime);
    assert_eq!(s, Status::Ok);
    assert!((t - 2.0).abs() < 1e-12);
    // The step that would end past stopTime is refused.
    assert_eq!(f.do_step(t, h), Status::Error);
    assert!(f.last().contains("ends after stopTime 2"), "{}", f.last());
    assert!(f.messages().iter().all(|r| r.instance == "lag"), "messages carry the instance name");
}

#[test]
fn terminate_then_get_then_reset() {
    let f = running(0.5, 1.0);
    assert_eq!(f.do_step(0.0, 0.1), Status::Ok);
    let y = f.real(Y);
    assert_eq!(f.terminate(), Status::Ok);
    assert_eq!(f.real(Y), y, "values can be read after fmi2Terminate");
    assert_eq!(f.do_step(0.1, 0.1), Status::Error);
    assert!(f.last().contains("not allowed in state Terminated"), "{}", f.last());
    assert_eq!(f.reset(), Status::Ok);
    // Back to Instantiated with start values.
    assert_eq!(f.get_real(&[Y]).0, Status::Error, "no get in Instantiated");
    // Any fmi2Error puts the instance in the Error state, from which Reset recovers.
    assert_eq!(f.enter_initialization_mode(), Status::Error);
    assert_eq!(f.reset(), Status::Ok);
    assert_eq!(f.enter_initialization_mode(), Status::Ok);
    assert_eq!(f.get_real(&[TAU, U, Y]), (Status::Ok, vec![0.5, 0.0, 0.0]));
    assert_eq!(f.get_integer(&[STEPS]), (Status::Ok, vec![0]));
    assert_eq!(f.exit_initialization_mode(), Status::Ok);
    assert_eq!(f.do_step(0.0, 0.1), Status::Ok, "time restarted at 0");
}

fn run_recording(f: &Instance, t0: f64, n: usize) -> Vec<(u64, u64, i32)> {
    let h = 0.05;
    (0..n)
        .map(|k| {
            let u = ((k as f64) * 0.7).sin() * 3.0;
            assert_eq!(f.set_real(&[U], &[u]), Status::Ok);
            assert_eq!(f.do_step(t0 + k as f64 * h, h), Status::Ok, "{:?}", f.messages());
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
    assert_eq!(f.get_fmu_state(Some(&mut state)), Status::Ok);
    assert!(!state.is_null());
    let first = run_recording(&f, t0, 20);
    assert_eq!(f.set_fmu_state(&state), Status::Ok);
    assert_eq!(f.real_status(fmi2LastSuccessfulTime).1.to_bits(), t0.to_bits());
    assert_eq!(run_recording(&f, t0, 20), first);

    // Overwriting an existing state keeps the pointer and captures the new point.
    let mut same = state;
    assert_eq!(f.get_fmu_state(Some(&mut same)), Status::Ok);
    assert_eq!(same, state);
    let t1 = f.real_status(fmi2LastSuccessfulTime).1;
    let later = run_recording(&f, t1, 3);
    assert_eq!(f.set_fmu_state(&state), Status::Ok);
    assert_eq!(run_recording(&f, t1, 3), later);

    assert_eq!(f.free_fmu_state(Some(&mut state)), Status::Ok);
    assert!(state.is_null());
}

#[test]
fn serialized_state_round_trips_and_corruption_is_rejected() {
    let f = running(0.3, 1.0);
    run_recording(&f, 0.0, 3);
    let t0 = f.real_status(fmi2LastSuccessfulTime).1;
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(f.get_fmu_state(Some(&mut state)), Status::Ok);
    let (s, bytes) = f.serialize(&state);
    assert_eq!(s, Status::Ok);
    assert_eq!(&bytes[..8], fmi2_cs::STATE_MAGIC.as_slice());
    let first = run_recording(&f, t0, 10);
    assert_eq!(f.free_fmu_state(Some(&mut state)), Status::Ok);

    // Restore from bytes in another instance: same trajectory, bit for bit.
    let g = running(0.9, -1.0);
    let mut restored: fmi2FMUstate = ptr::null_mut();
    assert_eq!(g.deserialize(&bytes, &mut restored), Status::Ok, "{:?}", g.messages());
    assert_eq!(g.set_fmu_state(&restored), Status::Ok);
    assert_eq!(run_recording(&g, t0, 10), first);
    // Serializing the restored state gives the same bytes.
    assert_eq!(g.serialize(&restored), (Status::Ok, bytes.clone()));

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
        assert_eq!(g.deserialize(&bad, &mut s), Status::Error);
        assert!(s.is_null());
        let msg = g.last();
        assert!(msg.starts_with("fmi2DeSerializeFMUstate: ") && msg.contains(needle), "{msg}");
        // Error state: only getters, SetFMUstate, Reset, FreeInstance.
        assert_eq!(g.do_step(0.0, 0.1), Status::Error);
        assert!(g.last().contains("not allowed in state Error"));
        assert_eq!(g.get_real(&[Y]).0, Status::Ok);
        assert_eq!(g.set_fmu_state(&restored), Status::Ok, "{:?}", g.messages());
    }
    // A too-small buffer for fmi2SerializeFMUstate.
    let mut small = vec![0u8; 4];
    let s = g.serialize_raw(&restored, Some(&mut small), 4);
    assert_eq!(s, Status::Error);
    assert!(g.last().contains("size is 4 but the serialized FMU state has"), "{}", g.last());
    assert_eq!(g.set_fmu_state(&restored), Status::Ok);
    // A state handle from another instance is refused.
    let mut mine: fmi2FMUstate = ptr::null_mut();
    assert_eq!(f.get_fmu_state(Some(&mut mine)), Status::Ok);
    assert_eq!(g.set_fmu_state(&mine), Status::Error);
    assert!(g.last().contains("was not created by this instance"), "{}", g.last());
}

#[test]
fn discard_then_status_then_rewind_and_retry() {
    let f = running(0.5, 1.0);
    assert_eq!(f.do_step(0.0, 0.5), Status::Ok);
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(f.get_fmu_state(Some(&mut state)), Status::Ok);
    let y = f.real(Y);
    // max_step is 1: a longer step is discarded.
    assert_eq!(f.do_step(0.5, 2.0), Status::Discard);
    assert_eq!(f.last(), "fmi2DoStep: step size 2 exceeds max_step 1");
    assert_eq!(f.last_message().status, Status::Discard);
    assert_eq!(f.last_message().category, "logStatusDiscard");
    // What fmpy asks after a discard.
    assert_eq!(f.boolean_status(fmi2Terminated), (Status::Ok, fmi2False));
    assert_eq!(f.real_status(fmi2LastSuccessfulTime), (Status::Ok, 0.5));
    assert_eq!(f.real(Y), y, "outputs are those of the last successful step");
    assert_eq!(f.do_step(0.5, 0.5), Status::Error, "no step in StepFailed");
    // Restore and retry with a smaller step (the master algorithm's way).
    assert_eq!(f.set_fmu_state(&state), Status::Ok);
    assert_eq!(f.do_step(0.5, 0.5), Status::Ok);
    let exact = 1.0 - (-1.0f64 / 0.5).exp();
    assert!((f.real(Y) - exact).abs() < 1e-12);
    assert_eq!(f.free_fmu_state(Some(&mut state)), Status::Ok);
}

#[test]
fn all_base_types_cross_the_boundary() {
    let f = FMU.instance("types", false);
    assert_eq!(f.set_string(&[LABEL], &["hello %s"]), Status::Ok);
    assert_eq!(f.enter_initialization_mode(), Status::Ok);
    assert_eq!(f.get_string(&[LABEL]), (Status::Ok, vec!["hello %s".to_string()]));
    assert_eq!(f.exit_initialization_mode(), Status::Ok);
    assert_eq!(f.get_boolean(&[HOLD]), (Status::Ok, vec![fmi2False]));
    assert_eq!(f.set_real(&[U], &[1.0]), Status::Ok);
    assert_eq!(f.do_step(0.0, 0.1), Status::Ok);
    let y = f.real(Y);
    assert_eq!(f.set_boolean(&[HOLD], &[7]), Status::Ok, "any non-zero value is true");
    assert_eq!(f.get_boolean(&[HOLD]), (Status::Ok, vec![fmi2True]));
    assert_eq!(f.do_step(0.1, 0.1), Status::Ok);
    assert_eq!(f.real(Y), y, "hold freezes the output");
    assert_eq!(f.get_integer(&[STEPS]), (Status::Ok, vec![2]));
    // Integers, booleans and strings of outputs/fixed parameters cannot be set now.
    assert_eq!(f.set_integer(&[STEPS], &[5]), Status::Error);
    assert!(f.last().contains("cannot set variable \"steps\" (vr 0)"), "{}", f.last());
}

#[test]
fn two_instances_do_not_share_state() {
    let a = running(0.2, 1.0);
    let b = FMU.instance("other", false);
    assert_eq!(b.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(b.set_real(&[TAU, U, Y0], &[2.0, -3.0, 1.0]), Status::Ok);
    assert_eq!(b.enter_initialization_mode(), Status::Ok);
    assert_eq!(b.exit_initialization_mode(), Status::Ok);
    for k in 0..50 {
        let t = k as f64 * 0.02;
        assert_eq!(a.do_step(t, 0.02), Status::Ok);
        if k % 2 == 0 {
            assert_eq!(b.do_step(t, 0.04), Status::Ok);
        }
    }
    let ya = 1.0 - (-1.0f64 / 0.2).exp();
    let yb = -3.0 + 4.0 * (-1.0f64 / 2.0).exp();
    assert!((a.real(Y) - ya).abs() < 1e-12);
    assert!((b.real(Y) - yb).abs() < 1e-12);
    assert_eq!(a.get_integer(&[STEPS]).1, vec![50]);
    assert_eq!(b.get_integer(&[STEPS]).1, vec![25]);
    // An error in one leaves the other alone, and each logs to its own environment.
    assert_eq!(b.do_step(5.0, 0.1), Status::Error);
    assert!(a.messages().is_empty(), "{:?}", a.messages());
    assert_eq!(b.messages().last().unwrap().instance, "other");
    assert_eq!(a.do_step(1.0, 0.02), Status::Ok);
    drop(b);
    assert_eq!(a.do_step(1.02, 0.02), Status::Ok);
}

fn refuse(args: &InstantiateArgs, needle: &str) {
    let result = FMU.instantiate_raw(args);
    assert!(result.is_err());
    let records = result.unwrap_err();
    if needle.is_empty() {
        assert!(records.is_empty());
    } else {
        let r = records.last().unwrap_or_else(|| panic!("nothing logged for {needle}"));
        assert!(r.text.contains(needle), "{}", r.text);
        assert_eq!(r.status, Status::Error);
        assert_eq!(r.category, "logStatusError");
    }
}

#[test]
fn instantiate_refusals() {
    let mut a = FMU.args("x");
    a.guid = Some(c"{00000000-0000-0000-0000-000000000000}".to_owned());
    refuse(&a, "fmi2Instantiate: wrong GUID {00000000-0000-0000-0000-000000000000}");
    a.guid = None;
    refuse(&a, "fmuGUID must not be NULL");
    let mut a = FMU.args("x");
    a.name = None;
    refuse(&a, "instanceName must not be NULL");
    a.name = Some(CString::default());
    refuse(&a, "instanceName must not be empty");
    let mut a = FMU.args("x");
    a.fmu_type = fmi2ModelExchange;
    refuse(&a, "fmuType is 0");
    let mut a = FMU.args("x");
    a.functions = false;
    refuse(&a, "");
    // Without a logger, a good call still works and a bad one is still NULL.
    let mut a = FMU.args("x");
    a.logger = Logger::Null;
    let c = FMU.instantiate_raw(&a);
    assert!(c.is_ok());
    drop(c); // fmi2FreeInstance
    a.guid = Some(c"{wrong}".to_owned());
    assert!(FMU.instantiate_raw(&a).is_err());
}

#[test]
fn illegal_sequences() {
    let f = FMU.instance("seq", false);
    assert_eq!(f.do_step(0.0, 0.1), Status::Error);
    assert_eq!(
        f.last(),
        "fmi2DoStep: illegal call sequence: not allowed in state Instantiated (allowed in: StepComplete)"
    );
    assert_eq!(f.last_message().status, Status::Error);
    // Error state: EnterInitializationMode is refused, Reset revives.
    assert_eq!(f.enter_initialization_mode(), Status::Error);
    assert!(f.last().contains("not allowed in state Error"));
    assert_eq!(f.reset(), Status::Ok);
    assert_eq!(f.exit_initialization_mode(), Status::Error);
    assert!(f.last().starts_with("fmi2ExitInitializationMode: illegal call sequence"));
    assert_eq!(f.reset(), Status::Ok);
    assert_eq!(f.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(f.enter_initialization_mode(), Status::Ok);
    assert_eq!(f.setup_experiment(None, 0.0, None), Status::Error);
    assert!(
        f.last().starts_with("fmi2SetupExperiment: illegal call sequence: not allowed in state InitializationMode")
    );
}

#[test]
fn set_rules_by_causality_variability_and_state() {
    let f = running(0.5, 0.0);
    assert_eq!(f.set_real(&[TAU], &[1.0]), Status::Error);
    assert_eq!(
        f.last(),
        "fmi2SetReal: cannot set variable \"tau\" (vr 1) in state StepComplete: a fixed parameter can only be set in Instantiated or InitializationMode (only inputs and tunable parameters can be set after initialization)"
    );
    for (vr, needle) in [
        (Y, "it is computed by the FMU (causality=\"output\", initial=\"calculated\")"),
        (RATE, "it is computed by the FMU (causality=\"calculatedParameter\""),
        (TIME, "it is the independent variable"),
    ] {
        let g = FMU.instance("rules", false);
        assert_eq!(g.set_real(&[vr], &[1.0]), Status::Error);
        assert!(g.last().contains(needle), "{}", g.last());
    }
    // Tunable and input: fine after initialization.
    let g = running(0.5, 0.0);
    assert_eq!(g.set_real(&[GAIN, U], &[2.0, 1.0]), Status::Ok);
}

#[test]
fn argument_checks() {
    let f = running(0.5, 1.0);
    // Unknown value reference.
    assert_eq!(f.get_real(&[Y, 42]).0, Status::Error);
    assert_eq!(f.last(), "fmi2GetReal: unknown value reference 42: Lag has no Real variable with it");
    let f = running(0.5, 1.0);
    assert_eq!(f.set_integer(&[9], &[1]), Status::Error);
    assert!(f.last().contains("unknown value reference 9: Lag has no Integer variable"));

    // NULL arrays: fine with nvr == 0, fmi2Error otherwise.
    let f = running(0.5, 1.0);
    // NULL arrays with the counts given; the layer must not read them when nvr == 0.
    assert_eq!(f.get_real_raw(None, None, 0), Status::Ok);
    assert_eq!(f.set_real_raw(None, None, 0), Status::Ok);
    assert_eq!(f.get_string_raw(None, false, 0).0, Status::Ok);
    let vr = [Y];
    assert_eq!(f.get_real_raw(Some(&vr), None, 1), Status::Error);
    assert_eq!(f.last(), "fmi2GetReal: argument value[] must not be NULL or misaligned");
    let f = running(0.5, 1.0);
    let v = [1.0];
    assert_eq!(f.set_real_raw(None, Some(&v), 1), Status::Error);
    assert_eq!(f.last(), "fmi2SetReal: argument vr[] must not be NULL or misaligned");
    // A misaligned array (a u32 array starting at an odd byte address) is refused like NULL,
    // never read through a misaligned reference.
    let f = running(0.5, 1.0);
    let bytes = [0u8; 16];
    let odd = &bytes[if bytes.as_ptr().align_offset(4) == 0 { 1 } else { 0 }..];
    assert!(!odd.as_ptr().cast::<u32>().is_aligned());
    let mut out = [0.0f64; 1];
    assert_eq!(f.get_real_from_bytes(odd, 1, Some(&mut out)), Status::Error);
    assert_eq!(f.last(), "fmi2GetReal: argument vr[] must not be NULL or misaligned");
    let f = running(0.5, 1.0);
    // A NULL output pointer for the status value.
    assert_eq!(f.get_real_status(fmi2LastSuccessfulTime, None), Status::Error);
    assert_eq!(f.last(), "fmi2GetRealStatus: argument value must not be NULL or misaligned");
    let f = running(0.5, 1.0);
    // A NULL FMU-state output pointer.
    assert_eq!(f.get_fmu_state(None), Status::Error);
    assert_eq!(f.last(), "fmi2GetFMUstate: argument FMUstate must not be NULL or misaligned");
    // A NULL instance is an error too (nobody to log to); fmi2FreeInstance(NULL) does nothing.
    let null = FMU.functions.call_everything_with_a_null_component();
    let with_null = |name: &str| null.iter().find(|(f, _)| *f == name).expect("called with NULL").1;
    assert_eq!(with_null("fmi2DoStep"), Status::Error);
    assert_eq!(with_null("fmi2Reset"), Status::Error);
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
        assert_eq!(f.do_step(t, h), Status::Error);
        assert!(f.last().starts_with("fmi2DoStep: ") && f.last().contains(needle), "{}", f.last());
        assert_eq!(f.get_real(&[Y]).0, Status::Ok, "getters work in Error");
    }
    // A few ULPs of drift are accepted.
    let f = running(0.5, 1.0);
    assert_eq!(f.do_step(0.0, 0.1), Status::Ok);
    assert_eq!(f.do_step(f64::from_bits(0.1f64.to_bits() + 2), 0.1), Status::Ok);
}

#[test]
fn value_checks() {
    let f = running(0.5, 1.0);
    assert_eq!(f.set_real(&[U], &[f64::NAN]), Status::Error);
    assert_eq!(
        f.last(),
        "fmi2SetReal: value NaN for variable \"u\" (vr 3) is not a number (allowed: finite values in [min, max] = [-100, 100])"
    );
    let f = running(0.5, 1.0);
    assert_eq!(f.set_real(&[U], &[150.0]), Status::Error);
    assert_eq!(
        f.last(),
        "fmi2SetReal: value 150 for variable \"u\" (vr 3) is outside its range [min, max] = [-100, 100]"
    );
    // The refused value was not applied.
    assert_eq!(f.real(U), 1.0);
    let g = FMU.instance("v", false);
    assert_eq!(g.set_real(&[TAU], &[0.0]), Status::Error);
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
    assert_eq!(
        f.get_directional_derivative_raw(Some(&vr), Some(&known), Some(&seed), Some(&mut out), 1, 1),
        Status::Error
    );
    assert!(f.last().contains("providesDirectionalDerivative=\"false\""), "{}", f.last());
    for which in 0..3 {
        let f = running(0.5, 1.0);
        let s = match which {
            0 => f.set_real_input_derivatives(&vr, &order, &seed),
            1 => f.get_real_output_derivatives(&vr, &order, &mut out),
            _ => f.cancel_step(),
        };
        assert_eq!(s, Status::Error);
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
    assert_eq!(f.get_status(fmi2DoStepStatus, Some(&mut s)), Status::Discard);
    assert!(f.last().starts_with("fmi2GetStatus: fmi2DoStepStatus is not available"));
    assert_eq!(f.get_string_status(fmi2PendingStatus, true).0, Status::Discard);
    let mut i = 0;
    assert_eq!(f.get_integer_status(fmi2LastSuccessfulTime, Some(&mut i)), Status::Discard);
    assert_eq!(f.do_step(0.0, 0.1), Status::Ok, "a Discard from a status query changes no state");
}

#[test]
fn debug_logging_and_percent_escaping() {
    // loggingOn = false: the model's debug message is not reported.
    let f = FMU.instance("quiet", false);
    f.enter_initialization_mode();
    f.exit_initialization_mode();
    assert!(f.messages().is_empty(), "{:?}", f.messages());
    // loggingOn = true: it is, with every '%' doubled for printf-style loggers.
    let f = FMU.instance("loud", true);
    f.enter_initialization_mode();
    f.exit_initialization_mode();
    let r = f.last_message();
    assert_eq!(r.text, "loud initialized: 100%% of y0 = 0");
    assert_eq!((r.status, r.category.as_str(), r.instance.as_str()), (Status::Ok, "logModel", "loud"));
    // Categories: enable one, all, none; unknown names are errors.
    let f = FMU.instance("cats", false);
    assert_eq!(f.set_debug_logging(true, &["logModel"]), Status::Ok);
    f.enter_initialization_mode();
    f.exit_initialization_mode();
    assert_eq!(f.messages().len(), 1);
    assert_eq!(f.reset(), Status::Ok);
    assert_eq!(f.set_debug_logging(false, &[]), Status::Ok);
    f.enter_initialization_mode();
    f.exit_initialization_mode();
    assert_eq!(f.messages().len(), 1, "all off");
    assert_eq!(f.set_debug_logging(true, &["logNope%s"]), Status::Error);
    assert!(f.last().starts_with("fmi2SetDebugLogging: unknown log category \"logNope%%s\""), "{}", f.last());
}

/// The sound alternative to a non-variadic logger: a real variadic C logger that formats the
/// message with vsnprintf (the importer's `Logger::Printf`, `importer/c/logger.c`). If the
/// layer passed an unescaped '%', vsnprintf would read a variadic argument that is not there.
#[test]
fn c_variadic_logger() {
    let fmu = Fmu { logger: Logger::Printf, ..FMU.clone() };
    let mut args = fmu.args("c%sname");
    args.resource_location = None;
    args.logging_on = true;
    let c = fmu.instantiate_raw(&args);
    assert!(c.is_ok());
    let c = c.unwrap();
    assert_eq!(c.enter_initialization_mode(), Status::Ok);
    assert_eq!(c.exit_initialization_mode(), Status::Ok);
    assert_eq!(c.set_debug_logging(true, &["log%n%s%s"]), Status::Error);
    // Every message as the C logger formatted it, one `instance|status|category|message|env`
    // line each (`env`: the componentEnvironment came back, without which nothing is recorded).
    let logged: String =
        c.free().iter().map(|m| format!("{}|{}|{}|{}|env\n", m.instance, m.status.raw(), m.category, m.text)).collect();
    let lines: Vec<&str> = logged.lines().collect();
    assert_eq!(lines.len(), 2, "{logged}");
    assert_eq!(lines[0], "c%sname|0|logModel|c%sname initialized: 100% of y0 = 0|env");
    assert!(
        lines[1].starts_with("c%sname|3|logStatusError|fmi2SetDebugLogging: unknown log category \"log%n%s%s\""),
        "{}",
        lines[1]
    );
}
