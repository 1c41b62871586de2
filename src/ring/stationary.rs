//! The stationary (loaded, rotating) state: Newton's method with load continuation.
//!
//! Pressure, load and rotation speed are ramped together by a load fraction lambda from the
//! undeformed ring (lambda = 0) to the full load case (lambda = 1). Each continuation step is
//! solved by Newton's method with the exact Jacobian; the step in lambda grows after easy steps
//! and shrinks after failed ones. Convergence requires both a small residual and a small
//! increment.

use crate::error::{Error, NewtonError, Result};
use crate::ring::Ring;
use crate::sparse::{CscMat, DOF, SparseLu};

/// Settings of the stationary solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonOptions {
    /// Solve the geometrically linear problem instead: one linear solve about the undeformed
    /// ring (the paper's "linear" case, Fig. 7).
    pub linear: bool,
    /// Residual tolerance, relative to the applied force scale.
    pub tol_residual: f64,
    /// Increment tolerance: max |du|/R, |dw|/R, |dalpha|.
    pub tol_increment: f64,
    /// Newton iterations allowed per continuation step.
    pub max_iterations: usize,
    /// First continuation step (1 = try the full load at once).
    pub initial_step: f64,
    /// Smallest continuation step before giving up.
    pub min_step: f64,
    /// Largest displacement |u|, |w| of a valid stationary state, as a fraction of R: the
    /// sidewall springs of (56) are linearised for displacements small against their length.
    pub max_displacement_ratio: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            linear: false,
            tol_residual: 1e-12,
            tol_increment: 1e-12,
            max_iterations: 25,
            initial_step: 1.0,
            min_step: 1e-4,
            max_displacement_ratio: 0.5,
        }
    }
}

impl NewtonOptions {
    /// Checks the settings (each tolerance positive, steps in (0, 1], ...).
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("tol_residual", self.tol_residual),
            ("tol_increment", self.tol_increment),
            ("max_displacement_ratio", self.max_displacement_ratio),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Invalid(format!("Newton option `{name}` = {v} must be finite and > 0")));
            }
        }
        for (name, v) in [("initial_step", self.initial_step), ("min_step", self.min_step)] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(Error::Invalid(format!("Newton option `{name}` = {v} must be in (0, 1]")));
            }
        }
        if self.max_iterations == 0 {
            return Err(Error::Invalid("Newton option `max_iterations` must be at least 1".into()));
        }
        Ok(())
    }
}

/// One Newton iteration, as logged.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NewtonRecord {
    /// Load fraction of the continuation step.
    pub lambda: f64,
    /// Iteration within the step (0 = residual of the predictor).
    pub iteration: usize,
    /// Max-norm of the residual, N/m.
    pub residual: f64,
    /// The same relative to the force scale.
    pub residual_relative: f64,
    /// Max scaled increment of this iteration (0 for iteration 0).
    pub increment: f64,
}

/// A converged stationary state.
#[derive(Clone, Debug)]
pub struct StationaryState {
    /// Nodal (u, w, alpha), m, m, rad.
    pub q: Vec<f64>,
    /// Whether it is the geometrically linear solution.
    pub linear: bool,
    /// Newton iterations over all continuation steps.
    pub iterations: usize,
    /// Accepted continuation steps.
    pub continuation_steps: usize,
    /// Final residual max-norm, N/m, and relative to the force scale.
    pub residual: f64,
    pub residual_relative: f64,
    /// The applied force scale used for the relative residual, N/m.
    pub force_scale: f64,
    /// Every iteration.
    pub log: Vec<NewtonRecord>,
}

impl StationaryState {
    /// (u, w, alpha) of node i.
    pub fn node(&self, i: usize) -> [f64; 3] {
        [self.q[DOF * i], self.q[DOF * i + 1], self.q[DOF * i + 2]]
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| if x.abs() > m || x.is_nan() { x.abs() } else { m })
}

