//! Model parameters in SI units, with the paper's Table 2 and load case as defaults.
#![allow(non_snake_case)]

use crate::error::ParamError;

/// Physical parameters of the ring, its load case and its discretisation.
///
/// All quantities are SI. `kR` and `ktheta` are sidewall stiffnesses per unit length of ring
/// (N/m per m = N/m^2 = Pa); the inflation pressure acts per unit length as `p * b`; the vehicle
/// load `F` acts radially inward at the base node as the force per unit length `F / (R * dtheta)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RingParams {
    /// Young modulus E, Pa.
    pub E: f64,
    /// Density rho, kg/m^3.
    pub rho: f64,
    /// Ring radius R (neutral fibre), m.
    pub R: f64,
    /// Thickness of the tread beam e, m.
    pub e: f64,
    /// Width of the tread beam b, m.
    pub b: f64,
    /// Poisson coefficient nu (enters through G = E / (2 (1 + nu))).
    pub nu: f64,
    /// Radial sidewall stiffness kR, N/m^2.
    pub kR: f64,
    /// Tangential sidewall stiffness ktheta, N/m^2.
    pub ktheta: f64,
    /// Inflation pressure p, Pa.
    pub p: f64,
    /// Vehicle load F, N (pushes the base node towards the wheel centre).
    pub F: f64,
    /// Rotation speed Omega, rad/s (positive: the material flows from the base towards the rear).
    pub Omega: f64,
    /// Number of nodes N on the circumference (node 0 is the base).
    pub nodes: usize,
}

/// Standard gravity used to express the paper's 250 kg load in newtons.
pub const G_STANDARD: f64 = 9.81;

/// The facts of one parameter, written once: the FMU's variable table, the validation, the
/// defaults and the command line's flags and help all read them.
///
/// Plain data: the physics knows nothing of FMI, the FMU maps a spec onto its variable (value
/// reference and declared type are the FMU's), the command line onto its flag `--name`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// The name the FMU variable, the command-line flag and the error messages use.
    pub name: &'static str,
    /// One line on what it is, with any condition the range cannot say (e.g. `<= R/2`).
    pub description: &'static str,
    /// The SI unit as the FMU's unit definitions spell it ("" when dimensionless, the FMU's "1").
    pub unit: &'static str,
    /// The default: Table 2 of the paper and its load case at N = 128, or the FMU's setting.
    pub default: f64,
    /// Lower bound of the allowed range.
    pub min: f64,
    /// Upper bound of the allowed range (included).
    pub max: f64,
    /// `min` itself is refused: the range is (min, max], the value must be > min. FMI 2 cannot
    /// declare an open bound, so the description says it.
    pub min_exclusive: bool,
    /// Whole numbers only.
    pub integer: bool,
}

impl ParamSpec {
    /// A real parameter in [min, max].
    pub const fn real(
        name: &'static str,
        description: &'static str,
        unit: &'static str,
        default: f64,
        min: f64,
        max: f64,
    ) -> Self {
        Self { name, description, unit, default, min, max, min_exclusive: false, integer: false }
    }

    /// The same with `min` refused: (min, max].
    pub const fn above_min(self) -> Self {
        Self { min_exclusive: true, ..self }
    }

    /// Whether `x` is allowed (finite, in the range, whole if `integer`).
    pub fn contains(&self, x: f64) -> bool {
        let above = if self.min_exclusive { x > self.min } else { x >= self.min };
        x.is_finite() && above && x <= self.max && (!self.integer || x.fract() == 0.0)
    }

    /// The allowed range with its unit, as the error messages and the command line's help write
    /// it: `[0, 1e7] Pa`, `(0, 1e12] N/m2`, `[8, 65536] (integer)`.
    pub fn allowed(&self) -> String {
        if self.integer {
            let open = if self.min_exclusive { "(" } else { "[" };
            return format!("{open}{}, {}] (integer)", self.min, self.max);
        }
        describe_range(self.min, self.max, self.min_exclusive, self.unit)
    }

