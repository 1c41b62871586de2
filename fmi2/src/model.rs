//! The [`Model`] trait each FMU crate implements, and [`ModelError`].

use std::fmt;

use crate::description::ModelDescription;
use crate::logging::Context;
use crate::store::Store;
use crate::types::Status;

/// A model behind an FMI 2.0 Co-Simulation FMU.
///
/// The layer owns a [`Store`] with the values of every variable of the description and hands it
/// to the model at each call; the model keeps only its own state (for example the integrator
/// state and caches). Everything the importer sees goes through the store.
pub trait Model: Clone + Send + 'static {
    /// Version of the byte format of [`Model::save_state`]; a serialized FMU state with another
    /// version is refused. Bump it whenever that format changes.
    const STATE_VERSION: u32 = 1;

    /// The description: the one source of truth for the variables.
    fn description() -> &'static ModelDescription;

    /// A fresh model. The layer fills the store with the start values itself.
    fn new() -> Self;

    /// `fmi2ExitInitializationMode`: compute the initial state from the parameters and inputs
    /// in `vars`; write the calculated parameters and the outputs into `vars`.
    fn exit_initialization_mode(&mut self, vars: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError>;

    /// Bring the outputs (and, in Initialization Mode, the calculated parameters) up to date
    /// with the current inputs and parameters. Called lazily before a get when a set changed
    /// something since the last update, in Initialization Mode (before
    /// [`Model::exit_initialization_mode`]: from start values), Step Complete and Terminated.
    fn update_outputs(&mut self, vars: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError>;

    /// Advance from `t` to `t + h` with the inputs currently in `vars`; write the outputs.
    ///
    /// On error the model must leave its own state unchanged (the layer restores the numeric
    /// values of `vars` itself). Return [`ModelError::discard`] to reject the step (the importer
    /// may restore an FMU state and retry), [`ModelError::terminate`] to end the simulation.
    fn do_step(&mut self, vars: &mut Store, t: f64, h: f64, ctx: &mut Context<'_>) -> Result<(), ModelError>;

    /// Appends the model's own state (not the store, which the layer saves) as bytes. The layer
    /// frames, versions and checksums it. [`crate::codec`] has the writer and reader, and the
    /// protocol of a model whose state exists only after initialisation
    /// ([`crate::codec::save_running`], [`crate::codec::restore_running`]).
    fn save_state(&self, out: &mut Vec<u8>);

    /// The inverse of [`Model::save_state`]; may rebuild caches from the parameters in `vars`
    /// (the store being restored along with it).
    fn restore_state(vars: &Store, bytes: &[u8], ctx: &mut Context<'_>) -> Result<Self, ModelError>;

    /// Real outputs computed only when an importer reads one of them (costly ones that most
    /// importers never read): their value references. [`Model::do_step`] and the other calls
    /// need not write them; the layer calls [`Model::deferred_outputs`] before a get that reads
    /// one of them after the model's state changed, and before an FMU state is taken (so that
    /// its store is complete).
    const DEFERRED_OUTPUTS: &'static [u32] = &[];

    /// Writes the [`Model::DEFERRED_OUTPUTS`] into `vars` for the model's current state.
    fn deferred_outputs(&self, vars: &mut Store, ctx: &mut Context<'_>) -> Result<(), ModelError> {
        let _ = (vars, ctx);
        Ok(())
    }

    /// `fmi2GetRealOutputDerivatives` for one output `vr` and an order in
    /// [1, `maxOutputDerivativeOrder`] (the layer checks both): the time derivative at the
    /// current time, with the outputs up to date. The default refuses.
    fn output_derivative(&self, vars: &Store, vr: u32, order: u32, ctx: &mut Context<'_>) -> Result<f64, ModelError> {
        let _ = (vars, ctx);
        Err(ModelError::error(format!("this model gives no derivative of order {order} for output vr {vr}")))
    }

    /// `fmi2GetDirectionalDerivative`, only called when the description says
    /// `providesDirectionalDerivative`: `dv_unknown = J * dv_known` with
    /// `J[i][j] = d unknowns[i] / d knowns[j]` (all Real value references). The default refuses.
    fn directional_derivative(
        &mut self,
        vars: &mut Store,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
        ctx: &mut Context<'_>,
    ) -> Result<(), ModelError> {
        let _ = (vars, unknowns, knowns, dv_known, dv_unknown, ctx);
        Err(ModelError::error("this model does not implement directional derivatives"))
    }
}

/// A failed model call: a status (Discard, Error or Fatal) and a message for the log.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelError {
    status: Status,
    message: String,
    terminate: bool,
}

impl ModelError {
    /// fmi2Discard: the call was rejected, the instance remains usable (for a step: the importer
    /// may restore an FMU state and retry with another step size).
    pub fn discard(message: impl Into<String>) -> Self {
        ModelError { status: Status::Discard, message: message.into(), terminate: false }
    }

    /// fmi2Discard from `do_step` with `fmi2GetBooleanStatus(fmi2Terminated)` true: the model
    /// wants the simulation to end at the last successful time.
    pub fn terminate(message: impl Into<String>) -> Self {
        ModelError { status: Status::Discard, message: message.into(), terminate: true }
    }

    /// fmi2Error: this instance cannot continue (Reset or an FMU state can revive it).
    pub fn error(message: impl Into<String>) -> Self {
        ModelError { status: Status::Error, message: message.into(), terminate: false }
    }

    /// fmi2Fatal: the instance is corrupt; only fmi2FreeInstance remains.
    pub fn fatal(message: impl Into<String>) -> Self {
        ModelError { status: Status::Fatal, message: message.into(), terminate: false }
    }

    /// The status.
    pub fn status(&self) -> Status {
        self.status
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }

    /// Whether the model asks to terminate the simulation.
    pub fn terminates(&self) -> bool {
        self.terminate
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.status, self.message)
    }
}

impl std::error::Error for ModelError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors() {
        assert_eq!(ModelError::discard("a").status(), Status::Discard);
        assert!(!ModelError::discard("a").terminates());
        assert!(ModelError::terminate("b").terminates());
        assert_eq!(ModelError::terminate("b").status(), Status::Discard);
        assert_eq!(ModelError::error("c").status(), Status::Error);
        assert_eq!(ModelError::fatal("d").status(), Status::Fatal);
        assert_eq!(ModelError::fatal("d").message(), "d");
        assert_eq!(ModelError::error("x").to_string(), "fmi2Error: x");
    }
}
