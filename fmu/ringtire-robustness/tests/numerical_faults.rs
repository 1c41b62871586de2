//! Numerical faults end in fmi2Error with a reason, never in a NaN reported as fmi2OK: a
//! stationary solve that cannot converge, a free-floating ring (singular stiffness), a step
//! that would need too many sub-steps, a statically unstable (supercritical) tyre whose
//! vibration grows, and inputs that diverge. After each, the instance recovers (fmi2Reset, or
//! an FMU state saved before).

use fmi2_cs::types::fmi2FMUstate;
use ringtire_fmu::variables::{integer as i, real as r};
use ringtire_robustness::{Instance, OUTPUTS, RINGTIRE, Status, initialised};

const H: f64 = 1e-4;

fn ready(reals: &[(u32, f64)]) -> Instance {
    let inst = RINGTIRE.instantiate("faults", true).expect("instantiate");
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.set_integer(&[i::NODES], &[48]), Status::Ok);
    for (vr, x) in reals {
        assert_eq!(inst.set_real(&[*vr], &[*x]), Status::Ok, "{}", inst.take_log());
    }
    inst
}

fn assert_recovers(inst: &mut Instance) {
    ringtire_robustness::assert_recovers(inst, 48, "numerical fault");
}

/// The outputs after an accepted call: all finite.
fn assert_finite_outputs(inst: &mut Instance, when: &str) {
    let (s, y) = inst.get_real(&OUTPUTS);
    assert!(s <= Status::Warning, "{when}: get {s:?}");
    assert!(y.iter().all(|v| v.is_finite()), "{when}: outputs {y:?} reported with {s:?}");
}

/// The error messages logged since the last call.
fn errors(inst: &mut Instance) -> String {
    inst.take_messages().into_iter().filter(|m| m.status >= Status::Discard).map(|m| m.text + "\n").collect()
}

/// Steps with `input(k)` on `vrs` until a step fails; returns the failing step, its status and
/// the log. Every accepted step has finite outputs.
fn step_until_refused(
    inst: &mut Instance,
    vrs: &[u32],
    input: impl Fn(usize) -> Vec<f64>,
    max: usize,
) -> (usize, Status, String) {
    for k in 0..max {
        let x = input(k);
        let s = inst.set_real(vrs, &x);
        if s > Status::Warning {
            return (k, s, errors(inst));
        }
        let s = inst.do_step(k as f64 * H, H);
        if s > Status::Warning {
            return (k, s, errors(inst));
        }
        assert_finite_outputs(inst, &format!("step {k}"));
    }
    panic!("no step was refused in {max} steps");
}

#[test]
fn newton_failure_at_initialisation() {
    let mut inst = ready(&[(r::LOAD, 1e8)]);
    assert_eq!(inst.exit_initialization_mode(), Status::Error);
    let log = inst.take_log();
    assert!(log.contains("stationary state not found"), "{log}");
    assert!(log.contains("load fraction"), "how far the continuation got: {log}");
    assert_recovers(&mut inst);
}

#[test]
fn free_floating_ring_is_refused_as_singular() {
    let mut inst = ready(&[(r::K_R, 0.0), (r::K_THETA, 0.0), (r::OMEGA, 0.0)]);
    assert_eq!(inst.exit_initialization_mode(), Status::Error);
    let log = inst.take_log();
    assert!(log.contains("singular") && log.contains("`kR`"), "{log}");
    assert_recovers(&mut inst);
}

#[test]
fn a_step_needing_too_many_sub_steps_is_refused_and_the_state_kept() {
    let mut inst = ready(&[]);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    let mut saved: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.do_step(0.0, H), Status::Ok);
    assert_eq!(inst.get_fmu_state(Some(&mut saved)), Status::Ok);
    // 1000 s with maxStep = 1e-4 s: 1e7 sub-steps.
    assert_eq!(inst.do_step(H, 1000.0), Status::Error);
    let log = inst.take_log();
    assert!(log.contains("sub-steps") && log.contains("maxStep"), "{log}");
    assert_eq!(inst.set_fmu_state(&saved), Status::Ok);
    assert_eq!(inst.do_step(H, H), Status::Ok, "the saved state goes on");
    assert_finite_outputs(&mut inst, "after the restore");
}

