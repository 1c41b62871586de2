//! RingTire as an FMI 2.0 Co-Simulation model: parameters from the store, the stationary state
//! and matrices at initialisation, the integrator in `do_step`.

use std::sync::Arc;

use fmi2_cs::codec::{restore_running, save_running};
use fmi2_cs::{Context, Model, ModelDescription, ModelError, Status, Store};
use ringtire::dynamics::{
    Contact, Extrapolation, InputPath, InputSamples, Integrator, LinearRing, Method, Rayleigh, RingInputs, RingOutputs,
    Signals,
};
use ringtire::{NewtonOptions, Ring, RingParams, Scheme};

use crate::variables::{DESCRIPTION, boolean as b, integer as i, real as r};

/// Everything derived from the parameters: the stationary state, the linearised system and
/// the calculated parameters. Immutable and shared between snapshots.
#[derive(Debug)]
struct Prepared {
    sys: Arc<LinearRing>,
    method: Method,
    max_step: f64,
    newton_iterations: usize,
    newton_residual: f64,
    contact_stiffness: [f64; 2],
}

/// The settings read from the store.
struct Settings {
    params: RingParams,
    scheme: Scheme,
    nonlinear: bool,
    rayleigh: Rayleigh,
    method: Method,
    max_step: f64,
    contact: Option<Contact>,
}

fn settings(v: &Store) -> Result<Settings, ModelError> {
    let nodes = v.integer(i::NODES);
    let params = RingParams {
        E: v.real(r::E),
        rho: v.real(r::RHO),
        R: v.real(r::R),
        e: v.real(r::THICKNESS),
        b: v.real(r::WIDTH),
        nu: v.real(r::NU),
        kR: v.real(r::K_R),
        ktheta: v.real(r::K_THETA),
        p: v.real(r::PRESSURE),
        F: v.real(r::LOAD),
        Omega: v.real(r::OMEGA),
        nodes: usize::try_from(nodes).unwrap_or(0),
    };
    let scheme = match v.integer(i::SCHEME) {
        1 => Scheme::Staggered,
        2 => Scheme::Collocated,
        s => return Err(ModelError::error(format!("parameter `scheme` = {s} is outside the allowed range {{1, 2}}"))),
    };
    let method = match v.integer(i::INTEGRATOR) {
        1 => Method::Newmark { beta: v.real(r::NEWMARK_BETA), gamma: v.real(r::NEWMARK_GAMMA) },
        2 => Method::GeneralizedAlpha { rho_inf: v.real(r::RHO_INF) },
        s => {
            return Err(ModelError::error(format!(
                "parameter `integrator` = {s} is outside the allowed range {{1, 2}}"
            )));
        }
    };
    let contact = match v.integer(i::CONTACT) {
        1 => None,
        2 => Some(Contact { stiffness: v.real(r::K_CONTACT), damping: v.real(r::C_CONTACT) }),
        s => return Err(ModelError::error(format!("parameter `contact` = {s} is outside the allowed range {{1, 2}}"))),
    };
    Ok(Settings {
        contact,
        params,
        scheme,
        nonlinear: v.boolean(b::NONLINEAR),
        rayleigh: Rayleigh { alpha_m: v.real(r::ALPHA_M), beta_k: v.real(r::BETA_K) },
        method,
        max_step: v.real(r::MAX_STEP),
    })
}

/// The input value references in the order of the ring's signals ([`Signals::NAMES`]).
const INPUT_VRS: [u32; 5] = [r::BASE_FX, r::BASE_FZ, r::HUB_X, r::HUB_Z, r::ROAD_Z];

fn inputs(v: &Store) -> RingInputs {
    RingInputs::from_fn(|k| v.real(INPUT_VRS[k]))
}

/// The input derivatives of `order` set for the next step.
fn given(v: &Store, order: usize) -> [Option<f64>; 5] {
    INPUT_VRS.map(|vr| v.real_derivative(vr, order))
}

fn extrapolation(v: &Store) -> Result<Extrapolation, ModelError> {
    Extrapolation::from_parameter(v.integer(i::INPUT_EXTRAPOLATION)).map_err(error)
}

