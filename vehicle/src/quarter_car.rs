//! A quarter car about its static equilibrium: the sprung mass (body) on the suspension spring
//! and damper, the unsprung mass (wheel and axle, without the tyre ring) below it, driven by the
//! vertical force of the tyre on the wheel centre.
//!
//! ms zs'' + cs (zs' - zu') + ks (zs - zu) = 0
//! mu zu'' + cs (zu' - zs') + ks (zu - zs) = hubFz - (ms + mu) g
//!
//! zs, zu are displacements from static equilibrium (up); at rest hubFz = (ms + mu) g.

use std::sync::Arc;

use ringtire::dynamics::{IntegratorState, LinearSystem, Signals, Solve};
use ringtire::{Error, Result};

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

/// The quarter car's parameters, one `const` each (name, description, unit, default, range):
/// the FMU's variable table, the validation, the defaults and the command line read them.
pub mod spec {
    use ringtire::ParamSpec;
    use ringtire::ring::params::G_STANDARD;

    pub const MS: ParamSpec = ParamSpec::real("ms", "Sprung mass (body share of this corner)", "kg", 210.0, 1e-3, 1e6);
    pub const MU: ParamSpec =
        ParamSpec::real("mu", "Unsprung mass (wheel and axle, without the tyre ring)", "kg", 40.0, 1e-3, 1e6);
    pub const KS: ParamSpec = ParamSpec::real("ks", "Suspension stiffness", "N/m", 16000.0, 0.0, 1e9);
    pub const CS: ParamSpec = ParamSpec::real("cs", "Suspension damping", "N.s/m", 1000.0, 0.0, 1e8);
    pub const G: ParamSpec = ParamSpec::real("g", "Gravity", "m/s2", G_STANDARD, 0.0, 100.0);
}

impl Default for QuarterCarParams {
    /// 210 kg + 40 kg = 250 kg, the paper's load; 16 kN/m, 1 kN s/m ([`spec`]).
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl QuarterCarParams {
    /// The defaults of [`spec`].
    pub const DEFAULT: Self = Self {
        ms: spec::MS.default,
        mu: spec::MU.default,
        ks: spec::KS.default,
        cs: spec::CS.default,
        g: spec::G.default,
    };

    /// Checks every parameter against its range in [`spec`]; the error names it.
    pub fn validate(&self) -> Result<()> {
        for (spec, v) in
            [(spec::MS, self.ms), (spec::MU, self.mu), (spec::KS, self.ks), (spec::CS, self.cs), (spec::G, self.g)]
        {
            spec.check(v)?;
        }
        Ok(())
    }

    /// The static force on the wheel centre, (ms + mu) g, N.
    pub const fn static_hub_force(&self) -> f64 {
        (self.ms + self.mu) * self.g
    }
}

/// The signal that drives the quarter car.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuarterCarInputs {
    /// Vertical force of the tyre on the wheel centre (total, up), N.
    pub hub_fz: f64,
}

impl Signals for QuarterCarInputs {
    const NAMES: &'static [&'static str] = &["hubFz"];

    fn get(&self, k: usize) -> f64 {
        match k {
            0 => self.hub_fz,
            _ => panic!("the quarter car has one input, not {}", k + 1),
        }
    }

    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        QuarterCarInputs { hub_fz: f(0) }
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
    type Inputs = QuarterCarInputs;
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

    fn forcing_add(&self, _mode: u8, s: f64, inputs: &QuarterCarInputs, y: &mut [f64]) {
        y[1] += s * (inputs.hub_fz - self.params.static_hub_force());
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

    fn outputs(&self, st: &IntegratorState<QuarterCarInputs>) -> QuarterCarOutputs {
        QuarterCarOutputs { hub_z: st.u[1], body_z: st.u[0], body_acc: st.a[0] }
    }
}
