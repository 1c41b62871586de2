//! A model that panics, exported into this test binary: every panic becomes fmi2Fatal with the
//! panic message in the log, nothing unwinds into the caller, and only fmi2FreeInstance is
//! accepted afterwards.

use std::cell::Cell;
use std::ptr;
use std::sync::LazyLock;

use fmi2_cs::types::*;
use fmi2_cs::{Causality as C, Context, Model, ModelDescription, ModelError, ScalarVariable, Store, Variability as V};
use fmi2_importer::{Fmu, Instance, Logger};

static VARS: &[ScalarVariable] = &[
    ScalarVariable::real("u", 0, C::Input, V::Continuous).start(0.0),
    ScalarVariable::real("y", 1, C::Output, V::Continuous).depends_on(&[0]),
];
static DESC: ModelDescription = ModelDescription::new("Panicky", "Panicky", VARS);

thread_local! {
    static PANIC_IN_NEW: Cell<bool> = const { Cell::new(false) };
}

#[derive(Clone)]
struct Panicky;

impl Model for Panicky {
    fn description() -> &'static ModelDescription {
        &DESC
    }
    fn new() -> Self {
        if PANIC_IN_NEW.with(Cell::get) {
            panic!("cannot build the model");
        }
        Panicky
    }
    fn exit_initialization_mode(&mut self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
        v.set_real(1, v.real(0));
        Ok(())
    }
    fn update_outputs(&mut self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
        if v.real(0) < 0.0 {
            // A model bug: a value reference the description does not have.
            v.set_real(99, 0.0);
        }
        v.set_real(1, v.real(0));
        Ok(())
    }
    fn do_step(&mut self, v: &mut Store, t: f64, _: f64, _: &mut Context<'_>) -> Result<(), ModelError> {
        if v.real(0) > 10.0 {
            panic!("input {} too large at t = {t}", v.real(0));
        }
        v.set_real(1, v.real(0));
        Ok(())
    }
    fn save_state(&self, _: &mut Vec<u8>) {}
    fn restore_state(_: &Store, _: &[u8], _: &mut Context<'_>) -> Result<Self, ModelError> {
        Ok(Panicky)
    }
}

fmi2_cs::export_fmi2!(Panicky);

/// The FMU exported above, as an importer sees it.
static FMU: LazyLock<Fmu> = LazyLock::new(|| Fmu::new(fmi2_importer::linked!(crate), DESC.guid(), Logger::Verbatim));

fn ready() -> Instance {
    let f = FMU.instance("p", false);
    assert_eq!(f.enter_initialization_mode(), Status::Ok);
    assert_eq!(f.exit_initialization_mode(), Status::Ok);
    f
}

#[test]
fn a_panicking_step_is_fatal_and_final() {
    let f = ready();
    assert_eq!(f.do_step(0.0, 0.1), Status::Ok);
    assert_eq!(f.set_real(&[0], &[11.0]), Status::Ok);
    assert_eq!(f.do_step(0.1, 0.1), Status::Fatal);
    let r = f.last_message();
    assert_eq!(r.status, Status::Fatal);
    assert_eq!(r.category, "logStatusFatal");
    assert!(r.text.starts_with("fmi2DoStep: the model panicked: input 11 too large at t = 0.1"), "{}", r.text);
    // Only fmi2FreeInstance remains: everything else is an error, and the state stays Fatal.
    assert_eq!(f.get_real(&[1]).0, Status::Error);
    assert!(f.last().contains("not allowed in state Fatal"), "{}", f.last());
    assert_eq!(f.reset(), Status::Error);
    let mut s: fmi2FMUstate = ptr::null_mut();
    assert_eq!(f.set_fmu_state(&s), Status::Error);
    assert_eq!(f.get_fmu_state(Some(&mut s)), Status::Error);
    assert_eq!(f.do_step(0.1, 0.1), Status::Error);
    assert!(f.last().contains("not allowed in state Fatal"));
    // Dropping `f` calls fmi2FreeInstance, which must work.
}

#[test]
fn a_model_bug_in_a_lazy_update_is_fatal() {
    let f = ready();
    assert_eq!(f.set_real(&[0], &[-1.0]), Status::Ok);
    assert_eq!(f.get_real(&[1]).0, Status::Fatal);
    assert!(
        f.last().starts_with(
            "fmi2GetReal: the model panicked: model Panicky: there is no Real variable with value reference 99"
        ),
        "{}",
        f.last()
    );
}

#[test]
fn a_panic_while_instantiating_returns_null() {
    PANIC_IN_NEW.with(|p| p.set(true));
    let result = FMU.instantiate_raw(&FMU.args("p"));
    PANIC_IN_NEW.with(|p| p.set(false));
    assert!(result.is_err());
    let records = result.unwrap_err();
    let r = records.last().expect("the panic was logged");
    assert_eq!(r.status, Status::Fatal);
    assert_eq!(r.text, "fmi2Instantiate: the model panicked: cannot build the model");
}

#[test]
fn other_instances_survive_a_fatal_one() {
    let a = ready();
    let b = ready();
    assert_eq!(b.set_real(&[0], &[20.0]), Status::Ok);
    assert_eq!(b.do_step(0.0, 0.1), Status::Fatal);
    assert_eq!(a.do_step(0.0, 0.1), Status::Ok);
    assert_eq!(a.real(1), 0.0);
}
