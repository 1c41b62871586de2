//! The in-process FMI 2.0 Co-Simulation importer of the tests: it plays the simulator for an
//! FMU whose `fmi2*` functions are linked into the test binary (what `fmi2_cs::export_fmi2!`
//! emits, [`linked!`]) or loaded from a packaged `.fmu` ([`Fmu::load`]: unzip, dlopen).
//!
//! - Each call returns the FMU's [`Status`], checked to be one of the standard's (anything else
//!   panics: a broken promise of the FMU).
//! - Every message is recorded per instance ([`Message`]), through the logger a simulator of
//!   the chosen kind passes ([`Logger`]): a variadic C function that formats with vsnprintf
//!   (`c/logger.c`, so an undoubled `%` would read an argument that is not there), or the
//!   message verbatim as a ctypes-based importer (fmpy) sees it.
//! - The `*_raw` methods of [`Instance`] pass NULL pointers and counts that disagree with them,
//!   the misuse an FMU must refuse; they stay sound by construction (a non-NULL array always has
//!   at least the count it is passed with).
//!
//! All `unsafe` code is in one module, `ffi`: the function table, the loggers and the calls.
//! Used by the tests of `fmi2-cs` (toy models exported into the test binaries), by
//! `ringtire-robustness` (the RingTire FMU linked: the fuzz harness and the tests; the packaged
//! FMU unpacked for the valgrind run). `fmi2-cs` has it as a dev-dependency while
//! it depends on `fmi2-cs`, for the C types of the header and `Status` only: integration tests
//! link the one `fmi2_cs`, so the cycle joins nothing twice.
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod archive;
#[allow(unsafe_code)]
mod ffi;
mod values;

use std::ffi::CString;
use std::path::Path;

pub use archive::{Unpacked, unpack};
#[doc(hidden)]
pub use ffi::Table;
pub use ffi::{Functions, Instance};
pub use fmi2_cs::Status;
use fmi2_cs::types::{fmi2Boolean, fmi2CoSimulation, fmi2FMUstate, fmi2StatusKind};
pub use values::{InstantiateArgs, Logger, Message, status};

/// An FMU as a simulator holds it: its functions, its GUID, where its resources are and the
/// logger the simulator gives each instance.
#[derive(Clone, Debug)]
pub struct Fmu {
    /// The `fmi2*` functions.
    pub functions: Functions,
    /// The GUID of its model description.
    pub guid: String,
    /// `fmuResourceLocation`.
    pub resource_location: CString,
    /// The logger of each instance.
    pub logger: Logger,
}

impl Fmu {
    /// An FMU with these functions and GUID; the resource location is a placeholder (a linked
    /// FMU has no unpacked resources directory).
    pub fn new(functions: Functions, guid: impl Into<String>, logger: Logger) -> Fmu {
        Fmu { functions, guid: guid.into(), resource_location: c"file:///tmp/resources".to_owned(), logger }
    }

    /// The FMU packaged in `archive`, unpacked into `dir` (emptied first: one per caller) and its
    /// binary for this platform loaded (see [`Functions::load`]).
    #[cfg(unix)]
    pub fn load(archive: &Path, dir: &Path, logger: Logger) -> Result<Fmu, String> {
        let u = unpack(archive, dir)?;
        let functions = Functions::load(&u.library)?;
        let root = std::fs::canonicalize(&u.dir).map_err(|e| format!("{}: {e}", u.dir.display()))?;
        let resources = CString::new(format!("file://{}/resources", root.display())).map_err(|e| e.to_string())?;
        Ok(Fmu { functions, guid: u.guid, resource_location: resources, logger })
    }

    /// The arguments of a correct Co-Simulation instantiation named `name`, loggingOn false.
    pub fn args(&self, name: &str) -> InstantiateArgs {
        InstantiateArgs {
            name: Some(CString::new(name).expect("no NUL in the name")),
            fmu_type: fmi2CoSimulation,
            guid: Some(CString::new(self.guid.as_str()).expect("GUID without NUL")),
            resource_location: Some(self.resource_location.clone()),
            functions: true,
            logger: self.logger,
            logging_on: false,
        }
    }

    /// `fmi2Instantiate` with any arguments: the instance, or on NULL the messages logged.
    pub fn instantiate_raw(&self, args: &InstantiateArgs) -> Result<Instance, Vec<Message>> {
        self.functions.instantiate(args)
    }

    /// A correct `fmi2Instantiate` named `name`: the instance, or on NULL the messages logged.
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance, Vec<Message>> {
        self.instantiate_raw(&InstantiateArgs { logging_on, ..self.args(name) })
    }

