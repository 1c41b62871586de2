//! Every parameter at zero, negative, NaN, ±infinity and absurdly large: fmi2Error from the call
//! that can tell (fmi2SetReal/fmi2SetInteger for values outside the declared [min, max],
//! fmi2ExitInitializationMode for what needs the physics, such as 0 < thickness <= R/2), a
//! message naming the parameter and its allowed range, and a working instance after fmi2Reset.

use fmi2_cs::VarType;
use ringtire_fmu::DESCRIPTION;
use ringtire_fmu::variables::{boolean as b, integer as i, real as r, string as st};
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
    ("kFootprint", r::K_FOOTPRINT, AtInit, AtSet, FOOTPRINT),
    ("cFootprint", r::C_FOOTPRINT, Valid, AtSet, FOOTPRINT),
    ("rollingRadius", r::ROLLING_RADIUS, Valid, AtSet, FOOTPRINT),
    ("roadHeight", r::ROAD_HEIGHT, Valid, Valid, BUMP),
    ("roadFeatureLength", r::ROAD_FEATURE_LENGTH, AtInit, AtSet, BUMP),
    ("roadStart", r::ROAD_START, Valid, Valid, BUMP),
    ("roadEdgeRadius", r::ROAD_EDGE_RADIUS, Valid, AtSet, CLEAT),
    ("roadFade", r::ROAD_FADE, Valid, AtSet, RANDOM),
    ("roadLength", r::ROAD_LENGTH, AtInit, AtSet, RANDOM),
    ("roadStep", r::ROAD_STEP, AtSet, AtSet, BUMP),
];

/// The footprint contact on a flat road, a bump, a cleat and a random road.
const FOOTPRINT: Settings = &[(i::CONTACT, 3)];
const BUMP: Settings = &[(i::CONTACT, 3), (i::ROAD, 3)];
const CLEAT: Settings = &[(i::CONTACT, 3), (i::ROAD, 2)];
const RANDOM: Settings = &[(i::CONTACT, 3), (i::ROAD, 6)];

