//! The argument groups the subcommands share: the model (ring parameters, scheme), damping and
//! road contact, the frequency and speed grids, the road, the time-domain run and the quarter car.
//!
//! The physics parameters' flags are generated from the physics' table ([`ringtire::spec`]):
//! `--NAME` with the FMU's name (`--E`, `--kR`, `--Omega`, ...), the table's default, and a help
//! line with its unit and allowed range. The descriptive names of earlier versions stay as
//! aliases ([`ALIASES`]).

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Arg, ArgMatches, Args, Command, FromArgMatches};
use ringtire::ring::params::fmt_num;
use ringtire::{Base, Damping, NewtonOptions, ParamSpec, Ring, RingParams, Scheme, StationaryState, spec};
use ringtire_vehicle::{Cleat, QuarterCarParams, RandomRoad, RoadProfile};

/// The descriptive long names the flags of the physics parameters also answer to.
pub const ALIASES: &[(&str, &[&str])] = &[
    ("E", &["youngs-modulus"]),
    ("rho", &["density"]),
    ("R", &["radius"]),
    ("nu", &["poisson"]),
    ("kR", &["k-r"]),
    ("kTheta", &["k-theta"]),
    ("Omega", &["omega"]),
    ("alphaM", &["alpha-m"]),
    ("betaK", &["beta-k"]),
    ("kContact", &["k-contact"]),
    ("cContact", &["c-contact"]),
    ("kFootprint", &["k-footprint"]),
    ("cFootprint", &["c-footprint"]),
    ("contactPoints", &["contact-points"]),
];

/// The flag `--NAME` of a physics parameter: the table's default, unit (as the value's name) and
/// range (in the help line), and the aliases.
fn spec_arg(s: &'static ParamSpec) -> Arg {
    let aliases = ALIASES.iter().find(|(name, _)| *name == s.name).map_or(&[][..], |(_, a)| a);
    let value_name = if s.integer {
        "COUNT"
    } else if s.unit.is_empty() {
        "NUMBER"
    } else {
        s.unit
    };
    let arg = Arg::new(s.name)
        .long(s.name)
        .visible_aliases(aliases.iter().copied())
        .value_name(value_name)
        .help(format!("{}; range {}", s.description, s.allowed()))
        .allow_negative_numbers(true);
    if s.integer {
        arg.value_parser(clap::value_parser!(u64)).default_value(format!("{}", s.default))
    } else {
        arg.value_parser(clap::value_parser!(f64)).default_value(fmt_num(s.default))
    }
}