    /// Checks one value; the error names the parameter, the value and the allowed range.
    pub fn check(&self, x: f64) -> Result<(), ParamError> {
        if self.contains(x) { Ok(()) } else { Err(ParamError { name: self.name, value: x, allowed: self.allowed() }) }
    }
}

/// `[lo, hi] unit` or `(lo, hi] unit`.
fn describe_range(lo: f64, hi: f64, lo_open: bool, unit: &str) -> String {
    let open = if lo_open { "(" } else { "[" };
    let s = format!("{open}{}, {}]", fmt_num(lo), fmt_num(hi));
    if unit.is_empty() { s } else { format!("{s} {unit}") }
}

/// A number as the messages write it: 2.6611e9, 1e12, 0.285, 1e-4.
pub fn fmt_num(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e4 || x.abs() < 1e-3) { format!("{x:e}") } else { format!("{x}") }
}

/// The parameters' facts, one `const` each; [`RingParams::SPECS`] lists the ring's in order.
pub mod spec {
    use super::{G_STANDARD, ParamSpec};

    // The tread ring: Table 2 of the paper.
    pub const E: ParamSpec = ParamSpec::real("E", "Young modulus of the tread ring", "Pa", 2.6611e9, 1e5, 1e12);
    pub const RHO: ParamSpec = ParamSpec::real("rho", "Density of the tread ring", "kg/m3", 1160.7, 1.0, 1e5);
    pub const R: ParamSpec = ParamSpec::real("R", "Radius of the ring's neutral fibre", "m", 0.285, 0.01, 10.0);
    /// The upper bound is R/2 of the largest R; [`RingParams::validate`] checks e <= R/2.
    pub const THICKNESS: ParamSpec =
        ParamSpec::real("thickness", "Thickness e of the tread beam; must be > 0 and <= R/2", "m", 0.01, 0.0, 5.0)
            .above_min();
    pub const WIDTH: ParamSpec =
        ParamSpec::real("width", "Width b of the tread beam; must be > 0", "m", 0.085, 0.0, 10.0).above_min();
    pub const NU: ParamSpec =
        ParamSpec::real("nu", "Poisson coefficient (shear modulus G = E / (2 (1 + nu)))", "", 0.3, -0.99, 0.5);
    pub const K_R: ParamSpec = ParamSpec::real(
        "kR",
        "Radial sidewall stiffness per unit length of ring; must be > 0",
        "N/m2",
        4.35e6,
        0.0,
        1e12,
    )
    .above_min();
    pub const K_THETA: ParamSpec = ParamSpec::real(
        "kTheta",
        "Tangential sidewall stiffness per unit length of ring; must be > 0",
        "N/m2",
        3.19e5,
        0.0,
        1e12,
    )
    .above_min();
    // The paper's load case: 2.5 bar, 100 rad/s, 250 kg.
    pub const PRESSURE: ParamSpec =
        ParamSpec::real("pressure", "Inflation pressure (follower load p * width)", "Pa", 2.5e5, 0.0, 1e7);
    pub const OMEGA: ParamSpec = ParamSpec::real(
        "Omega",
        "Rotation speed; positive rolls forward (+x), road speed Omega * R",
        "rad/s",
        100.0,
        -1e4,
        1e4,
    );
    /// 250 kg at standard gravity: 2452.5 N.
    pub const LOAD: ParamSpec = ParamSpec::real(
        "load",
        "Vehicle load: stationary vertical force at the base (the paper's 250 kg)",
        "N",
        250.0 * G_STANDARD,
        0.0,
        1e8,
    );
    pub const NODES: ParamSpec = ParamSpec {
        integer: true,
        ..ParamSpec::real("nodes", "Number of nodes on the circumference", "", 128.0, 8.0, 65536.0)
    };

