//! Every parameter at zero, negative, NaN, ±infinity and absurdly large: fmi2Error from the call
//! that can tell (fmi2SetReal/fmi2SetInteger for values outside the declared [min, max],
//! fmi2ExitInitializationMode for what needs the physics, such as 0 < thickness <= R/2), a
//! message naming the parameter and its allowed range, and a working instance after fmi2Reset.

use fmi2_cs::VarType;
use ringtire_fmu::DESCRIPTION;
use ringtire_fmu::variables::{boolean as b, integer as i, real as r};
use ringtire_robustness::{Instance, RINGTIRE, Status};

/// Where a value must be refused.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Expect {
    /// Accepted: a valid (if unusual) tyre.
    Valid,
    /// fmi2Error from the set: outside the declared [min, max] or not finite.
    AtSet,
    /// Accepted by the set (inside [min, max]), fmi2Error from fmi2ExitInitializationMode.
    AtInit,
}
use Expect::*;

/// (parameter, value reference, outcome at 0, outcome at -1, settings the check needs). NaN,
/// ±inf and 1e300 are refused at the set for every parameter.
/// Integer settings a row needs.
type Settings = &'static [(u32, i32)];

const REALS: &[(&str, u32, Expect, Expect, Settings)] = &[
    ("E", r::E, AtSet, AtSet, &[]),
    ("rho", r::RHO, AtSet, AtSet, &[]),
    ("R", r::R, AtSet, AtSet, &[]),
    ("thickness", r::THICKNESS, AtInit, AtSet, &[]),
    ("width", r::WIDTH, AtInit, AtSet, &[]),
    ("nu", r::NU, Valid, AtSet, &[]),
    ("kR", r::K_R, AtInit, AtSet, &[]),
    ("kTheta", r::K_THETA, AtInit, AtSet, &[]),
    ("pressure", r::PRESSURE, Valid, AtSet, &[]),
    ("Omega", r::OMEGA, Valid, Valid, &[]),
    ("load", r::LOAD, Valid, AtSet, &[]),
    ("alphaM", r::ALPHA_M, Valid, AtSet, &[]),
    ("betaK", r::BETA_K, Valid, AtSet, &[]),
    ("newmarkBeta", r::NEWMARK_BETA, AtInit, AtSet, &[(i::INTEGRATOR, 1)]),
    ("newmarkGamma", r::NEWMARK_GAMMA, AtSet, AtSet, &[(i::INTEGRATOR, 1)]),
    ("maxStep", r::MAX_STEP, AtSet, AtSet, &[]),
    ("rhoInf", r::RHO_INF, Valid, AtSet, &[(i::INTEGRATOR, 2)]),
    ("kContact", r::K_CONTACT, AtInit, AtSet, &[(i::CONTACT, 2)]),
    ("cContact", r::C_CONTACT, Valid, AtSet, &[(i::CONTACT, 2)]),
];

/// Integer parameters: every one of these values is outside the declared range.
const INTEGERS: &[(&str, u32, &[i32])] = &[
    ("contact", i::CONTACT, &[0, -1, 3, i32::MAX, i32::MIN]),
    ("nodes", i::NODES, &[0, -1, 7, 65537, i32::MAX, i32::MIN]),
    ("scheme", i::SCHEME, &[0, -1, 3, i32::MAX, i32::MIN]),
    ("integrator", i::INTEGRATOR, &[0, -1, 3, i32::MAX, i32::MIN]),
    ("inputExtrapolation", i::INPUT_EXTRAPOLATION, &[0, -1, 4, i32::MAX, i32::MIN]),
];

/// Fast but otherwise default settings for the runs (32 nodes).
const FAST: (u32, i32) = (i::NODES, 32);

fn ready(name: &str, integers: &[(u32, i32)]) -> Instance {
    let inst = RINGTIRE.instantiate(name, false).expect("instantiate");
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    for &(vr, x) in [FAST].iter().chain(integers) {
        assert_eq!(inst.set_integer(&[vr], &[x]), Status::Ok, "{}", inst.take_log());
    }
    inst
}

fn assert_recovers(inst: &mut Instance, case: &str) {
    ringtire_robustness::assert_recovers(inst, FAST.1, case);
}

/// The declared range of a Real parameter as the set's message spells it.
fn declared_range(name: &str) -> String {
    let v = DESCRIPTION.variable_by_name(name).expect("in the table");
    let (lo, hi) = DESCRIPTION.effective_real_bounds(v);
    format!("[{}, {}]", lo.expect("min"), hi.expect("max"))
}