/// Adds the flags of `specs` under the help heading `heading` (the heading after them as before).
fn augment(cmd: Command, heading: &'static str, specs: &[&'static ParamSpec]) -> Command {
    let before = cmd.get_next_help_heading().map(str::to_string);
    let cmd = specs.iter().fold(cmd.next_help_heading(heading), |c, s| c.arg(spec_arg(s)));
    match before {
        Some(h) => cmd.next_help_heading(h),
        None => cmd.next_help_heading(None::<&'static str>),
    }
}

/// The value of the flag of `s` (its default when not given).
fn value(m: &ArgMatches, s: &ParamSpec) -> Result<f64, clap::Error> {
    let missing = || clap::Error::raw(clap::error::ErrorKind::MissingRequiredArgument, format!("--{}", s.name));
    if s.integer {
        m.get_one::<u64>(s.name).map(|&n| n as f64).ok_or_else(missing)
    } else {
        m.get_one::<f64>(s.name).copied().ok_or_else(missing)
    }
}

/// A group of flags of physics parameters, each an `f64` field read from its spec's flag.
macro_rules! spec_group {
    ($(#[$doc:meta])* $name:ident, $heading:expr, { $($(#[$fdoc:meta])* $field:ident: $spec:path),* $(,)? }) => {
        $(#[$doc])*
        #[derive(Clone, Debug)]
        pub struct $name {
            $($(#[$fdoc])* pub $field: f64,)*
        }

        impl FromArgMatches for $name {
            fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
                Ok(Self { $($field: value(m, &$spec)?,)* })
            }
            fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
                *self = Self::from_arg_matches(m)?;
                Ok(())
            }
        }

        impl Args for $name {
            fn augment_args(cmd: Command) -> Command {
                augment(cmd, $heading, &[$(&$spec),*])
            }
            fn augment_args_for_update(cmd: Command) -> Command {
                Self::augment_args(cmd)
            }
        }
    };
}

/// Every parameter of the ring ([`RingParams::SPECS`]): `--E`, `--rho`, `--R`, `--thickness`,
/// `--width`, `--nu`, `--kR`, `--kTheta`, `--pressure`, `--Omega`, `--load`, `--nodes`.
#[derive(Clone, Debug)]
pub struct RingArgs {
    pub params: RingParams,
}

impl FromArgMatches for RingArgs {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut values = [0.0; 12];
        for (v, s) in values.iter_mut().zip(RingParams::SPECS) {
            *v = value(m, s)?;
        }
        Ok(Self { params: RingParams::from_values(values) })
    }
    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

const DAMPING_HEADING: &str = "Damping";

/// The help heading of the model's flags.
pub const MODEL_HEADING: &str = "Model (the FMU's parameter names; defaults: the paper's load case at 128 nodes)";

impl Args for RingArgs {
    fn augment_args(cmd: Command) -> Command {
        augment(cmd, MODEL_HEADING, &RingParams::SPECS)
    }
    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

spec_group!(
    /// Rayleigh damping D = alphaM M + betaK K; the defaults are the FMU's light damping.
    RayleighArgs, DAMPING_HEADING, {
        alpha_m: spec::ALPHA_M,
        beta_k: spec::BETA_K,
    }
);

impl RayleighArgs {
    pub fn rayleigh(&self) -> ringtire::dynamics::Rayleigh {
        ringtire::dynamics::Rayleigh { alpha_m: self.alpha_m, beta_k: self.beta_k }
    }
}

spec_group!(
    /// The road contact spring and damper at the base node (the FMU's `contact` = 2).
    ContactArgs, "Road contact (the FMU's contact = 2)", {
        stiffness: spec::K_CONTACT,
        damping: spec::C_CONTACT,
    }
);

impl ContactArgs {
    pub fn contact(&self) -> ringtire::dynamics::Contact {
        ringtire::dynamics::Contact { stiffness: self.stiffness, damping: self.damping }
    }
}

spec_group!(
    /// The road speed Omega R of a command that has no ring: the ring's `--Omega` and `--R`.
    RoadSpeedArgs, "Road speed Omega R (the ring's parameters)", {
        omega: spec::OMEGA,
        radius: spec::R,
    }
);

/// The discretisation scheme: `staggered` or `collocated`.
fn scheme_parser() -> impl TypedValueParser<Value = Scheme> {
    PossibleValuesParser::new(["staggered", "collocated"])
        .map(|s| if s == "collocated" { Scheme::Collocated } else { Scheme::Staggered })
}

/// The base condition of the modes: `free` or `fixed`.
pub fn base_parser() -> impl TypedValueParser<Value = Base> {
    PossibleValuesParser::new(["free", "fixed"]).map(|s| if s == "fixed" { Base::Fixed } else { Base::Free })
}

/// The ring and its discretisation.
#[derive(Args, Debug, Clone)]
pub struct ModelArgs {
    #[command(flatten)]
    pub ring: RingArgs,
    /// Discretisation scheme: staggered (converges, balances exactly) or collocated (the paper's,
    /// locks); the FMU's `scheme` 1 and 2.
    #[arg(long, default_value = "staggered", value_parser = scheme_parser(), help_heading = MODEL_HEADING)]
    pub scheme: Scheme,
    /// Geometrically linear stationary state (one linear solve about the undeformed ring; the
    /// FMU's `nonlinear` = false).
    #[arg(long, help_heading = MODEL_HEADING)]
    pub linear: bool,
}

impl ModelArgs {
    pub fn newton(&self) -> NewtonOptions {
        NewtonOptions { linear: self.linear, ..Default::default() }
    }

    /// The parameters, validated.
    pub fn checked_params(&self) -> Result<RingParams, String> {
        let p = self.ring.params;
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }

    /// The ring and its stationary state.
    pub fn solve(&self) -> Result<(Ring, StationaryState), String> {
        let ring = Ring::new(self.ring.params, self.scheme).map_err(|e| e.to_string())?;
        let state = ring.stationary(&self.newton()).map_err(|e| e.to_string())?;
        Ok((ring, state))
    }
}

/// Damping of a frequency response: Rayleigh (the FMU's by default) and a structural loss
/// factor.
#[derive(Args, Debug, Clone)]
pub struct DampingArgs {
    #[command(flatten)]
    pub rayleigh: RayleighArgs,
    /// Structural loss factor eta (K -> K (1 + i eta)), on top of the Rayleigh damping.
    #[arg(long, value_name = "ETA", default_value_t = 0.0, allow_negative_numbers = true, help_heading = DAMPING_HEADING)]
    pub loss_factor: f64,
}

impl DampingArgs {
    /// The damping, validated.
    pub fn damping(&self) -> Result<Damping, String> {
        let d = Damping { loss_factor: self.loss_factor, alpha_m: self.rayleigh.alpha_m, beta_k: self.rayleigh.beta_k };
        d.validate().map_err(|e| e.to_string())?;
        Ok(d)
    }
}

/// A frequency grid.
#[derive(Args, Debug, Clone)]
pub struct FreqArgs {
    /// First frequency, Hz.
    #[arg(long, value_name = "Hz", default_value_t = 0.0, allow_negative_numbers = true)]
    pub f_min: f64,
    /// Last frequency, Hz.
    #[arg(long, value_name = "Hz", default_value_t = 400.0, allow_negative_numbers = true)]
    pub f_max: f64,
    /// Frequency step, Hz.
    #[arg(long, value_name = "Hz", default_value_t = 1.0, allow_negative_numbers = true)]
    pub df: f64,
}

impl FreqArgs {
    pub fn frequencies(&self) -> Result<Vec<f64>, String> {
        let (a, b, d) = (self.f_min, self.f_max, self.df);
        if !(a.is_finite() && a >= 0.0) {
            return Err(format!("--f-min = {a} Hz must be >= 0"));
        }
        if !(b.is_finite() && b >= a) {
            return Err(format!("--f-max = {b} Hz must be >= --f-min = {a} Hz"));
        }
        if !(d.is_finite() && d > 0.0) {
            return Err(format!("--df = {d} Hz must be > 0"));
        }
        let count = ((b - a) / d + 1e-9).floor() as usize + 1;
        if count > 1_000_000 {
            return Err(format!("{count} frequencies requested (at most 1000000)"));
        }
        Ok((0..count).map(|k| a + k as f64 * d).collect())
    }
}

/// The rotation speeds of a sweep: an equally spaced grid, or a list.
#[derive(Args, Debug, Clone)]
pub struct SpeedArgs {
    /// Lowest rotation speed of the grid, rad/s.
    #[arg(long, value_name = "rad/s", default_value_t = 0.0, allow_negative_numbers = true)]
    pub speed_min: f64,
    /// Highest rotation speed of the grid, rad/s.
    #[arg(long, value_name = "rad/s", default_value_t = 200.0, allow_negative_numbers = true)]
    pub speed_max: f64,
    /// Number of equally spaced speeds from --speed-min to --speed-max.
    #[arg(long, value_name = "COUNT", default_value_t = 41)]
    pub speed_count: usize,
    /// The rotation speeds instead of the grid, rad/s, comma-separated and increasing.
    #[arg(
        long,
        value_name = "rad/s,...",
        value_delimiter = ',',
        allow_hyphen_values = true,
        conflicts_with_all = ["speed_min", "speed_max", "speed_count"]
    )]
    pub speeds: Vec<f64>,
}

impl SpeedArgs {
    pub fn speeds(&self) -> Result<Vec<f64>, String> {
        if !self.speeds.is_empty() {
            let s = &self.speeds;
            if let Some(x) = s.iter().find(|x| !x.is_finite()) {
                return Err(format!("--speeds: {x} rad/s is not a finite speed"));
            }
            if !(2..=10_000).contains(&s.len()) || s.windows(2).any(|w| w[1] <= w[0]) {
                return Err(format!("--speeds: {} speeds given; 2 to 10000 increasing speeds expected", s.len()));
            }
            return Ok(s.clone());
        }
        let (a, b, n) = (self.speed_min, self.speed_max, self.speed_count);
        if !(a.is_finite() && a >= 0.0) {
            return Err(format!("--speed-min = {a} rad/s must be >= 0"));
        }
        if !(b.is_finite() && b > a) {
            return Err(format!("--speed-max = {b} rad/s must be > --speed-min = {a} rad/s"));
        }
        if !(2..=10_000).contains(&n) {
            return Err(format!("--speed-count = {n} must be in [2, 10000]"));
        }
        ringtire::analysis::grid(a, b, n).map_err(|e| e.to_string())
    }
}

const ROAD_HEADING: &str = "Road";
const TIME_HEADING: &str = "Time";
const CAR_HEADING: &str = "Quarter car (the QuarterCar FMU's parameters and defaults)";

/// A road profile.
#[derive(Args, Debug, Clone)]
pub struct RoadArgs {
    /// The road: flat, bump (1 - cos bump) or random (ISO 8608).
    #[arg(long, help_heading = ROAD_HEADING, default_value = "bump", value_parser = PossibleValuesParser::new(["flat", "bump", "random"]))]
    pub road: String,
    /// Bump height, m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.01, allow_negative_numbers = true)]
    pub bump_height: f64,
    /// Bump length, m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.2)]
    pub bump_length: f64,
    /// Distance from the start to the bump, m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 1.0)]
    pub bump_start: f64,
    /// ISO 8608 roughness class of the random road, A (smoothest) to H.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "CLASS", default_value = "B", value_parser = PossibleValuesParser::new(["A", "B", "C", "D", "E", "F", "G", "H"]))]
    pub road_class: String,
    /// Seed of the random road.
    #[arg(long, help_heading = ROAD_HEADING, default_value_t = 1)]
    pub seed: u64,
    /// Fade-in length of the random road, m.
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 2.0)]
    pub fade: f64,
}