    // The linearised ring's damping and road contact (`dynamics::Rayleigh`, `dynamics::Contact`):
    // the FMU's settings, which the command line shares.
    pub const ALPHA_M: ParamSpec = ParamSpec::real(
        "alphaM",
        "Rayleigh damping, mass-proportional coefficient (0 with betaK = 0: the paper's undamped model)",
        "1/s",
        10.0,
        0.0,
        1e6,
    );
    pub const BETA_K: ParamSpec = ParamSpec::real(
        "betaK",
        "Rayleigh damping, stiffness-proportional coefficient (damps the sidewalls too)",
        "s",
        2e-5,
        0.0,
        1.0,
    );
    pub const K_CONTACT: ParamSpec = ParamSpec::real(
        "kContact",
        "Road contact stiffness between the base node and the road (contact = 2); must be > 0",
        "N/m",
        2e6,
        0.0,
        1e12,
    )
    .above_min();
    pub const C_CONTACT: ParamSpec =
        ParamSpec::real("cContact", "Road contact damping (contact = 2)", "N.s/m", 50.0, 0.0, 1e9);

    // The footprint contact (`contact::Footprint`): a tread layer between the ring and the road.
    /// 5e7 N/m^2: a tread rubber layer of modulus about 3 MPa over the layer's depth e/2 = 5 mm
    /// and the width b = 0.085 m (kc = E_tread b / depth = 5.1e7); the load case then presses it
    /// by about 0.5 mm while the ring deflects by 4.6 mm, so the footprint's length is set by the
    /// ring.
    pub const K_FOOTPRINT: ParamSpec = ParamSpec::real(
        "kFootprint",
        "Footprint contact: normal stiffness of the tread layer (e/2 thick) per unit length of ring at first touch; must be > 0",
        "N/m2",
        5e7,
        0.0,
        1e12,
    )
    .above_min();
    /// 1000 N s/m^2: a loss factor cc omega / kc of about 0.14 at the tread layer's own frequency
    /// sqrt(kc / (rho A)) / (2 pi) = 1.1 kHz, the order of tread rubber's at that frequency.
    pub const C_FOOTPRINT: ParamSpec = ParamSpec::real(
        "cFootprint",
        "Footprint contact: normal damping of the tread layer per unit length of ring (never pulls)",
        "N.s/m2",
        1000.0,
        0.0,
        1e9,
    );
    /// The road speed of the footprint contact is Omega times this radius (0: the free radius R,
    /// the ALE frame's own speed); frictionless, the choice changes only where the road is.
    pub const ROLLING_RADIUS: ParamSpec = ParamSpec::real(
        "rollingRadius",
        "Footprint contact: the road passes under the wheel centre at Omega rollingRadius (0: the free radius R)",
        "m",
        0.0,
        0.0,
        10.0,
    );
    pub const CONTACT_POINTS: ParamSpec = ParamSpec {
        integer: true,
        ..ParamSpec::real(
            "contactPoints",
            "Footprint contact: contact points per element (between two nodes)",
            "",
            4.0,
            1.0,
            64.0,
        )
    };
}

impl RingParams {
    /// The facts of every field, in the order of [`RingParams::values`].
    pub const SPECS: [&'static ParamSpec; 12] = [
        &spec::E,
        &spec::RHO,
        &spec::R,
        &spec::THICKNESS,
        &spec::WIDTH,
        &spec::NU,
        &spec::K_R,
        &spec::K_THETA,
        &spec::PRESSURE,
        &spec::OMEGA,
        &spec::LOAD,
        &spec::NODES,
    ];

    /// The fields in the order of [`RingParams::SPECS`] (`nodes` as a number).
    pub fn values(&self) -> [f64; 12] {
        [
            self.E,
            self.rho,
            self.R,
            self.e,
            self.b,
            self.nu,
            self.kR,
            self.ktheta,
            self.p,
            self.Omega,
            self.F,
            self.nodes as f64,
        ]
    }