impl Ring {
    /// The applied force scale: max-norm of the residual of the undeformed ring under the
    /// full load (pressure, centrifugal force, point load), N/m, floored by a tiny spring force.
    pub fn force_scale(&self) -> f64 {
        let r0 = self.residual(&vec![0.0; self.dim()], 1.0);
        max_abs(&r0).max(1e-9 * self.params().kR * self.params().R)
    }

    pub(crate) fn scaled_increment(&self, dq: &[f64]) -> f64 {
        let inv_R = 1.0 / self.params().R;
        dq.chunks_exact(DOF).fold(0.0, |m, d| m.max((d[0] * inv_R).abs()).max((d[1] * inv_R).abs()).max(d[2].abs()))
    }

    /// Checks that a state is inside the model's range: no folding of the ring (positive stretch
    /// along every chord) and displacements small against the radius.
    pub(crate) fn check_admissible(&self, q: &[f64], opts: &NewtonOptions) -> std::result::Result<(), String> {
        let (R, n) = (self.params().R, self.nodes());
        let limit = opts.max_displacement_ratio * R;
        for i in 0..n {
            let (u, w) = (q[DOF * i], q[DOF * i + 1]);
            if !(u.abs() <= limit && w.abs() <= limit) {
                return Err(format!(
                    "the state leaves the model's range at node {i}: |u| = {:.4} m, |w| = {:.4} m \
                     exceed {} R = {limit:.4} m",
                    u.abs(),
                    w.abs(),
                    opts.max_displacement_ratio
                ));
            }
            if q[DOF * i + 2].abs() > 0.5 * std::f64::consts::PI {
                return Err(format!("section rotation {:.3} rad at node {i} exceeds pi/2", q[DOF * i + 2]));
            }
        }
        Ok(())
    }

    /// Solves the stationary equations (61) from the undeformed ring.
    pub fn stationary(&self, opts: &NewtonOptions) -> Result<StationaryState> {
        opts.validate()?;
        let dim = self.dim();
        let scale = self.force_scale();
        if opts.linear {
            return self.stationary_linear(opts, scale);
        }
        let mut log = Vec::new();
        let mut q = vec![0.0; dim];
        let mut q_prev: Option<(Vec<f64>, f64)> = None; // previous accepted state and its step
        let mut lambda = 0.0;
        let mut step = opts.initial_step.max(opts.min_step);
        let mut steps = 0;
        let mut lu: Option<SparseLu<f64>> = None;
        loop {
            let target = (lambda + step).min(1.0);
            // Secant predictor from the last two accepted states.
            let mut x = q.clone();
            if let Some((qp, dl)) = &q_prev {
                let ratio = (target - lambda) / dl;
                for ((xi, qi), pi) in x.iter_mut().zip(&q).zip(qp) {
                    *xi += ratio * (qi - pi);
                }
            }
            match self.newton_step(&mut x, target, scale, opts, &mut lu, &mut log) {
                Ok((iterations, res)) => {
                    steps += 1;
                    q_prev = Some((std::mem::replace(&mut q, x), target - lambda));
                    lambda = target;
                    if lambda >= 1.0 {
                        return Ok(StationaryState {
                            q,
                            linear: false,
                            iterations: log.iter().filter(|r| r.iteration > 0).count(),
                            continuation_steps: steps,
                            residual: res,
                            residual_relative: res / scale,
                            force_scale: scale,
                            log,
                        });
                    }
                    if iterations <= 6 {
                        step = (2.0 * step).min(1.0);
                    }
                }
                Err((reason, res)) => {
                    step *= 0.25;
                    if step < opts.min_step {
                        return Err(NewtonError {
                            load_fraction_reached: lambda,
                            load_fraction_attempted: target,
                            last_residual: res,
                            last_residual_relative: res / scale,
                            reason,
                        }
                        .into());
                    }
                }
            }
        }
    }