impl RoadArgs {
    pub fn profile(&self) -> Result<RoadProfile, String> {
        let p = match self.road.as_str() {
            "flat" => RoadProfile::Flat,
            "bump" => RoadProfile::Bump { height: self.bump_height, length: self.bump_length, start: self.bump_start },
            _ => {
                let class = self.road_class.chars().next().unwrap_or('B');
                RoadProfile::Random(RandomRoad::new(class, self.seed, self.fade).map_err(|e| e.to_string())?)
            }
        };
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }

    /// The road in words, for a summary: "a 0.01 m high, 0.2 m long bump 1 m from the start".
    pub fn describe(&self) -> String {
        use crate::output::human;
        match self.road.as_str() {
            "flat" => "a flat road".to_string(),
            "bump" => format!(
                "a {} m high, {} m long bump {} m from the start",
                human(self.bump_height, 12),
                human(self.bump_length, 12),
                human(self.bump_start, 12)
            ),
            _ => format!("a random road (ISO 8608 class {}, seed {})", self.road_class, self.seed),
        }
    }
}

/// Duration and step of a time-domain run.
#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// Simulated time, s.
    #[arg(long, help_heading = TIME_HEADING, value_name = "s", default_value_t = 0.5, allow_negative_numbers = true)]
    pub duration: f64,
    /// Time step, s.
    #[arg(long, help_heading = TIME_HEADING, value_name = "s", visible_alias = "time-step", default_value = "1e-4", allow_negative_numbers = true)]
    pub dt: f64,
}