/// Writes the outputs into the store.
fn publish(out: &RingOutputs, v: &mut Store) {
    v.set_real(r::HUB_FX, out.hub_fx);
    v.set_real(r::HUB_FZ, out.hub_fz);
    v.set_real(r::BASE_U, out.base_u);
    v.set_real(r::BASE_W, out.base_w);
    v.set_real(r::ENERGY, out.energy);
    v.set_real(r::CONTACT_FORCE, out.contact_force);
}

fn error(e: ringtire::Error) -> ModelError {
    ModelError::error(e.to_string())
}

impl Prepared {
    fn new(v: &Store, ctx: &mut Context<'_>) -> Result<Self, ModelError> {
        let s = settings(v)?;
        s.method.validate().map_err(|_| {
            ModelError::error(match s.method {
                Method::Newmark { beta, gamma } => format!(
                    "parameters `newmarkBeta` = {beta} and `newmarkGamma` = {gamma} are outside the allowed range \
                     2 newmarkBeta >= newmarkGamma >= 0.5, newmarkBeta <= 1 (unconditionally stable Newmark)"
                ),
                Method::GeneralizedAlpha { rho_inf } => {
                    format!("parameter `rhoInf` = {rho_inf} is outside the allowed range [0, 1]")
                }
            })
        })?;
        if !(s.max_step.is_finite() && s.max_step > 0.0) {
            return Err(ModelError::error(format!(
                "parameter `maxStep` = {} s is outside the allowed range (0, 1] s",
                s.max_step
            )));
        }
        let ring = Ring::new(s.params, s.scheme).map_err(error)?;
        let state = ring.stationary(&NewtonOptions { linear: !s.nonlinear, ..Default::default() }).map_err(error)?;
        if ctx.is_enabled("logInit") {
            for rec in &state.log {
                ctx.log(
                    "logInit",
                    Status::Ok,
                    &format!(
                        "Newton: load fraction {:.4}, iteration {}, residual {:.3e} (relative {:.3e}), increment {:.3e}",
                        rec.lambda, rec.iteration, rec.residual, rec.residual_relative, rec.increment
                    ),
                );
            }
        }
        let matrices = ring.linearise(&state);
        let contact_stiffness = matrices.contact_stiffness().map_err(error)?;
        let mut linear = LinearRing::new(matrices, s.rayleigh).map_err(error)?;
        if let Some(c) = s.contact {
            linear = linear.with_contact(c).map_err(error)?;
        }
        let sys = Arc::new(linear);
        ctx.log(
            "logInit",
            Status::Ok,
            &format!(
                "stationary state: {} Newton iterations in {} continuation steps, base u = {:.6e} m, hub force z = {:.6} N",
                state.iterations,
                state.continuation_steps,
                state.q[0],
                ring.hub_force(&state.q)[1]
            ),
        );
        Ok(Prepared {
            sys,
            method: s.method,
            max_step: s.max_step,
            newton_iterations: state.iterations,
            newton_residual: state.residual_relative,
            contact_stiffness,
        })
    }

    fn publish_calculated(&self, v: &mut Store) {
        let q = &self.sys.matrices.q_stationary;
        v.set_real(r::STATIC_BASE_U, q[0]);
        v.set_real(r::STATIC_BASE_W, q[1]);
        v.set_real(r::STATIC_HUB_FZ, self.sys.matrices.ring.hub_force(q)[1]);
        v.set_real(r::LONGITUDINAL_STIFFNESS, self.contact_stiffness[0]);
        v.set_real(r::VERTICAL_STIFFNESS, self.contact_stiffness[1]);
        v.set_real(r::NEWTON_RESIDUAL, self.newton_residual);
        v.set_integer(i::NEWTON_ITERATIONS, i32::try_from(self.newton_iterations).unwrap_or(i32::MAX));
    }
}

