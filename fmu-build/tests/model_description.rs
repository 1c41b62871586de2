//! The checked-in model descriptions equal what the variable tables generate, and parse as
//! FMI 2.0.

use std::str::FromStr;

use fmi_schema::fmi2::Fmi2ModelDescription;

#[test]
fn checked_in_model_descriptions_match_the_variable_tables() {
    for spec in fmu_build::all() {
        let generated = fmu_build::model_description(&spec).unwrap();
        let path = fmu_build::workspace_root().join(spec.checked_in_description);
        let checked_in = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            checked_in == generated,
            "{} is out of date: run `cargo run -p fmu-build --release -- --write-model-description`",
            path.display()
        );
    }
}

#[test]
fn generated_model_description_parses_and_names_the_guid() {
    let spec = fmu_build::ringtire();
    let xml = fmu_build::model_description(&spec).unwrap();
    let md = Fmi2ModelDescription::from_str(&xml).expect("valid FMI 2.0 model description");
    assert_eq!(md.model_name, "RingTire");
    assert_eq!(md.guid, spec.description.guid());
    let names: Vec<&str> = md.model_variables.variables.iter().map(|v| v.name.as_str()).collect();
    for required in [
        "E",
        "rho",
        "R",
        "thickness",
        "width",
        "nu",
        "kR",
        "kTheta",
        "pressure",
        "Omega",
        "load",
        "nodes",
        "scheme",
        "nonlinear",
        "alphaM",
        "betaK",
        "newmarkBeta",
        "newmarkGamma",
        "maxStep",
        "baseFx",
        "baseFz",
        "hubX",
        "hubZ",
        "hubFx",
        "hubFz",
        "baseU",
        "baseW",
        "staticBaseU",
        "newtonIterations",
    ] {
        assert!(names.contains(&required), "variable {required} missing");
    }
}

/// The README explains every variable of the FMU: each name appears in it, in backticks.
#[test]
fn readme_mentions_every_variable() {
    let readme = std::fs::read_to_string(fmu_build::workspace_root().join("README.md")).unwrap();
    for spec in fmu_build::all() {
        for v in spec.description.variables {
            assert!(readme.contains(&format!("`{}`", v.name)), "README.md does not mention `{}`", v.name);
        }
    }
}