impl RunArgs {
    /// The number of steps, after checking duration and step.
    pub fn steps(&self) -> Result<usize, String> {
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(format!("--duration = {} s must be > 0", self.duration));
        }
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= self.duration) {
            return Err(format!("--dt = {} s must be in (0, duration]", self.dt));
        }
        let steps = (self.duration / self.dt).round();
        if steps > 1e8 {
            return Err(format!("{steps:e} steps requested (at most 1e8)"));
        }
        Ok(steps as usize)
    }
}

/// The quarter car (the QuarterCar FMU's parameters and defaults).
#[derive(Args, Debug, Clone)]
pub struct CarArgs {
    /// Sprung mass, kg.
    #[arg(long, help_heading = CAR_HEADING, value_name = "kg", default_value_t = QuarterCarParams::default().ms)]
    pub ms: f64,
    /// Unsprung mass (without the tyre ring), kg.
    #[arg(long, help_heading = CAR_HEADING, value_name = "kg", default_value_t = QuarterCarParams::default().mu)]
    pub mu: f64,
    /// Suspension stiffness, N/m.
    #[arg(long, help_heading = CAR_HEADING, value_name = "N/m", default_value_t = QuarterCarParams::default().ks)]
    pub ks: f64,
    /// Suspension damping, N.s/m.
    #[arg(long, help_heading = CAR_HEADING, value_name = "N.s/m", default_value_t = QuarterCarParams::default().cs)]
    pub cs: f64,
    /// Gravity, m/s2 (the QuarterCar FMU's `g`).
    #[arg(long, help_heading = CAR_HEADING, value_name = "m/s2", visible_alias = "g", default_value_t = QuarterCarParams::default().g)]
    pub gravity: f64,
}