    /// [`Fmu::instantiate`] that must succeed: panics with the messages otherwise.
    pub fn instance(&self, name: &str, logging_on: bool) -> Instance {
        self.instantiate(name, logging_on).unwrap_or_else(|log| panic!("fmi2Instantiate failed: {log:?}"))
    }
}

/// The calls made of others, and the log read in the ways tests ask for it.
impl Instance {
    /// The messages logged so far, concatenated, one per line (and clears them).
    pub fn take_log(&self) -> String {
        self.take_messages().iter().map(|m| format!("[{:?} {}] {}\n", m.status, m.category, m.text)).collect()
    }

    /// The text of the last message logged (empty if none).
    pub fn last(&self) -> String {
        self.messages().pop().map(|m| m.text).unwrap_or_default()
    }

    /// The last message logged; panics if none.
    pub fn last_message(&self) -> Message {
        self.messages().pop().expect("no message logged")
    }

    /// One Real, asserting fmi2OK.
    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_real(&[vr]);
        assert_eq!(s, Status::Ok, "fmi2GetReal({vr}): {:?}", self.messages());
        v[0]
    }

    /// `fmi2GetString` of `vrs`: the status and the strings (panics on a NULL string).
    pub fn get_string(&self, vrs: &[u32]) -> (Status, Vec<String>) {
        let (s, v) = self.get_string_raw(Some(vrs), true, vrs.len());
        (s, v.into_iter().map(|t| t.expect("fmi2GetString returned a NULL string")).collect())
    }

    /// `fmi2SetString` of `vrs` to `values`.
    pub fn set_string(&self, vrs: &[u32], values: &[&str]) -> Status {
        assert_eq!(vrs.len(), values.len());
        let owned: Vec<Option<CString>> = values.iter().map(|s| Some(CString::new(*s).expect("no NUL"))).collect();
        self.set_string_raw(Some(vrs), Some(&owned), vrs.len())
    }

    /// `fmi2SetDebugLogging` of `categories` (none: a NULL array).
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Status {
        let owned: Vec<Option<CString>> = categories.iter().map(|s| Some(CString::new(*s).expect("no NUL"))).collect();
        self.set_debug_logging_raw(on, (!owned.is_empty()).then_some(&owned[..]), owned.len())
    }

    /// Serialises `state` the way importers do (the size, then the bytes): the more severe of
    /// the two statuses and the bytes (none if the size was refused).
    pub fn serialize(&self, state: &fmi2FMUstate) -> (Status, Vec<u8>) {
        let mut n = 0usize;
        let s = self.serialized_size(state, Some(&mut n));
        if s > Status::Warning {
            return (s, vec![]);
        }
        let mut buf = vec![0u8; n];
        (s.max(self.serialize_raw(state, Some(&mut buf), n)), buf)
    }

    /// `fmi2DeSerializeFMUstate` of all of `bytes` into `*slot`.
    pub fn deserialize(&self, bytes: &[u8], slot: &mut fmi2FMUstate) -> Status {
        self.deserialize_raw(Some(bytes), bytes.len(), Some(slot))
    }

    /// `fmi2GetRealStatus` for `kind`: the status and the value (NaN where none was written).
    pub fn real_status(&self, kind: fmi2StatusKind) -> (Status, f64) {
        let mut v = f64::NAN;
        (self.get_real_status(kind, Some(&mut v)), v)
    }

    /// `fmi2GetBooleanStatus` for `kind`: the status and the value (-1 where none was written).
    pub fn boolean_status(&self, kind: fmi2StatusKind) -> (Status, fmi2Boolean) {
        let mut v = -1;
        (self.get_boolean_status(kind, Some(&mut v)), v)
    }

    /// The five status queries for `kind` (`out` false: NULL outputs): the statuses of
    /// fmi2GetStatus, fmi2GetRealStatus, fmi2GetIntegerStatus, fmi2GetBooleanStatus and
    /// fmi2GetStringStatus.
    pub fn get_statuses(&self, kind: fmi2StatusKind, out: bool) -> [Status; 5] {
        let (mut s, mut r, mut i, mut b) = (0, 0.0, 0, 0);
        [
            self.get_status(kind, out.then_some(&mut s)),
            self.get_real_status(kind, out.then_some(&mut r)),
            self.get_integer_status(kind, out.then_some(&mut i)),
            self.get_boolean_status(kind, out.then_some(&mut b)),
            self.get_string_status(kind, out).0,
        ]
    }
}
