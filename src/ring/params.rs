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

impl RingParams {
    /// Table 2 of the paper, unloaded, unpressurised, not rotating, N = 128.
    pub fn table2() -> Self {
        Self {
            E: 2.6611e9,
            rho: 1160.7,
            R: 0.285,
            e: 0.01,
            b: 0.085,
            nu: 0.3,
            kR: 4.35e6,
            ktheta: 3.19e5,
            p: 0.0,
            F: 0.0,
            Omega: 0.0,
            nodes: 128,
        }
    }

    /// The paper's load case: Table 2 with p = 2.5 bar, Omega = 100 rad/s and 250 kg
    /// (2452.5 N), at N = 128.
    pub fn paper_load_case() -> Self {
        Self { p: 2.5e5, F: 250.0 * G_STANDARD, Omega: 100.0, ..Self::table2() }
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

    /// Checks every parameter against its allowed range.
    pub fn validate(&self) -> Result<(), ParamError> {
        check("E", self.E, Range::closed(1e5, 1e12), "Pa")?;
        check("rho", self.rho, Range::closed(1.0, 1e5), "kg/m3")?;
        check("R", self.R, Range::closed(0.01, 10.0), "m")?;
        check("thickness", self.e, Range::left_open(0.0, 0.5 * self.R), "m (0 < e <= R/2)")?;
        check("width", self.b, Range::left_open(0.0, 10.0), "m")?;
        check("nu", self.nu, Range::closed(-0.99, 0.5), "")?;
        if self.kR == 0.0 && self.ktheta == 0.0 {
            // Say why rather than only that kR is out of range: nothing would hold the ring.
            return Err(ParamError {
                name: "kR",
                value: 0.0,
                allowed: "(0, 1e12] N/m2: with kR = kTheta = 0 no sidewall spring holds the ring, a free-floating \
                          ring whose stiffness matrix is singular (rigid-body motion)"
                    .into(),
            });
        }
        check("kR", self.kR, Range::left_open(0.0, 1e12), "N/m2")?;
        check("kTheta", self.ktheta, Range::left_open(0.0, 1e12), "N/m2")?;
        check("pressure", self.p, Range::closed(0.0, 1e7), "Pa")?;
        check("load", self.F, Range::closed(0.0, 1e8), "N")?;
        check("Omega", self.Omega, Range::closed(-1e4, 1e4), "rad/s")?;
        if !(8..=65536).contains(&self.nodes) {
            return Err(ParamError { name: "nodes", value: self.nodes as f64, allowed: "[8, 65536] (integer)".into() });
        }
        Ok(())
    }
}

impl Default for RingParams {
    fn default() -> Self {
        Self::paper_load_case()
    }
}

/// An interval for parameter validation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Range {
    lo: f64,
    hi: f64,
    lo_open: bool,
}

impl Range {
    pub(crate) fn closed(lo: f64, hi: f64) -> Self {
        Self { lo, hi, lo_open: false }
    }
    pub(crate) fn left_open(lo: f64, hi: f64) -> Self {
        Self { lo, hi, lo_open: true }
    }
    fn contains(&self, x: f64) -> bool {
        x.is_finite() && (if self.lo_open { x > self.lo } else { x >= self.lo }) && x <= self.hi
    }
    fn describe(&self, unit: &str) -> String {
        let open = if self.lo_open { "(" } else { "[" };
        let s = format!("{open}{}, {}]", fmt_num(self.lo), fmt_num(self.hi));
        if unit.is_empty() { s } else { format!("{s} {unit}") }
    }
}

fn fmt_num(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e4 || x.abs() < 1e-3) { format!("{x:e}") } else { format!("{x}") }
}

/// Checks one value against a range; the error names the parameter, the value and the range.
pub(crate) fn check(name: &'static str, value: f64, range: Range, unit: &str) -> Result<(), ParamError> {
    if range.contains(value) { Ok(()) } else { Err(ParamError { name, value, allowed: range.describe(unit) }) }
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
    }
}
