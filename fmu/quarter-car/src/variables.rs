//! The QuarterCar variable table: the one source of truth for its model description.

use dynamics_fmu::{fixed, parameter};
use fmi2_cs::si::{types, unit};
use fmi2_cs::{
    Causality as C, CoSimulationCapabilities, DefaultExperiment, ModelDescription, ScalarVariable as Var,
    TypeDefinition, UnitDefinition, Variability as V,
};
use ringtire::dynamics::Extrapolation;
use ringtire_vehicle::QuarterCarParams;
use ringtire_vehicle::quarter_car::spec as qc;

/// Real value references.
pub mod real {
    pub const MS: u32 = 0;
    pub const MU: u32 = 1;
    pub const KS: u32 = 2;
    pub const CS: u32 = 3;
    pub const G: u32 = 4;
    pub const MAX_STEP: u32 = 5;
    pub const HUB_FZ: u32 = 10;
    pub const HUB_Z: u32 = 20;
    pub const BODY_Z: u32 = 21;
    pub const BODY_ACC: u32 = 22;
    pub const SUSPENSION_TRAVEL: u32 = 23;
    pub const STATIC_HUB_FZ: u32 = 30;
}

/// Integer value references (distinct from the Real ones).
pub mod integer {
    pub const INPUT_EXTRAPOLATION: u32 = 40;
}

use integer as i;
use real as r;

static TYPES: &[TypeDefinition] =
    &[types::ACCELERATION, types::DAMPING, types::FORCE, types::LENGTH, types::MASS, types::STIFFNESS, types::TIME];

static UNITS: &[UnitDefinition] =
    &[unit::KG, unit::N_PER_M, unit::N_S_PER_M, unit::M_PER_S2, unit::S, unit::N, unit::M];

static MASSES_AND_GRAVITY: [u32; 3] = [r::MS, r::MU, r::G];

static VARIABLES: &[Var] = &[
    parameter(&qc::MS, r::MS, "Mass"),
    parameter(&qc::MU, r::MU, "Mass"),
    parameter(&qc::KS, r::KS, "Stiffness"),
    parameter(&qc::CS, r::CS, "Damping"),
    parameter(&qc::G, r::G, "Acceleration"),
    fixed("maxStep", r::MAX_STEP, "Time", 1e-4, 1e-9, 1.0)
        .description("Largest internal time step; a communication step is split into equal sub-steps"),
    Var::integer("inputExtrapolation", i::INPUT_EXTRAPOLATION, C::Parameter, V::Fixed)
        .start_integer(Extrapolation::DEFAULT_CODE)
        .min_integer(1)
        .max_integer(Extrapolation::MAX_CODE)
        .description(Extrapolation::DESCRIPTION),
    // A value set before fmi2DoStep(t, h) is the input at t (FMI 2.0); over the step it follows
    // the derivatives set with fmi2SetRealInputDerivatives, or inputExtrapolation.
    Var::real("hubFz", r::HUB_FZ, C::Input, V::Continuous)
        .declared_type("Force")
        .start(QuarterCarParams::DEFAULT.static_hub_force())
        .description("Vertical force of the tyre on the wheel centre (up); (ms + mu) g at static equilibrium"),
    Var::real("hubZ", r::HUB_Z, C::Output, V::Continuous)
        .declared_type("Length")
        .depends_on(&[])
        .initially_depends_on(&[])
        .description("Wheel-centre displacement from static equilibrium (up); no direct dependence on hubFz"),
    Var::real("bodyZ", r::BODY_Z, C::Output, V::Continuous)
        .declared_type("Length")
        .depends_on(&[])
        .initially_depends_on(&[])
        .description("Body displacement from static equilibrium (up)"),
    Var::real("bodyAcc", r::BODY_ACC, C::Output, V::Continuous)
        .declared_type("Acceleration")
        .depends_on(&[])
        .initially_depends_on(&[])
        .description("Body acceleration (up)"),
    Var::real("suspensionTravel", r::SUSPENSION_TRAVEL, C::Output, V::Continuous)
        .declared_type("Length")
        .depends_on(&[])
        .initially_depends_on(&[])
        .description("Suspension compression from static equilibrium, hubZ - bodyZ"),
    Var::real("staticHubFz", r::STATIC_HUB_FZ, C::CalculatedParameter, V::Fixed)
        .declared_type("Force")
        .initially_depends_on(&MASSES_AND_GRAVITY)
        .description("Wheel-centre force at static equilibrium, (ms + mu) g: the tyre's load"),
];

/// The QuarterCar model description.
pub static DESCRIPTION: ModelDescription = ModelDescription::new("QuarterCar", "QuarterCar", VARIABLES)
    .description(
        "Quarter car (sprung and unsprung mass, suspension spring and damper) driven by the tyre's wheel-centre force",
    )
    .author("RingTire developers")
    .version(env!("CARGO_PKG_VERSION"))
    .license("MIT OR Apache-2.0")
    .generation_tool(concat!("RingTire ", env!("CARGO_PKG_VERSION"), " (fmi2-cs)"))
    .units(UNITS)
    .types(TYPES)
    .default_experiment(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(1.0),
        tolerance: None,
        step_size: Some(1e-4),
    })
    .capabilities(CoSimulationCapabilities {
        can_interpolate_inputs: true,
        max_output_derivative_order: 1,
        ..CoSimulationCapabilities::DEFAULT
    });