/// Integer parameters: every one of these values is outside the declared range.
const INTEGERS: &[(&str, u32, &[i32])] = &[
    ("contact", i::CONTACT, &[0, -1, 4, i32::MAX, i32::MIN]),
    ("contactPoints", i::CONTACT_POINTS, &[0, -1, 65, i32::MAX, i32::MIN]),
    ("road", i::ROAD, &[0, -1, 9, i32::MAX, i32::MIN]),
    ("roadClass", i::ROAD_CLASS, &[0, -1, 9, i32::MAX, i32::MIN]),
    ("roadSeed", i::ROAD_SEED, &[-1, i32::MIN]),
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

/// The footprint contact's combinations and road files: refused at initialisation with a message
/// naming the parameter (or the file, its line and what was expected).
#[test]
fn footprint_and_road_files_refused_at_initialisation() {
    let dir = std::env::temp_dir().join(format!("ringtire-bad-roads-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    let nan = file("nan.csv", "# s z\n0 0\n1 0.001\n2 nan\n3 0\n");
    let decreasing = file("decreasing.csv", "0 0\n1 0\n0.5 0.01\n");
    let missing = dir.join("no-such-road.csv").to_string_lossy().into_owned();
    type Case<'a> = (&'a str, &'a [(u32, i32)], &'a [(u32, f64)], Option<&'a str>, Vec<&'a str>);
    let cases: Vec<Case> = vec![
        ("linear stationary state", &[(i::CONTACT, 3)], &[], None, vec!["`nonlinear`", "contact = 3"]),
        ("generalised-alpha", &[(i::CONTACT, 3), (i::INTEGRATOR, 2)], &[], None, vec!["`integrator`", "Newmark"]),
        ("a load the footprint cannot carry", &[(i::CONTACT, 3)], &[(r::LOAD, 1e6)], None, vec!["load"]),
        (
            "a cleat taller than the free radius",
            &[(i::CONTACT, 3), (i::ROAD, 2)],
            &[(r::ROAD_HEIGHT, 0.5), (r::ROAD_START, 1.0)],
            None,
            vec!["road height 0.5 m", "allowed range"],
        ),
        ("an empty roadFile", &[(i::CONTACT, 3), (i::ROAD, 7)], &[], Some(""), vec!["`roadFile`", "empty"]),
        (
            "a missing road file",
            &[(i::CONTACT, 3), (i::ROAD, 7)],
            &[],
            Some(&missing),
            vec!["no-such-road.csv", "cannot read"],
        ),
        ("a CSV with a NaN", &[(i::CONTACT, 3), (i::ROAD, 7)], &[], Some(&nan), vec!["nan.csv", "line 4"]),
        (
            "a CSV with s going back",
            &[(i::CONTACT, 3), (i::ROAD, 7)],
            &[],
            Some(&decreasing),
            vec!["decreasing.csv", "line 3"],
        ),
    ];
    for (case, integers, reals, road_file, fragments) in cases {
        let mut inst = ready("footprint", integers);
        for (vr, x) in reals {
            assert_eq!(inst.set_real(&[*vr], &[*x]), Status::Ok, "{case}");
        }
        if case == "linear stationary state" {
            assert_eq!(inst.set_boolean(&[b::NONLINEAR], &[0]), Status::Ok);
        }
        if let Some(f) = road_file {
            assert_eq!(inst.set_string(&[st::ROAD_FILE], &[f]), Status::Ok, "{case}");
        }
        assert_eq!(inst.exit_initialization_mode(), Status::Error, "{case}");
        let log = inst.take_log();
        for f in &fragments {
            assert!(log.contains(f), "{case}: `{f}` in {log}");
        }
        assert_recovers(&mut inst, case);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A truncated OpenCRG file is refused at initialisation naming the file, the line and what
/// was expected.
#[test]
fn a_truncated_opencrg_file_is_refused_by_line() {
    let dir = std::env::temp_dir().join(format!("ringtire-bad-crg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The class B road: evenly spaced rows, so its header says how many there are.
    let (_, text) = ringtire_road::samples::files().unwrap().remove(1);
    let lines: Vec<&str> = text.lines().collect();
    let path = dir.join("truncated.crg");
    // The header and half of the data section.
    let data = lines.iter().position(|l| l.starts_with("$$$$")).unwrap();
    let cut = data + 1 + (lines.len() - data - 1) / 2;
    std::fs::write(&path, lines[..cut].join("\n") + "\n").unwrap();
    let mut inst = ready("crg", &[(i::CONTACT, 3), (i::ROAD, 7)]);
    assert_eq!(inst.set_string(&[st::ROAD_FILE], &[&path.to_string_lossy()]), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Error);
    let log = inst.take_log();
    assert!(log.contains("truncated.crg") && log.contains("line") && log.contains("rows"), "{log}");
    assert_recovers(&mut inst, "truncated OpenCRG");
    std::fs::remove_dir_all(&dir).ok();
}

/// road = 8 (the road fed by the master): a communication step longer than the look-ahead
/// allows, and a step so short at so low a speed that the look-ahead buffer would overflow,
/// are fmi2Error naming the step and the buffer's limit; the instance recovers after a reset.
#[test]
fn the_fed_road_refuses_a_step_too_long_and_a_buffer_overflow() {
    let fed = [(i::CONTACT, 3), (i::ROAD, 8)];
    let mut inst = ready("fed", &fed);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok, "{}", inst.take_log());
    assert_eq!(inst.do_step(0.0, 0.02), Status::Error);
    let log = inst.take_log();
    assert!(log.contains("communication step h = 0.02 s") && log.contains("road = 8"), "{log}");
    assert_recovers(&mut inst, "fed road, long step");
    // 0.1 rad/s (0.0285 m/s) at h = 1e-6 s: 2.85e-8 m between samples, the 0.3 m the buffer
    // spans would need 1e7 of them: it holds 16384.
    let mut inst = ready("fed", &fed);
    assert_eq!(inst.set_real(&[r::OMEGA, r::MAX_STEP], &[0.1, 1e-6]), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok, "{}", inst.take_log());
    let mut status = Status::Ok;
    let mut k = 0;
    while status == Status::Ok && k < 20_000 {
        status = inst.do_step(k as f64 * 1e-6, 1e-6);
        k += 1;
    }
    assert_eq!(status, Status::Error, "after {k} steps");
    assert_eq!(k, 16_384 - 1, "the buffer starts with two samples and holds 16384");
    let log = inst.take_log();
    assert!(log.contains("look-ahead buffer overflow") && log.contains("at most 16384"), "{log}");
    assert_recovers(&mut inst, "fed road, buffer overflow");
}
