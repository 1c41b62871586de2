//! A quarter car about its static equilibrium: the sprung mass (body) on the suspension spring
//! and damper, the unsprung mass (wheel and axle, without the tyre ring) below it, driven by the
//! vertical force of the tyre on the wheel centre.
//!
//! ms zs'' + cs (zs' - zu') + ks (zs - zu) = 0
//! mu zu'' + cs (zu' - zs') + ks (zu - zs) = hubFz - (ms + mu) g
//!
//! zs, zu are displacements from static equilibrium (up); at rest hubFz = (ms + mu) g.

use std::sync::Arc;

use crate::dynamics::{Inputs, IntegratorState, LinearSystem, Solve};
use crate::error::{Error, Result};

/// Quarter-car parameters (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuarterCarParams {
    /// Sprung mass ms, kg.
    pub ms: f64,
    /// Unsprung mass mu (wheel and axle, without the tyre ring), kg.
    pub mu: f64,
    /// Suspension stiffness ks, N/m.
    pub ks: f64,
    /// Suspension damping cs, N s/m.
    pub cs: f64,
    /// Gravity g, m/s^2.
    pub g: f64,
}

impl Default for QuarterCarParams {
    /// 210 kg + 40 kg = 250 kg, the paper's load; 16 kN/m, 1 kN s/m.
    fn default() -> Self {
        Self { ms: 210.0, mu: 40.0, ks: 16000.0, cs: 1000.0, g: crate::ring::params::G_STANDARD }
    }
}

impl QuarterCarParams {
    pub fn validate(&self) -> Result<()> {
        let checks = [
            ("ms", self.ms, 1e-3, 1e6, "kg"),
            ("mu", self.mu, 1e-3, 1e6, "kg"),
            ("ks", self.ks, 0.0, 1e9, "N/m"),
            ("cs", self.cs, 0.0, 1e8, "N s/m"),
            ("g", self.g, 0.0, 100.0, "m/s2"),
        ];
        for (name, v, lo, hi, unit) in checks {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(Error::Invalid(format!(
                    "parameter `{name}` = {v} is outside the allowed range [{lo}, {hi:e}] {unit}"
                )));
            }
        }
        Ok(())
    }

    /// The static force on the wheel centre, (ms + mu) g, N.
    pub fn static_hub_force(&self) -> f64 {
        (self.ms + self.mu) * self.g
    }
}

/// Outputs of the quarter car.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuarterCarOutputs {
    /// Wheel-centre displacement from static equilibrium (up), m.
    pub hub_z: f64,
    /// Body displacement from static equilibrium (up), m.
    pub body_z: f64,
    /// Body acceleration, m/s^2.
    pub body_acc: f64,
}

/// The quarter car as a [`LinearSystem`] (unknowns zs, zu).
#[derive(Clone, Debug)]
pub struct QuarterCar {
    pub params: QuarterCarParams,
    mass: [f64; 2],
}

impl QuarterCar {
    pub fn new(params: QuarterCarParams) -> Result<Self> {
        params.validate()?;
        Ok(Self { params, mass: [params.ms, params.mu] })
    }
}

/// A factorised 2x2 matrix.
struct Dense2([[f64; 2]; 2]);

impl Solve for Dense2 {
    fn solve_in_place(&self, x: &mut [f64]) -> Result<()> {
        let m = &self.0;
        let (a, b) = (m[0][0] * x[0] + m[0][1] * x[1], m[1][0] * x[0] + m[1][1] * x[1]);
        x[0] = a;
        x[1] = b;
        Ok(())
    }
}

impl LinearSystem for QuarterCar {
    type Outputs = QuarterCarOutputs;

    fn dim(&self) -> usize {
        2
    }

    fn mass(&self) -> &[f64] {
        &self.mass
    }

    fn damping_mul_add(&self, _mode: u8, s: f64, x: &[f64], y: &mut [f64]) {
        let f = s * self.params.cs * (x[0] - x[1]);
        y[0] += f;
        y[1] -= f;
    }

    fn stiffness_mul_add(&self, _mode: u8, s: f64, x: &[f64], y: &mut [f64]) {
        let f = s * self.params.ks * (x[0] - x[1]);
        y[0] += f;
        y[1] -= f;
    }

    fn forcing_add(&self, _mode: u8, s: f64, inputs: &Inputs, y: &mut [f64]) {
        y[1] += s * (inputs.hub_force_z - self.params.static_hub_force());
    }

    fn factorise(&self, _mode: u8, a: f64, b: f64, c: f64) -> Result<Arc<dyn Solve>> {
        let p = &self.params;
        let k = b * p.cs + c * p.ks;
        let m = [[a * p.ms + k, -k], [-k, a * p.mu + k]];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        if !(det.is_finite() && det.abs() > 0.0) {
            return Err(Error::Linalg("quarter-car effective matrix is singular".into()));
        }
        Ok(Arc::new(Dense2([[m[1][1] / det, -m[0][1] / det], [-m[1][0] / det, m[0][0] / det]])))
    }

    fn outputs(&self, st: &IntegratorState) -> QuarterCarOutputs {
        QuarterCarOutputs { hub_z: st.u[1], body_z: st.u[0], body_acc: st.a[0] }
    }
}