/// The RingTire FMU model.
#[derive(Clone, Default)]
pub struct RingTire {
    /// The stationary state for the parameters at `revision` of the store (computed lazily in
    /// Initialization Mode, kept afterwards).
    prepared: Option<(u64, Arc<Prepared>)>,
    /// The integrator, after fmi2ExitInitializationMode.
    integrator: Option<Integrator<LinearRing>>,
    /// Whether the vibration amplitude warning has been given (reset when it falls back).
    warned_amplitude: bool,
    /// The inputs at the previous communication points (for the extrapolation).
    samples: InputSamples<RingInputs>,
}

impl RingTire {
    /// The prepared state for the current parameters, recomputed when a parameter changed.
    fn prepare(&mut self, v: &Store, ctx: &mut Context<'_>) -> Result<Arc<Prepared>, ModelError> {
        let revision = v.parameter_revision();
        if let Some((rev, p)) = &self.prepared
            && *rev == revision
        {
            return Ok(p.clone());
        }
        let p = Arc::new(Prepared::new(v, ctx)?);
        self.prepared = Some((revision, p.clone()));
        Ok(p)
    }

    fn publish_outputs(&self, v: &mut Store) {
        if let Some(it) = &self.integrator {
            publish(&it.outputs(), v);
        }
    }

    /// The path the next step will follow from the current time, for a step as long as the
    /// last one (maxStep at the start): the derivatives set for it, or the extrapolation.
    fn path_now(&self, v: &Store) -> Result<InputPath<RingInputs>, ModelError> {
        let Some(it) = &self.integrator else { return Ok(InputPath::hold(inputs(v))) };
        let t = it.time();
        let h = self.samples.since_last(t).unwrap_or(it.max_step());
        Ok(self.samples.path(t, &inputs(v), &given(v, 1), &given(v, 2), h, extrapolation(v)?))
    }

    fn start_integrator(
        &mut self,
        p: &Arc<Prepared>,
        v: &Store,
        time: f64,
    ) -> Result<Integrator<LinearRing>, ModelError> {
        Integrator::new(p.sys.clone(), p.method, p.max_step, inputs(v), time).map_err(error)
    }
}

/// Version of the model's FMU-state payload. 3: the integrator's acceleration excludes the
/// input-rate (damper) forces, which act as impulses, and its rates are the mean over maxStep.
/// 4: inputs at the start of the step (FMI timing); the input samples follow the integrator
/// state. 5: the ring's five inputs (baseFx, baseFz, hubX, hubZ, roadZ) instead of a slot for
/// every system's six (a state of version 4 is refused by name).
const PAYLOAD_VERSION: u32 = 5;

/// The vibration amplitude (as a fraction of R) above which a warning is logged.
const AMPLITUDE_WARNING: f64 = 0.05;