    /// The parameters from values in the order of [`RingParams::SPECS`] (`nodes` is truncated
    /// to a whole number; [`RingParams::validate`] refuses what is out of range).
    pub fn from_values(values: [f64; 12]) -> Self {
        let [E, rho, R, e, b, nu, kR, ktheta, p, Omega, F, nodes] = values;
        // A saturating cast: NaN gives 0, which validation refuses as any out-of-range count.
        Self { E, rho, R, e, b, nu, kR, ktheta, p, F, Omega, nodes: nodes as usize }
    }

    /// The paper's load case: Table 2 with p = 2.5 bar, Omega = 100 rad/s and 250 kg, at
    /// N = 128; every field the default of its [`ParamSpec`].
    pub fn paper_load_case() -> Self {
        Self::from_values(Self::SPECS.map(|s| s.default))
    }

    /// Table 2 of the paper, unloaded, unpressurised, not rotating, N = 128.
    pub fn table2() -> Self {
        Self { p: 0.0, F: 0.0, Omega: 0.0, ..Self::paper_load_case() }
    }

    /// The same parameters with another node count.
    pub fn with_nodes(self, nodes: usize) -> Self {
        Self { nodes, ..self }
    }

    /// Shear modulus G = E / (2 (1 + nu)), Pa.
    pub fn G(&self) -> f64 {
        self.E / (2.0 * (1.0 + self.nu))
    }

    /// Cross-section area A = e b, m^2.
    pub fn A(&self) -> f64 {
        self.e * self.b
    }

    /// Second moment of area I = b e^3 / 12, m^4.
    pub fn I(&self) -> f64 {
        self.b * self.e.powi(3) / 12.0
    }

    /// Angular node spacing dtheta = 2 pi / N, rad.
    pub fn dtheta(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.nodes as f64
    }

    /// Checks every parameter against its allowed range ([`RingParams::SPECS`], in that order),
    /// and the conditions between them: 0 < e <= R/2, kR and kTheta not both zero.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (s, x) in Self::SPECS.iter().zip(self.values()) {
            if s.name == spec::THICKNESS.name {
                // R is checked before: the bound is the actual R/2.
                if !(x.is_finite() && x > 0.0 && x <= 0.5 * self.R) {
                    let allowed = describe_range(0.0, 0.5 * self.R, true, "m (0 < e <= R/2)");
                    return Err(ParamError { name: s.name, value: x, allowed });
                }
            } else if s.name == spec::K_R.name && self.kR == 0.0 && self.ktheta == 0.0 {
                // Say why rather than only that kR is out of range: nothing would hold the ring.
                return Err(ParamError {
                    name: s.name,
                    value: 0.0,
                    allowed: format!(
                        "{}: with kR = kTheta = 0 no sidewall spring holds the ring, a free-floating \
                         ring whose stiffness matrix is singular (rigid-body motion)",
                        s.allowed()
                    ),
                });
            }
            s.check(x)?;
        }
        Ok(())
    }
}

