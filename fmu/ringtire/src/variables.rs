//! The RingTire variable table: the one source of truth for value references, causalities,
//! declared types and the FMU-only variables. The model description (`modelDescription.xml`)
//! and the FMU's documentation are generated from it. The physics parameters' names,
//! descriptions, units, start values and ranges come from the physics' table
//! ([`ringtire::spec`]), which the validation and the command line read too.

use dynamics_fmu::{fixed, integer_parameter, parameter};
use fmi2_cs::si::{types, unit};
use fmi2_cs::{
    Causality as C, CoSimulationCapabilities, DefaultExperiment, LogCategory, ModelDescription, ScalarVariable as Var,
    TypeDefinition, UnitDefinition, Variability as V,
};
use ringtire::dynamics::Extrapolation;
use ringtire::spec;
use ringtire_road::spec as road;

/// Real value references.
pub mod real {
    pub const E: u32 = 0;
    pub const RHO: u32 = 1;
    pub const R: u32 = 2;
    pub const THICKNESS: u32 = 3;
    pub const WIDTH: u32 = 4;
    pub const NU: u32 = 5;
    pub const K_R: u32 = 6;
    pub const K_THETA: u32 = 7;
    pub const PRESSURE: u32 = 8;
    pub const OMEGA: u32 = 9;
    pub const LOAD: u32 = 10;
    pub const ALPHA_M: u32 = 11;
    pub const BETA_K: u32 = 12;
    pub const NEWMARK_BETA: u32 = 13;
    pub const NEWMARK_GAMMA: u32 = 14;
    pub const MAX_STEP: u32 = 15;
    pub const RHO_INF: u32 = 16;
    pub const K_CONTACT: u32 = 17;
    pub const C_CONTACT: u32 = 18;
    // Inputs.
    pub const BASE_FX: u32 = 20;
    pub const BASE_FZ: u32 = 21;
    pub const HUB_X: u32 = 22;
    pub const HUB_Z: u32 = 23;
    pub const ROAD_Z: u32 = 24;
    // Outputs.
    pub const HUB_FX: u32 = 30;
    pub const HUB_FZ: u32 = 31;
    pub const BASE_U: u32 = 32;
    pub const BASE_W: u32 = 33;
    pub const ENERGY: u32 = 34;
    pub const CONTACT_FORCE: u32 = 35;
    // Calculated parameters.
    pub const STATIC_BASE_U: u32 = 40;
    pub const STATIC_BASE_W: u32 = 41;
    pub const STATIC_HUB_FZ: u32 = 42;
    pub const VERTICAL_STIFFNESS: u32 = 43;
    pub const LONGITUDINAL_STIFFNESS: u32 = 44;
    pub const NEWTON_RESIDUAL: u32 = 45;
    // The footprint contact (contact = 3) and its road.
    pub const K_FOOTPRINT: u32 = 80;
    pub const C_FOOTPRINT: u32 = 81;
    pub const ROLLING_RADIUS: u32 = 82;
    pub const ROAD_HEIGHT: u32 = 83;
    pub const ROAD_FEATURE_LENGTH: u32 = 84;
    pub const ROAD_START: u32 = 85;
    pub const ROAD_EDGE_RADIUS: u32 = 86;
    pub const ROAD_FADE: u32 = 87;
    pub const ROAD_LENGTH: u32 = 88;
    pub const ROAD_STEP: u32 = 89;
    // Wheel-centre outputs.
    pub const HUB_MY: u32 = 90;
    pub const LOADED_RADIUS: u32 = 91;
    pub const DEFLECTION: u32 = 92;
    pub const CONTACT_LENGTH: u32 = 93;
    pub const DISTANCE: u32 = 94;
    pub const ROAD_QUERY_X: u32 = 95;
}

/// Integer value references (distinct from the Real ones, so that model-structure
/// dependencies, given as value references, are unambiguous).
pub mod integer {
    pub const NODES: u32 = 50;
    pub const SCHEME: u32 = 51;
    pub const INTEGRATOR: u32 = 52;
    pub const NEWTON_ITERATIONS: u32 = 53;
    pub const CONTACT: u32 = 54;
    pub const INPUT_EXTRAPOLATION: u32 = 55;
    pub const CONTACT_POINTS: u32 = 56;
    pub const ROAD: u32 = 57;
    pub const ROAD_CLASS: u32 = 58;
    pub const ROAD_SEED: u32 = 59;
}