/// Above the critical speed the stationary state exists but has a negative contact stiffness:
/// initialisation warns, and a small disturbance grows exponentially until the FMU refuses the
/// step (the deformation leaves the model's range) with fmi2Error, every output finite before.
#[test]
fn a_supercritical_tyre_warns_then_refuses_the_growing_vibration() {
    let mut inst = ready(&[(r::OMEGA, 2000.0), (r::ALPHA_M, 0.0), (r::BETA_K, 0.0)]);
    // 64 nodes resolve the unstable wave (48 do not: the stiffness stays positive there).
    assert_eq!(inst.set_integer(&[i::NODES], &[64]), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Warning);
    let log = inst.take_log();
    assert!(log.contains("statically unstable"), "{log}");
    let (s, k) = inst.get_real(&[r::VERTICAL_STIFFNESS]);
    assert!(s == Status::Ok && k[0] < 0.0, "negative vertical stiffness {k:?}");
    let (step, s, log) =
        step_until_refused(&mut inst, &[r::BASE_FZ], |k| vec![if k < 10 { 1.0 } else { 0.0 }], 200_000);
    assert_eq!(s, Status::Error, "{log}");
    assert!(log.contains("0.5 R") || log.contains("R/2") || log.contains("range"), "step {step}: {log}");
    println!("supercritical (Omega = 2000 rad/s): refused at step {step}: {log}");
    assert_recovers(&mut inst);
}

/// A base force that doubles every step: refused with a reason once the deformation leaves
/// the model's range, never integrated into NaN.
#[test]
fn a_diverging_input_is_refused_with_a_reason() {
    let mut inst = ready(&[]);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    let (step, s, log) = step_until_refused(&mut inst, &[r::BASE_FZ], |k| vec![2f64.powi(k as i32)], 2000);
    assert_eq!(s, Status::Error, "{log}");
    println!("doubling base force: refused at step {step}: {log}");
    assert!(step > 5, "refused only once large");
    assert!(log.contains("exceeds R/2") && log.contains("outside the model's range"), "the reason: {log}");
    assert_recovers(&mut inst);
}

/// A wheel-centre displacement that grows without bound.
#[test]
fn a_diverging_hub_motion_is_refused_with_a_reason() {
    let mut inst = ready(&[]);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    let (step, s, log) =
        step_until_refused(&mut inst, &[r::HUB_X, r::HUB_Z], |k| vec![0.0, 1e-6 * 1.5f64.powi(k as i32)], 2000);
    assert_eq!(s, Status::Error, "{log}");
    assert!(log.contains("exceeds R/2") && log.contains("outside the model's range"), "the reason: {log}");
    println!("growing hub motion: refused at step {step}: {log}");
    assert_recovers(&mut inst);
}

/// Inputs that are not numbers are refused at the set, the outputs untouched.
#[test]
fn non_finite_inputs_are_refused_at_the_set() {
    let mut inst = initialised("inputs", &[], &[(i::NODES, 32)]).expect("initialise");
    for vr in [r::BASE_FX, r::BASE_FZ, r::HUB_X, r::HUB_Z, r::ROAD_Z] {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut saved: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(inst.get_fmu_state(Some(&mut saved)), Status::Ok);
            assert_eq!(inst.set_real(&[vr], &[x]), Status::Error, "vr {vr} = {x}");
            assert!(inst.take_log().contains("not"), "a reason for vr {vr} = {x}");
            assert_eq!(inst.set_fmu_state(&saved), Status::Ok);
            assert_eq!(inst.free_fmu_state(Some(&mut saved)), Status::Ok);
            assert_finite_outputs(&mut inst, "after the refused input");
        }
    }
}