impl Model for RingTire {
    const STATE_VERSION: u32 = PAYLOAD_VERSION;

    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }

    fn new() -> Self {
        RingTire::default()
    }

    fn exit_initialization_mode(&mut self, v: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError> {
        let p = self.prepare(v, ctx)?;
        let it = self.start_integrator(&p, v, ctx.time())?;
        self.integrator = Some(it);
        p.publish_calculated(v);
        self.publish_outputs(v);
        let [kx, kz] = p.contact_stiffness;
        if !(kx > 0.0 && kz > 0.0) {
            ctx.log(
                "logStatusWarning",
                Status::Warning,
                &format!(
                    "the stationary state is statically unstable: contact-point stiffness {kz:.4e} N/m vertical, \
                     {kx:.4e} N/m longitudinal (not both > 0) at Omega = {} rad/s; a vibration about it grows \
                     until the FMU refuses the step",
                    v.real(r::OMEGA)
                ),
            );
        }
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError> {
        if self.integrator.is_none() {
            // Initialization Mode: the stationary state for the current parameters, at rest.
            let p = self.prepare(v, ctx)?;
            let it = self.start_integrator(&p, v, ctx.time())?;
            p.publish_calculated(v);
            publish(&it.outputs(), v);
            return Ok(());
        }
        // The inputs set now are the inputs at this communication point: the hub force depends
        // on the wheel-centre position at once (the sidewall springs' far ends), the contact
        // force on the road or base force.
        // The damper forces in the outputs take the rates of the path the next step will follow.
        let path = self.path_now(v)?;
        if let Some(it) = self.integrator.as_mut() {
            it.set_inputs(&inputs(v)).map_err(error)?;
            it.set_rates(&path.rate(0.0)).map_err(error)?;
        }
        self.publish_outputs(v);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Store, t: f64, h: f64, ctx: &mut Context<'_>) -> Result<(), ModelError> {
        let how = extrapolation(v)?;
        let it = self.integrator.as_mut().ok_or_else(|| ModelError::error("model not initialised"))?;
        let before = it.factorisations();
        let (value, d1) = (inputs(v), given(v, 1));
        let path = self.samples.path(t, &value, &d1, &given(v, 2), h, how);
        it.advance_along(h, &path).map_err(error)?;
        self.samples.record(t, &value, &d1);
        if it.factorisations() != before && ctx.is_enabled("logStep") {
            let steps = (h / it.max_step()).ceil();
            ctx.log(
                "logStep",
                Status::Ok,
                &format!(
                    "new step size {:.6e} s ({steps} sub-steps of the {h:.6e} s communication step): effective matrix factorised",
                    h / steps
                ),
            );
        }
        // The dynamics are linearised about the stationary state: say so once when the
        // vibration leaves the small-amplitude range.
        let st = it.state();
        let sys = it.system();
        let (amplitude, node) = sys.deformation(&st.u, &st.inputs, false);
        let range = AMPLITUDE_WARNING * sys.matrices.ring.params().R;
        if amplitude > range && !self.warned_amplitude {
            self.warned_amplitude = true;
            ctx.log(
                "logStatusWarning",
                Status::Warning,
                &format!(
                    "vibration amplitude {amplitude:.3e} m at node {node} exceeds {AMPLITUDE_WARNING} R = {range:.3e} m: \
                     the linearised dynamics lose accuracy"
                ),
            );
        } else if amplitude <= 0.5 * range {
            self.warned_amplitude = false;
        }
        self.publish_outputs(v);
        Ok(())
    }

    /// First derivatives of the hub forces (through [`LinearRing::hub_force_rate`]) and of the
    /// base displacements (the base node's velocity).
    fn output_derivative(&self, v: &Store, vr: u32, _order: u32, _ctx: &mut Context<'_>) -> Result<f64, ModelError> {
        let it = dynamics_fmu::running(&self.integrator, "output derivatives")?;
        let st = it.state();
        match vr {
            r::HUB_FX | r::HUB_FZ => {
                // The input rates now: those of the path the next step will follow from here
                // (the hub force depends on the wheel centre at once).
                let path = self.path_now(v)?;
                let (rates, rates2) = (path.rate(0.0), path.d2);
                let rate = it.system().hub_force_rate(st, &rates, &rates2);
                Ok(if vr == r::HUB_FX { rate[0] } else { rate[1] })
            }
            r::BASE_U => Ok(st.v[0]),
            r::BASE_W => Ok(st.v[1]),
            _ => Err(ModelError::error(format!(
                "no derivative for output vr {vr}: RingTire gives first derivatives of hubFx, hubFz, baseU and baseW"
            ))),
        }
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        save_running(out, self.integrator.as_ref(), |w, it| dynamics_fmu::save(w, it, &self.samples));
    }

    fn restore_state(v: &Store, bytes: &[u8], ctx: &mut Context<'_>) -> Result<Self, ModelError> {
        restore_running(bytes, |r| {
            let mut model = RingTire::default();
            // The matrices are rebuilt from the parameters (deterministic: bit-identical); the
            // time, with the rest of the state, is the saved one.
            let p = model.prepare(v, ctx)?;
            let mut it = model.start_integrator(&p, v, 0.0)?;
            model.samples = dynamics_fmu::restore(r, &mut it)?;
            model.integrator = Some(it);
            Ok(model)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The value references follow the ring's signals, by name.
    #[test]
    fn the_input_references_are_the_rings_signals() {
        for (name, vr) in RingInputs::NAMES.iter().zip(INPUT_VRS) {
            assert_eq!(DESCRIPTION.variable_by_name(name).map(|v| v.value_reference), Some(vr), "{name}");
        }
    }
}
