//! Frequency response: the wheel-centre reaction (87) per unit harmonic force at the base.
//!
//! For each angular frequency omega the dynamic stiffness
//! Z = K (1 + i eta) + i omega (C + alphaM M + betaK K) - omega^2 M is factorised (complex
//! sparse LU, shared symbolic analysis) and solved for a unit base force in x and in z. The hub
//! reaction is the force of the sidewalls on the wheel centre; it includes the loss factor and
//! the stiffness-proportional damping of the springs (so that H(0) = 1 exactly), while the
//! mass-proportional part of Rayleigh damping acts towards the ground and is not transmitted.

use faer::c64;

use crate::error::{Error, Result};
use crate::ring::matrices::Matrices;
use crate::sparse::{CscMat, SparseLu};

/// Damping added to the undamped gyroscopic system for the frequency response.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Damping {
    /// Structural loss factor eta: K -> K (1 + i eta).
    pub loss_factor: f64,
    /// Rayleigh mass coefficient alphaM, 1/s.
    pub alpha_m: f64,
    /// Rayleigh stiffness coefficient betaK, s.
    pub beta_k: f64,
}

impl Damping {
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [("loss factor", self.loss_factor), ("alphaM", self.alpha_m), ("betaK", self.beta_k)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::Invalid(format!("damping `{name}` = {v} must be finite and >= 0")));
            }
        }
        Ok(())
    }
}

/// The 2x2 transfer at one frequency: `h[out][in]`, out = hub force (x, z), in = base force
/// (x, z) (vehicle frame, x forward, z up), N/N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrfPoint {
    pub frequency_hz: f64,
    pub h: [[c64; 2]; 2],
}

impl FrfPoint {
    /// Vertical hub force per unit vertical base force.
    pub fn zz(&self) -> c64 {
        self.h[1][1]
    }
    /// Horizontal hub force per unit horizontal base force.
    pub fn xx(&self) -> c64 {
        self.h[0][0]
    }
    /// Horizontal hub force per unit vertical base force (zero without rotation, by symmetry).
    pub fn xz(&self) -> c64 {
        self.h[0][1]
    }
    /// Vertical hub force per unit horizontal base force.
    pub fn zx(&self) -> c64 {
        self.h[1][0]
    }
}

impl Matrices {
    /// The frequency response at each frequency of `frequencies_hz` (>= 0).
    pub fn frf(&self, frequencies_hz: &[f64], damping: &Damping) -> Result<Vec<FrfPoint>> {
        damping.validate()?;
        if let Some(f) = frequencies_hz.iter().find(|f| !(f.is_finite() && **f >= 0.0)) {
            return Err(Error::Invalid(format!("frequency {f} Hz must be finite and >= 0")));
        }
        let ring = &self.ring;
        let g = ring.hub_force_rows();
        let inputs = [ring.base_force_vector(1.0, 0.0), ring.base_force_vector(0.0, 1.0)];
        let mut z = CscMat::<c64>::zeros(self.K.pattern.clone());
        let mut lu: Option<SparseLu<c64>> = None;
        let mut out = Vec::with_capacity(frequencies_hz.len());
        let mut rhs = vec![c64::new(0.0, 0.0); ring.dim()];
        for &f in frequencies_hz {
            let w = 2.0 * std::f64::consts::PI * f;
            let k_factor = c64::new(1.0, damping.loss_factor + w * damping.beta_k);
            for (((zv, &k), &m), &c) in z.values.iter_mut().zip(&self.K.values).zip(&self.M.values).zip(&self.C.values)
            {
                *zv = k_factor * k + c64::new(-w * w * m, w * (c + damping.alpha_m * m));
            }
            match lu.as_mut() {
                Some(l) => l.refactor(&z)?,
                None => lu = Some(SparseLu::with_symbolic(ring.symbolic().clone(), &z)?),
            }
            let l = lu.as_mut().expect("factorised");
            let mut h = [[c64::new(0.0, 0.0); 2]; 2];
            for (col, input) in inputs.iter().enumerate() {
                for (r, v) in rhs.iter_mut().zip(input) {
                    *r = c64::new(*v, 0.0);
                }
                l.solve_in_place(&mut rhs)?;
                for (row, gr) in g.iter().enumerate() {
                    let s: c64 = gr.iter().zip(&rhs).map(|(a, b)| b * *a).sum();
                    h[row][col] = s * k_factor;
                }
            }
            out.push(FrfPoint { frequency_hz: f, h });
        }
        Ok(out)
    }
}