impl CarArgs {
    pub fn params(&self) -> QuarterCarParams {
        QuarterCarParams { ms: self.ms, mu: self.mu, ks: self.ks, cs: self.cs, g: self.gravity }
    }
}

spec_group!(
    /// The footprint contact: the tread layer between the ring and the road (`ringtire
    /// footprint`, `ringtire cleat`).
    FootprintArgs, "Footprint contact (the tread layer between the ring and the road)", {
        stiffness: spec::K_FOOTPRINT,
        damping: spec::C_FOOTPRINT,
        points: spec::CONTACT_POINTS,
    }
);

impl FootprintArgs {
    /// The contact, validated.
    pub fn footprint(&self) -> Result<ringtire::contact::Footprint, String> {
        let f = ringtire::contact::Footprint {
            stiffness: self.stiffness,
            damping: self.damping,
            points: self.points as usize,
        };
        f.validate().map_err(|e| e.to_string())?;
        Ok(f)
    }
}

/// A rectangular cleat across the road (its two top corners optionally rounded).
#[derive(Args, Debug, Clone)]
pub struct CleatArgs {
    /// Cleat height, m (> 0, below the ring's radius R).
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.01, allow_negative_numbers = true)]
    pub cleat_height: f64,
    /// Cleat length along the road, m (> 0).
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.02, allow_negative_numbers = true)]
    pub cleat_length: f64,
    /// Radius of the arcs rounding the cleat's two top corners, m (0: sharp; at most half the
    /// length and at most the height).
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", default_value_t = 0.0, allow_negative_numbers = true)]
    pub edge_radius: f64,
    /// Road coordinate of the cleat's front face, m (the wheel centre starts at s = 0 and rolls
    /// towards +s) [default: `cleat`: 0.3; `footprint`: the cleat centred under the wheel].
    #[arg(long, help_heading = ROAD_HEADING, value_name = "m", allow_negative_numbers = true)]
    pub cleat_start: Option<f64>,
}

impl CleatArgs {
    /// The cleat, validated for a ring of radius `radius` (its height must stay below it); its
    /// front face at --cleat-start or `default_start`.
    pub fn cleat(&self, default_start: f64, radius: f64) -> Result<Cleat, String> {
        let h = self.cleat_height;
        if h.is_finite() && h >= radius {
            return Err(format!(
                "--cleat-height = {h} m is outside the allowed range (0, {radius}) m (below the ring's radius R = {radius} m)"
            ));
        }
        let c = Cleat {
            height: h,
            length: self.cleat_length,
            edge_radius: self.edge_radius,
            start: self.cleat_start.unwrap_or(default_start),
        };
        c.validate().map_err(|e| e.to_string())?;
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_alias_belongs_to_a_parameter_of_the_table() {
        let damping_and_contact = [
            &spec::ALPHA_M,
            &spec::BETA_K,
            &spec::K_CONTACT,
            &spec::C_CONTACT,
            &spec::K_FOOTPRINT,
            &spec::C_FOOTPRINT,
            &spec::CONTACT_POINTS,
        ];
        let names: Vec<&str> = RingParams::SPECS.iter().chain(&damping_and_contact).map(|s| s.name).collect();
        for (name, _) in ALIASES {
            assert!(names.contains(name), "alias of unknown parameter {name}");
        }
    }
}
