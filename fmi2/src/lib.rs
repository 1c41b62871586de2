//! A generic FMI 2.0 Co-Simulation slave layer.
//!
//! An FMU crate (a `cdylib`) describes its variables once in a static [`ModelDescription`],
//! implements [`Model`], and invokes [`export_fmi2!`] once; it writes its
//! `modelDescription.xml` with [`model_description_xml`] from the same description, so the GUID
//! in the XML is the one the binary checks in `fmi2Instantiate`:
//!
//! ```
//! use fmi2_cs::{Causality, Context, Model, ModelDescription, ModelError, ScalarVariable,
//!               Store, Variability};
//!
//! const K: u32 = 0;
//! const U: u32 = 1;
//! const Y: u32 = 2;
//! static VARS: &[ScalarVariable] = &[
//!     ScalarVariable::real("k", K, Causality::Parameter, Variability::Tunable).start(2.0),
//!     ScalarVariable::real("u", U, Causality::Input, Variability::Continuous).start(0.0),
//!     ScalarVariable::real("y", Y, Causality::Output, Variability::Continuous)
//!         .depends_on(&[U])
//!         .initially_depends_on(&[K, U]),
//! ];
//! static DESC: ModelDescription = ModelDescription::new("Gain", "Gain", VARS);
//!
//! #[derive(Clone)]
//! struct Gain;
//!
//! impl Model for Gain {
//!     fn description() -> &'static ModelDescription { &DESC }
//!     fn new() -> Self { Gain }
//!     fn exit_initialization_mode(&mut self, v: &mut Store, c: &mut Context<'_>)
//!         -> Result<(), ModelError> { self.update_outputs(v, c) }
//!     fn update_outputs(&mut self, v: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
//!         v.set_real(Y, v.real(K) * v.real(U));
//!         Ok(())
//!     }
//!     fn do_step(&mut self, v: &mut Store, _t: f64, _h: f64, c: &mut Context<'_>)
//!         -> Result<(), ModelError> { self.update_outputs(v, c) }
//!     fn save_state(&self, _out: &mut Vec<u8>) {}
//!     fn restore_state(_: &Store, _: &[u8], _: &mut Context<'_>) -> Result<Self, ModelError> {
//!         Ok(Gain)
//!     }
//! }
//!
//! fmi2_cs::export_fmi2!(Gain);
//!
//! # fn main() {
//! DESC.validate().expect("a valid description");
//! let xml = fmi2_cs::model_description_xml(&DESC);
//! assert!(xml.contains(&DESC.guid()));
//! # }
//! ```
//!
//! The layer owns the FMI state machine (with the Reference FMUs' masks of allowed states),
//! argument and value checks, the set rules by causality/variability/state, logging, FMU state
//! snapshots and their serialization, and panic containment. It knows nothing of any model.
//!
//! All `unsafe` code is in [`abi`], the C boundary, which also holds the table of exported
//! functions ([`export_fmi2!`]); the rest is safe Rust.
#![deny(unsafe_code)]
#![warn(missing_docs)]

#[doc(hidden)]
pub mod abi;
pub mod codec;
pub mod description;
mod instance;
pub mod logging;
pub mod model;
pub mod si;
mod state;
pub mod store;
pub mod types;
pub mod xml;

pub use codec::{StateError, StateReader, StateWriter};
pub use description::{
    BaseType, BaseUnit, Causality, CoSimulationCapabilities, DefaultExperiment, Initial, LogCategory, ModelDescription,
    NamingConvention, ScalarVariable, TypeDefinition, UnitDefinition, ValidationError, ValidationErrors, VarType,
    Variability,
};
pub use instance::{Func, time_tolerance};
pub use logging::{Context, file_uri_path};
pub use model::{Model, ModelError};
pub use state::{FORMAT_VERSION as STATE_FORMAT_VERSION, FmiState, MAGIC as STATE_MAGIC};
pub use store::Store;
pub use types::Status;
pub use xml::model_description_xml;
