//! QuarterCar as an FMI 2.0 Co-Simulation model.

use std::sync::Arc;

use fmi2_cs::{Context, Model, ModelDescription, ModelError, Store};
use ringtire::dynamics::{
    Extrapolation, Given, InputSamples, Inputs, Integrator, IntegratorState, Method, QuarterCar, QuarterCarParams,
};

use crate::variables::{DESCRIPTION, integer as i, real as r};

fn params(v: &Store) -> QuarterCarParams {
    QuarterCarParams { ms: v.real(r::MS), mu: v.real(r::MU), ks: v.real(r::KS), cs: v.real(r::CS), g: v.real(r::G) }
}

fn inputs(v: &Store) -> Inputs {
    Inputs { hub_force_z: v.real(r::HUB_FZ), ..Inputs::default() }
}

/// The derivatives of hubFz (component 5 of [`Inputs::to_array`]) set for the next step.
fn given(v: &Store, order: usize) -> Given {
    let mut g = [None; 6];
    g[5] = v.real_derivative(r::HUB_FZ, order);
    g
}

fn extrapolation(v: &Store) -> Result<Extrapolation, ModelError> {
    Extrapolation::from_parameter(v.integer(i::INPUT_EXTRAPOLATION)).map_err(error)
}

fn error(e: ringtire::Error) -> ModelError {
    ModelError::error(e.to_string())
}

/// The QuarterCar FMU model.
#[derive(Clone, Default)]
pub struct QuarterCarModel {
    integrator: Option<Integrator<QuarterCar>>,
    /// The input at the previous communication points (for the extrapolation).
    samples: InputSamples,
}

impl QuarterCarModel {
    fn start(v: &Store, time: f64) -> Result<Integrator<QuarterCar>, ModelError> {
        let sys = Arc::new(QuarterCar::new(params(v)).map_err(error)?);
        Integrator::new(sys, Method::default(), v.real(r::MAX_STEP), inputs(v), time).map_err(error)
    }

    fn publish(it: &Integrator<QuarterCar>, v: &mut Store) {
        let out = it.outputs();
        v.set_real(r::HUB_Z, out.hub_z);
        v.set_real(r::BODY_Z, out.body_z);
        v.set_real(r::BODY_ACC, out.body_acc);
        v.set_real(r::SUSPENSION_TRAVEL, out.hub_z - out.body_z);
        v.set_real(r::STATIC_HUB_FZ, it.system().params.static_hub_force());
    }
}

impl Model for QuarterCarModel {
    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }

    fn new() -> Self {
        QuarterCarModel::default()
    }

    fn exit_initialization_mode(&mut self, v: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError> {
        let it = Self::start(v, ctx.time())?;
        Self::publish(&it, v);
        self.integrator = Some(it);
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError> {
        match &mut self.integrator {
            // hubFz set now is the input at this point; no output depends on it at once (the
            // wheel's mass is between), but the acceleration jumps.
            Some(it) => {
                it.set_inputs(&inputs(v)).map_err(error)?;
                Self::publish(it, v)
            }
            // Initialization Mode: at rest in static equilibrium for the current parameters.
            None => Self::publish(&Self::start(v, ctx.time())?, v),
        }
        Ok(())
    }

    fn do_step(&mut self, v: &mut Store, t: f64, h: f64, _ctx: &mut Context<'_>) -> Result<(), ModelError> {
        let how = extrapolation(v)?;
        let it = self.integrator.as_mut().ok_or_else(|| ModelError::error("model not initialised"))?;
        let (value, d1) = (inputs(v), given(v, 1));
        let path = self.samples.path(t, &value, &d1, &given(v, 2), h, how);
        it.advance_along(h, &path).map_err(error)?;
        self.samples.record(t, &value, &d1);
        Self::publish(it, v);
        Ok(())
    }

    /// First derivatives of the displacements: the velocities.
    fn output_derivative(&self, _v: &Store, vr: u32, _order: u32, _ctx: &mut Context<'_>) -> Result<f64, ModelError> {
        let it = self
            .integrator
            .as_ref()
            .ok_or_else(|| ModelError::error("output derivatives are available after fmi2ExitInitializationMode"))?;
        let st = it.state();
        match vr {
            r::HUB_Z => Ok(st.v[1]),
            r::BODY_Z => Ok(st.v[0]),
            r::SUSPENSION_TRAVEL => Ok(st.v[1] - st.v[0]),
            _ => Err(ModelError::error(format!(
                "no derivative for output vr {vr}: QuarterCar gives first derivatives of hubZ, bodyZ and suspensionTravel"
            ))),
        }
    }

    const STATE_VERSION: u32 = 2;

    fn save_state(&self, out: &mut Vec<u8>) {
        match &self.integrator {
            None => out.push(0),
            Some(it) => {
                out.push(1);
                it.state().encode(out);
                self.samples.encode(out);
            }
        }
    }

    fn restore_state(v: &Store, bytes: &[u8], _ctx: &mut Context<'_>) -> Result<Self, ModelError> {
        let bad = |what: String| ModelError::error(format!("QuarterCar state payload: {what}"));
        match bytes.split_first() {
            Some((0, [])) => Ok(QuarterCarModel::default()),
            Some((1, bytes)) => {
                let (state, used) = IntegratorState::decode_prefix(bytes, 2).map_err(|e| bad(e.to_string()))?;
                let (samples, n) = InputSamples::decode(&bytes[used..]).map_err(|e| bad(e.to_string()))?;
                if used + n != bytes.len() {
                    return Err(bad(format!("{} trailing bytes", bytes.len() - used - n)));
                }
                let mut it = Self::start(v, state.time)?;
                it.restore(&state).map_err(error)?;
                Ok(QuarterCarModel { integrator: Some(it), samples })
            }
            Some((f, _)) => Err(bad(format!("unknown flag {f} or trailing bytes"))),
            None => Err(bad("empty".into())),
        }
    }
}