    /// Newton iterations at one load fraction. Returns (iterations, final residual) or
    /// (reason, last residual).
    fn newton_step(
        &self,
        x: &mut [f64],
        lambda: f64,
        scale: f64,
        opts: &NewtonOptions,
        lu: &mut Option<SparseLu<f64>>,
        log: &mut Vec<NewtonRecord>,
    ) -> std::result::Result<(usize, f64), (String, f64)> {
        let (mut r, mut jac) = self.residual_and_jacobian(x, lambda);
        let mut res = max_abs(&r);
        let r0 = res;
        log.push(NewtonRecord { lambda, iteration: 0, residual: res, residual_relative: res / scale, increment: 0.0 });
        let mut increment = f64::INFINITY;
        for it in 1..=opts.max_iterations {
            if !res.is_finite() {
                return Err(("the residual is not finite".into(), res));
            }
            if res <= opts.tol_residual * scale && increment <= opts.tol_increment {
                return Ok((it - 1, res));
            }
            let dq = self.solve_jacobian(&jac, &r, lu).map_err(|e| (e.to_string(), res))?;
            increment = self.scaled_increment(&dq);
            for (xi, d) in x.iter_mut().zip(&dq) {
                *xi += d;
            }
            (r, jac) = self.residual_and_jacobian(x, lambda);
            let new_res = max_abs(&r);
            log.push(NewtonRecord {
                lambda,
                iteration: it,
                residual: new_res,
                residual_relative: new_res / scale,
                increment,
            });
            if new_res.is_nan() || new_res > 1e6 * r0.max(scale) {
                return Err((format!("Newton diverged (residual {new_res:.3e} N/m)"), new_res));
            }
            if let Err(reason) = self.check_admissible(x, opts) {
                return Err((reason, new_res));
            }
            // Round-off floor: the increment is negligible (so the next one would be at round-off
            // level too) and the residual is tiny but cannot be pushed below the tolerance.
            if increment <= opts.tol_increment && new_res <= 1e-9 * scale {
                return Ok((it, new_res));
            }
            res = new_res;
        }
        if res <= opts.tol_residual * scale && increment <= opts.tol_increment {
            return Ok((opts.max_iterations, res));
        }
        Err((format!("no convergence in {} Newton iterations", opts.max_iterations), res))
    }

    /// Solves J dq = -r with the shared symbolic analysis.
    pub(crate) fn solve_jacobian(
        &self,
        jac: &CscMat<f64>,
        r: &[f64],
        lu: &mut Option<SparseLu<f64>>,
    ) -> Result<Vec<f64>> {
        match lu {
            Some(f) => f.refactor(jac)?,
            None => *lu = Some(SparseLu::with_symbolic(self.symbolic().clone(), jac)?),
        }
        let mut dq: Vec<f64> = r.iter().map(|v| -v).collect();
        lu.as_mut().expect("factorised").solve_in_place(&mut dq)?;
        Ok(dq)
    }

    /// The geometrically linear stationary state: J(0) q = -r(0) about the undeformed ring.
    fn stationary_linear(&self, opts: &NewtonOptions, scale: f64) -> Result<StationaryState> {
        let zero = vec![0.0; self.dim()];
        let (r0, j0) = self.residual_and_jacobian(&zero, 1.0);
        let mut lu = None;
        let q = self.solve_jacobian(&j0, &r0, &mut lu)?;
        // Residual of the linear problem, r(0) + J(0) q.
        let mut lin = r0.clone();
        j0.mul_add_vec(1.0, &q, &mut lin);
        let res = max_abs(&lin);
        if let Err(reason) = self.check_admissible(&q, opts) {
            return Err(NewtonError {
                load_fraction_reached: 0.0,
                load_fraction_attempted: 1.0,
                last_residual: res,
                last_residual_relative: res / scale,
                reason,
            }
            .into());
        }
        let log = vec![
            NewtonRecord {
                lambda: 1.0,
                iteration: 0,
                residual: max_abs(&r0),
                residual_relative: max_abs(&r0) / scale,
                increment: 0.0,
            },
            NewtonRecord {
                lambda: 1.0,
                iteration: 1,
                residual: res,
                residual_relative: res / scale,
                increment: self.scaled_increment(&q),
            },
        ];
        Ok(StationaryState {
            q,
            linear: true,
            iterations: 1,
            continuation_steps: 1,
            residual: res,
            residual_relative: res / scale,
            force_scale: scale,
            log,
        })
    }
}