/// Boolean value references.
pub mod boolean {
    pub const NONLINEAR: u32 = 60;
}

/// String value references.
pub mod string {
    pub const ROAD_FILE: u32 = 70;
}

use boolean as b;
use integer as i;
use real as r;

static TYPES: &[TypeDefinition] = &[
    types::ANGULAR_VELOCITY,
    types::DAMPING,
    types::DENSITY,
    types::ENERGY,
    types::FORCE,
    types::INVERSE_TIME,
    types::LENGTH,
    types::PRESSURE,
    types::RATIO,
    TypeDefinition::real("SidewallStiffness").quantity("StiffnessPerLength").unit("N/m2"),
    types::STIFFNESS,
    types::TIME,
    types::TORQUE,
    TypeDefinition::real("FootprintStiffness").quantity("StiffnessPerLength").unit("N/m2"),
    TypeDefinition::real("FootprintDamping").quantity("DampingPerLength").unit("N.s/m2"),
];

static UNITS: &[UnitDefinition] = &[
    unit::PA,
    unit::N_PER_M2,
    unit::KG_PER_M3,
    unit::M,
    unit::ONE,
    unit::RAD_PER_S,
    unit::N,
    unit::N_PER_M,
    unit::J,
    unit::S,
    unit::PER_S,
    unit::N_S_PER_M,
    unit::N_S_PER_M2,
    unit::N_M,
];

/// Everything the stationary state depends on.
const STATIONARY: [u32; 30] = [
    r::E,
    r::RHO,
    r::R,
    r::THICKNESS,
    r::WIDTH,
    r::NU,
    r::K_R,
    r::K_THETA,
    r::PRESSURE,
    r::OMEGA,
    r::LOAD,
    i::NODES,
    i::SCHEME,
    b::NONLINEAR,
    i::CONTACT,
    r::K_FOOTPRINT,
    r::C_FOOTPRINT,
    i::CONTACT_POINTS,
    i::ROAD,
    r::ROAD_HEIGHT,
    r::ROAD_FEATURE_LENGTH,
    r::ROAD_START,
    r::ROAD_EDGE_RADIUS,
    r::ROAD_FADE,
    i::ROAD_CLASS,
    i::ROAD_SEED,
    r::ROAD_LENGTH,
    r::ROAD_STEP,
    string::ROAD_FILE,
    r::ROLLING_RADIUS,
];

/// `STATIONARY` followed by the wheel-centre inputs (which move the spring ends).
const fn with_hub_inputs() -> [u32; 32] {
    let mut out = [0; 32];
    let mut k = 0;
    while k < STATIONARY.len() {
        out[k] = STATIONARY[k];
        k += 1;
    }
    out[30] = r::HUB_X;
    out[31] = r::HUB_Z;
    out
}

static DEPENDS_STATIONARY: [u32; 30] = STATIONARY;
static DEPENDS_CONTACT: [u32; 5] = [r::LOAD, r::K_CONTACT, i::CONTACT, r::ROAD_Z, r::BASE_FZ];
static DEPENDS_STATIONARY_AND_HUB: [u32; 32] = with_hub_inputs();
/// The hub force and the energy depend on the wheel-centre inputs at once (the sidewall
/// springs' far ends move with them).
static DEPENDS_HUB: [u32; 2] = [r::HUB_X, r::HUB_Z];
/// The contact force: load + baseFz (contact = 1), or the road spring's far end (contact = 2).
static DEPENDS_BASE_AND_ROAD: [u32; 2] = [r::BASE_FZ, r::ROAD_Z];