impl Default for RingParams {
    fn default() -> Self {
        Self::paper_load_case()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_table2() {
        let p = RingParams::default();
        p.validate().unwrap();
        assert_eq!(p.F, 2452.5);
        assert_eq!(p.p, 2.5e5);
        assert!((p.G() - 2.6611e9 / 2.6).abs() < 1e-3);
        assert!((p.A() - 8.5e-4).abs() < 1e-18);
        assert!((p.I() - 0.085e-6 / 12.0).abs() < 1e-23);
    }

    #[test]
    fn bad_values_name_the_parameter_and_range() {
        let e = RingParams { p: -1.0, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.name, "pressure");
        assert_eq!(e.value, -1.0);
        assert_eq!(e.to_string(), "parameter `pressure` = -1 is outside the allowed range [0, 1e7] Pa");
        let e = RingParams { E: f64::NAN, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.name, "E");
        let e = RingParams { e: 0.2, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.name, "thickness");
        assert!(e.allowed.contains("0.1425"), "{}", e.allowed);
        let e = RingParams { nodes: 4, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.name, "nodes");
        let e = RingParams { kR: 0.0, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.name, "kR");
        let e = RingParams { kR: 0.0, ktheta: 0.0, ..Default::default() }.validate().unwrap_err();
        assert!(e.to_string().contains("(0, 1e12] N/m2: with kR = kTheta = 0 no sidewall spring"), "{e}");
    }

    #[test]
    fn the_defaults_are_table2_and_the_load_case() {
        let p = RingParams::paper_load_case();
        assert_eq!([p.E, p.rho, p.R, p.e, p.b, p.nu], [2.6611e9, 1160.7, 0.285, 0.01, 0.085, 0.3]);
        assert_eq!([p.kR, p.ktheta, p.p, p.Omega, p.F], [4.35e6, 3.19e5, 2.5e5, 100.0, 250.0 * 9.81]);
        assert_eq!(p.nodes, 128);
        let t = RingParams::table2();
        assert_eq!((t.p, t.F, t.Omega), (0.0, 0.0, 0.0));
        assert_eq!(RingParams { p: p.p, F: p.F, Omega: p.Omega, ..t }, p);
    }

    /// Each spec's value is its field: changing value k beyond its spec's bounds makes the
    /// validation name spec k; the bounds themselves are allowed unless open.
    #[test]
    fn each_spec_checks_its_own_field_at_its_bounds() {
        let defaults = RingParams::default();
        assert_eq!(RingParams::from_values(defaults.values()), defaults);
        let names: Vec<&str> = RingParams::SPECS.iter().map(|s| s.name).collect();
        assert_eq!(
            names,
            ["E", "rho", "R", "thickness", "width", "nu", "kR", "kTheta", "pressure", "Omega", "load", "nodes"]
        );
        // The largest R, so that its R/2 is the table's maximum thickness, and a thickness that
        // the smallest R allows.
        let base = RingParams { R: spec::R.max, e: 0.004, ..defaults };
        for (k, s) in RingParams::SPECS.iter().enumerate() {
            let with = |x: f64| {
                let mut v = base.values();
                v[k] = x;
                RingParams::from_values(v)
            };
            assert_eq!(with(s.default).values()[k], s.default, "{}", s.name);
            with(s.max).validate().unwrap_or_else(|e| panic!("{} at its maximum: {e}", s.name));
            let step = if s.integer { 1.0 } else { 1e-9 * s.max.abs().max(1.0) };
            let above = s.max + step;
            let e = with(above).validate().unwrap_err();
            assert_eq!((e.name, e.value), (s.name, above), "{} above its maximum", s.name);
            let at_min = with(s.min).validate();
            if s.min_exclusive {
                assert_eq!(at_min.unwrap_err().name, s.name, "{} at its open minimum", s.name);
            } else {
                at_min.unwrap_or_else(|e| panic!("{} at its minimum: {e}", s.name));
                let below = s.min - if s.integer { 1.0 } else { 1e-9 * s.min.abs().max(1.0) };
                assert_eq!(with(below).validate().unwrap_err().name, s.name, "{} below its minimum", s.name);
            }
            if !s.integer {
                assert_eq!(with(f64::NAN).validate().unwrap_err().name, s.name, "{} NaN", s.name);
            }
        }
    }

    #[test]
    fn open_lower_bounds_are_the_ones_zero_is_refused_for() {
        let open: Vec<&str> = RingParams::SPECS.iter().filter(|s| s.min_exclusive).map(|s| s.name).collect();
        assert_eq!(open, ["thickness", "width", "kR", "kTheta"]);
        for s in RingParams::SPECS.iter().filter(|s| s.min_exclusive) {
            assert!(s.description.contains("must be > 0"), "{}: {}", s.name, s.description);
            assert!(s.allowed().starts_with("(0, "), "{}", s.allowed());
        }
        assert!(spec::K_CONTACT.min_exclusive && !spec::K_CONTACT.contains(0.0));
        assert!(spec::K_CONTACT.description.contains("must be > 0"));
        assert_eq!(spec::NODES.allowed(), "[8, 65536] (integer)");
        assert!(!spec::NODES.contains(8.5) && spec::NODES.contains(8.0));
    }
}
