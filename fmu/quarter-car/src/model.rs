//! QuarterCar as an FMI 2.0 Co-Simulation model.

use std::sync::Arc;

use fmi2_cs::codec::{restore_running, save_running};
use fmi2_cs::{Context, Model, ModelDescription, ModelError, Store};
use ringtire::dynamics::{Extrapolation, InputSamples, Integrator, Method};
use ringtire_vehicle::{QuarterCar, QuarterCarInputs, QuarterCarParams};

use crate::variables::{DESCRIPTION, integer as i, real as r};

fn params(v: &Store) -> QuarterCarParams {
    QuarterCarParams { ms: v.real(r::MS), mu: v.real(r::MU), ks: v.real(r::KS), cs: v.real(r::CS), g: v.real(r::G) }
}

fn inputs(v: &Store) -> QuarterCarInputs {
    QuarterCarInputs { hub_fz: v.real(r::HUB_FZ) }
}

/// The derivatives of hubFz set for the next step.
fn given(v: &Store, order: usize) -> [Option<f64>; 1] {
    [v.real_derivative(r::HUB_FZ, order)]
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
    samples: InputSamples<QuarterCarInputs>,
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
        let it = dynamics_fmu::running(&self.integrator, "output derivatives")?;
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

    /// 3: one input, hubFz (version 2 kept a slot for every system's six).
    const STATE_VERSION: u32 = 3;

    fn save_state(&self, out: &mut Vec<u8>) {
        save_running(out, self.integrator.as_ref(), |w, it| dynamics_fmu::save(w, it, &self.samples));
    }

    fn restore_state(v: &Store, bytes: &[u8], _ctx: &mut Context<'_>) -> Result<Self, ModelError> {
        restore_running(bytes, |r| {
            // (The time, with the rest of the state, is the saved one.)
            let mut it = Self::start(v, 0.0)?;
            let samples = dynamics_fmu::restore(r, &mut it)?;
            Ok(QuarterCarModel { integrator: Some(it), samples })
        })
    }
}