fn check_real(name: &str, vr: u32, x: f64, expect: Expect, integers: &[(u32, i32)]) {
    let case = format!("{name} = {x}");
    let mut inst = ready(&format!("bad-{name}"), integers);
    let set = inst.set_real(&[vr], &[x]);
    let set_log = inst.take_log();
    if expect == AtSet {
        assert_eq!(set, Status::Error, "{case}: the set should fail");
        assert!(set_log.contains(&format!("\"{name}\"")), "{case}: the message names the parameter: {set_log}");
        assert!(set_log.contains(&declared_range(name)), "{case}: the message gives the range: {set_log}");
        return assert_recovers(&mut inst, &case);
    }
    assert_eq!(set, Status::Ok, "{case}: inside the declared range, the set is accepted: {set_log}");
    let exit = inst.exit_initialization_mode();
    let log = inst.take_log();
    match expect {
        AtInit => {
            assert_eq!(exit, Status::Error, "{case}: initialisation should fail");
            assert!(log.contains(&format!("`{name}`")), "{case}: the message names the parameter: {log}");
            assert!(log.contains("allowed range"), "{case}: the message gives the allowed range: {log}");
        }
        Valid => {
            assert_eq!(exit, Status::Ok, "{case}: a valid tyre: {log}");
            let (s, y) = inst.get_real(&[r::HUB_FZ, r::VERTICAL_STIFFNESS]);
            assert_eq!(s, Status::Ok);
            assert!(y.iter().all(|v| v.is_finite()), "{case}: {y:?}");
        }
        AtSet => unreachable!(),
    }
    assert_recovers(&mut inst, &case);
}

#[test]
fn every_real_parameter_at_hostile_values() {
    let mut cases = 0;
    for &(name, vr, zero, negative, integers) in REALS {
        for (x, expect) in [
            (0.0, zero),
            (-1.0, negative),
            (f64::NAN, AtSet),
            (f64::INFINITY, AtSet),
            (f64::NEG_INFINITY, AtSet),
            (1e300, AtSet),
            (-1e300, AtSet),
        ] {
            check_real(name, vr, x, expect, integers);
            cases += 1;
        }
    }
    // The table covers every Real parameter of the model description.
    let declared = DESCRIPTION
        .variables
        .iter()
        .filter(|v| v.causality == fmi2_cs::Causality::Parameter && matches!(v.kind, VarType::Real { .. }))
        .count();
    assert_eq!(REALS.len(), declared, "a Real parameter is missing from the table");
    assert_eq!(cases, 7 * declared);
}

#[test]
fn every_integer_parameter_outside_its_range() {
    for &(name, vr, values) in INTEGERS {
        for &x in values {
            let case = format!("{name} = {x}");
            let mut inst = ready(&format!("bad-{name}"), &[]);
            assert_eq!(inst.set_integer(&[vr], &[x]), Status::Error, "{case}");
            let log = inst.take_log();
            let v = DESCRIPTION.variable_by_name(name).expect("in the table");
            let VarType::Integer { min: Some(lo), max: Some(hi), .. } = v.kind else { panic!("{name}: bounds") };
            assert!(log.contains(&format!("\"{name}\"")), "{case}: {log}");
            assert!(log.contains(&format!("[{lo}, {hi}]")), "{case}: the range [{lo}, {hi}]: {log}");
            assert_recovers(&mut inst, &case);
        }
    }
    let declared = DESCRIPTION
        .variables
        .iter()
        .filter(|v| v.causality == fmi2_cs::Causality::Parameter && matches!(v.kind, VarType::Integer { .. }))
        .count();
    assert_eq!(INTEGERS.len(), declared, "an Integer parameter is missing from the table");
}

/// fmi2Boolean is a C int: any non-zero value is true (as C reads it), never an error.
#[test]
fn boolean_parameter_takes_any_int_as_c_does() {
    for x in [2, -1, i32::MAX, i32::MIN] {
        let inst = ready("bool", &[]);
        assert_eq!(inst.set_boolean(&[b::NONLINEAR], &[x]), Status::Ok);
        let (s, v) = inst.get_boolean(&[b::NONLINEAR]);
        assert_eq!((s, v[0]), (Status::Ok, 1), "nonlinear = {x} reads back as fmi2True");
        assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    }
}

/// The physics checks that need several parameters at once.
#[test]
fn combinations_refused_at_initialisation() {
    type Case = (&'static str, &'static [(u32, f64)], &'static [&'static str]);
    let cases: &[Case] = &[
        ("thickness > R/2", &[(r::R, 0.1), (r::THICKNESS, 0.06)], &["`thickness`", "0 < e <= R/2"]),
        ("2 beta < gamma", &[(r::NEWMARK_BETA, 0.3), (r::NEWMARK_GAMMA, 0.8)], &["`newmarkBeta`", "`newmarkGamma`"]),
        ("kR = kTheta = 0", &[(r::K_R, 0.0), (r::K_THETA, 0.0), (r::OMEGA, 0.0)], &["`kR`", "singular"]),
    ];
    for (case, reals, fragments) in cases {
        let mut inst = ready("combination", &[]);
        for (vr, x) in *reals {
            assert_eq!(inst.set_real(&[*vr], &[*x]), Status::Ok, "{case}");
        }
        assert_eq!(inst.exit_initialization_mode(), Status::Error, "{case}");
        let log = inst.take_log();
        for f in *fragments {
            assert!(log.contains(f), "{case}: `{f}` in {log}");
        }
        assert_recovers(&mut inst, case);
    }
}