static VARIABLES: &[Var] = &[
    // Ring parameters: Table 2 of the paper.
    parameter(&spec::E, r::E, "Pressure"),
    parameter(&spec::RHO, r::RHO, "Density"),
    parameter(&spec::R, r::R, "Length"),
    parameter(&spec::THICKNESS, r::THICKNESS, "Length"),
    parameter(&spec::WIDTH, r::WIDTH, "Length"),
    parameter(&spec::NU, r::NU, "Ratio"),
    parameter(&spec::K_R, r::K_R, "SidewallStiffness"),
    parameter(&spec::K_THETA, r::K_THETA, "SidewallStiffness"),
    // Load case.
    parameter(&spec::PRESSURE, r::PRESSURE, "Pressure"),
    parameter(&spec::OMEGA, r::OMEGA, "AngularVelocity"),
    parameter(&spec::LOAD, r::LOAD, "Force"),
    // Damping and time integration.
    parameter(&spec::ALPHA_M, r::ALPHA_M, "InverseTime"),
    parameter(&spec::BETA_K, r::BETA_K, "Time"),
    fixed("newmarkBeta", r::NEWMARK_BETA, "Ratio", 0.25, 0.0, 1.0)
        .description("Newmark beta (integrator = 1); unconditionally stable for 2 beta >= gamma >= 1/2"),
    fixed("newmarkGamma", r::NEWMARK_GAMMA, "Ratio", 0.5, 0.5, 2.0).description("Newmark gamma (integrator = 1)"),
    fixed("maxStep", r::MAX_STEP, "Time", 1e-4, 1e-9, 1.0)
        .description("Largest internal time step; a communication step is split into equal sub-steps"),
    fixed("rhoInf", r::RHO_INF, "Ratio", 0.9, 0.0, 1.0)
        .description("High-frequency spectral radius of generalised-alpha (integrator = 2)"),
    // Road contact (contact = 2, 3).
    Var::integer("contact", i::CONTACT, C::Parameter, V::Fixed)
        .start_integer(1)
        .min_integer(1)
        .max_integer(3)
        .description("Base condition: 1 prescribed base force (baseFx, baseFz; the paper's), 2 road under the base node (contact spring and damper on roadZ; cannot pull), 3 footprint on the road `road` (distributed tread layer kFootprint, cFootprint; cannot pull)"),
    parameter(&spec::K_CONTACT, r::K_CONTACT, "Stiffness"),
    parameter(&spec::C_CONTACT, r::C_CONTACT, "Damping"),
    // The footprint contact (contact = 3) and its road.
    parameter(&spec::K_FOOTPRINT, r::K_FOOTPRINT, "FootprintStiffness"),
    parameter(&spec::C_FOOTPRINT, r::C_FOOTPRINT, "FootprintDamping"),
    integer_parameter(&spec::CONTACT_POINTS, i::CONTACT_POINTS),
    parameter(&spec::ROLLING_RADIUS, r::ROLLING_RADIUS, "Length"),
    integer_parameter(&road::ROAD, i::ROAD),
    parameter(&road::ROAD_HEIGHT, r::ROAD_HEIGHT, "Length"),
    parameter(&road::ROAD_FEATURE_LENGTH, r::ROAD_FEATURE_LENGTH, "Length"),
    parameter(&road::ROAD_START, r::ROAD_START, "Length"),
    parameter(&road::ROAD_EDGE_RADIUS, r::ROAD_EDGE_RADIUS, "Length"),
    parameter(&road::ROAD_FADE, r::ROAD_FADE, "Length"),
    integer_parameter(&road::ROAD_CLASS, i::ROAD_CLASS),
    integer_parameter(&road::ROAD_SEED, i::ROAD_SEED),
    parameter(&road::ROAD_LENGTH, r::ROAD_LENGTH, "Length"),
    parameter(&road::ROAD_STEP, r::ROAD_STEP, "Length"),
    Var::string("roadFile", string::ROAD_FILE, C::Parameter, V::Fixed)
        .start_string("")
        .description("Road file of road = 7, absolute or relative to the FMU's resources folder: a two-column table (s, z in m; # comments) or OpenCRG (.crg: the height along the reference line averaged over the tyre width)"),
    integer_parameter(&spec::NODES, i::NODES),
    Var::integer("scheme", i::SCHEME, C::Parameter, V::Fixed)
        .start_integer(1)
        .min_integer(1)
        .max_integer(2)
        .description("Discretisation: 1 staggered (converges, balances exactly), 2 collocated (the paper's, locks)"),
    Var::integer("integrator", i::INTEGRATOR, C::Parameter, V::Fixed)
        .start_integer(1)
        .min_integer(1)
        .max_integer(2)
        .description("Time integrator: 1 Newmark (newmarkBeta, newmarkGamma), 2 generalised-alpha (rhoInf)"),
    Var::integer("inputExtrapolation", i::INPUT_EXTRAPOLATION, C::Parameter, V::Fixed)
        .start_integer(Extrapolation::DEFAULT_CODE)
        .min_integer(1)
        .max_integer(Extrapolation::MAX_CODE)
        .description(Extrapolation::DESCRIPTION),
    Var::boolean("nonlinear", b::NONLINEAR, C::Parameter, V::Fixed)
        .start_boolean(true)
        .description("Geometrically nonlinear stationary state (false: linear about the undeformed ring)"),
    // Inputs. A value set before fmi2DoStep(t, h) is the input at t (FMI 2.0); over the step it
    // follows the derivatives set with fmi2SetRealInputDerivatives, or inputExtrapolation.
    Var::real("baseFx", r::BASE_FX, C::Input, V::Continuous)
        .declared_type("Force")
        .start(0.0)
        .description("Dynamic contact force at the base, x (forward)"),
    Var::real("baseFz", r::BASE_FZ, C::Input, V::Continuous)
        .declared_type("Force")
        .start(0.0)
        .description("Dynamic contact force at the base, z (up)"),
    Var::real("hubX", r::HUB_X, C::Input, V::Continuous)
        .declared_type("Length")
        .start(0.0)
        .description("Wheel-centre displacement from its stationary position, x (forward)"),
    Var::real("hubZ", r::HUB_Z, C::Input, V::Continuous)
        .declared_type("Length")
        .start(0.0)
        .description("Wheel-centre displacement from its stationary position, z (up)"),
    Var::real("roadZ", r::ROAD_Z, C::Input, V::Continuous)
        .declared_type("Length")
        .start(0.0)
        .description("Road height relative to its stationary level: under the contact point (contact = 2), at roadQueryX ahead of the wheel centre (contact = 3, road = 8)"),
    // Outputs.
    Var::real("hubFx", r::HUB_FX, C::Output, V::Continuous)
        .declared_type("Force")
        .depends_on(&DEPENDS_HUB)
        .initially_depends_on(&DEPENDS_STATIONARY_AND_HUB)
        .description("Total force of the ring on the wheel centre, x (forward)"),
    Var::real("hubFz", r::HUB_FZ, C::Output, V::Continuous)
        .declared_type("Force")
        .depends_on(&DEPENDS_HUB)
        .initially_depends_on(&DEPENDS_STATIONARY_AND_HUB)
        .description("Total force of the ring on the wheel centre, z (up); equals load at rest"),
    Var::real("baseU", r::BASE_U, C::Output, V::Continuous)
        .declared_type("Length")
        .depends_on(&[])
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Total radial displacement of the base node (positive outwards, i.e. down)"),
    Var::real("baseW", r::BASE_W, C::Output, V::Continuous)
        .declared_type("Length")
        .depends_on(&[])
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description(
            "Total tangential displacement of the base node (positive along the material flow, i.e. backwards)",
        ),
    Var::real("energy", r::ENERGY, C::Output, V::Continuous)
        .declared_type("Energy")
        .depends_on(&DEPENDS_HUB)
        .initially_depends_on(&[])
        .description("Mechanical energy of the vibration about the stationary state"),
    Var::real("contactForce", r::CONTACT_FORCE, C::Output, V::Continuous)
        .declared_type("Force")
        .depends_on(&DEPENDS_BASE_AND_ROAD)
        .initially_depends_on(&DEPENDS_CONTACT)
        .description("Vertical contact force on the ring: road contact force (>= 0, zero while airborne) for contact = 2 and 3, load + baseFz for contact = 1"),
    Var::real("hubMy", r::HUB_MY, C::Output, V::Continuous)
        .declared_type("Torque")
        .depends_on(&[])
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Moment of the ring on the wheel centre about the axle (y, left: positive in the sense of forward rolling), from the tangential sidewall springs and their dampers"),
    Var::real("loadedRadius", r::LOADED_RADIUS, C::Output, V::Continuous)
        .declared_type("Length")
        .depends_on(&DEPENDS_HUB)
        .initially_depends_on(&DEPENDS_STATIONARY_AND_HUB)
        .description("Height of the wheel centre above the road under it (contact = 3; contact = 1, 2: above the base node's ring fibre)"),
    Var::real("deflection", r::DEFLECTION, C::Output, V::Continuous)
        .declared_type("Length")
        .depends_on(&DEPENDS_HUB)
        .initially_depends_on(&DEPENDS_STATIONARY_AND_HUB)
        .description("Free radius minus loaded radius (contact = 3: the free radius of the tread's outer surface, R + e/2; contact = 1, 2: R)"),
    Var::real("contactLength", r::CONTACT_LENGTH, C::Output, V::Continuous)
        .declared_type("Length")
        .depends_on(&[])
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Length of the contact patches along x (contact = 3; 0 for the point contacts)"),
    Var::real("distance", r::DISTANCE, C::Output, V::Continuous)
        .declared_type("Length")
        .depends_on(&[])
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Road travelled since the start, Omega rollingRadius t (contact = 3), Omega R t otherwise"),
    // Calculated parameters of the stationary state.
    Var::real("staticBaseU", r::STATIC_BASE_U, C::CalculatedParameter, V::Fixed)
        .declared_type("Length")
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Stationary radial displacement of the base node"),
    Var::real("staticBaseW", r::STATIC_BASE_W, C::CalculatedParameter, V::Fixed)
        .declared_type("Length")
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Stationary tangential displacement of the base node"),
    Var::real("staticHubFz", r::STATIC_HUB_FZ, C::CalculatedParameter, V::Fixed)
        .declared_type("Force")
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Stationary vertical wheel-centre force (equals load for the staggered scheme)"),
    Var::real("verticalStiffness", r::VERTICAL_STIFFNESS, C::CalculatedParameter, V::Fixed)
        .declared_type("Stiffness")
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Static vertical stiffness of the loaded, rotating tyre: at the contact point (contact = 1, 2), of the footprint on the road, dF/d(deflection) over +-2 % (contact = 3)"),
    Var::real("longitudinalStiffness", r::LONGITUDINAL_STIFFNESS, C::CalculatedParameter, V::Fixed)
        .declared_type("Stiffness")
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Static longitudinal stiffness at the contact point of the loaded, rotating tyre"),
    Var::real("roadQueryX", r::ROAD_QUERY_X, C::CalculatedParameter, V::Fixed)
        .declared_type("Length")
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("road = 8: how far ahead of the wheel centre (x, forward) the road height roadZ is wanted at every communication point (0 otherwise); communication steps up to 0.01 s keep the footprint on road already fed"),
    Var::real("newtonResidual", r::NEWTON_RESIDUAL, C::CalculatedParameter, V::Fixed)
        .declared_type("Ratio")
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Final residual of the stationary solve, relative to the applied force scale"),
    Var::integer("newtonIterations", i::NEWTON_ITERATIONS, C::CalculatedParameter, V::Fixed)
        .initially_depends_on(&DEPENDS_STATIONARY)
        .description("Newton iterations of the stationary solve"),
];

static LOG_CATEGORIES: &[LogCategory] = &[
    LogCategory::new("logInit", "Stationary solve and linearisation at initialisation"),
    LogCategory::new("logStep", "Time-step sizes and factorisations"),
];

/// The RingTire model description.
pub static DESCRIPTION: ModelDescription = ModelDescription::new("RingTire", "RingTire", VARIABLES)
    .description(
        "Nonlinear circular ring tire model with rotating effects (Vu, Duhamel, Abbadi, Yin, Gaudin): \
         rolling-tire vibrations 0-400 Hz about the loaded, rotating stationary state",
    )
    .author("RingTire developers")
    .version(env!("CARGO_PKG_VERSION"))
    .license("MIT OR Apache-2.0")
    .generation_tool(concat!("RingTire ", env!("CARGO_PKG_VERSION"), " (fmi2-cs)"))
    .units(UNITS)
    .types(TYPES)
    .log_categories(LOG_CATEGORIES)
    .default_experiment(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(0.1),
        tolerance: None,
        step_size: Some(1e-4),
    })
    .capabilities(CoSimulationCapabilities {
        can_interpolate_inputs: true,
        max_output_derivative_order: 1,
        ..CoSimulationCapabilities::DEFAULT
    });
