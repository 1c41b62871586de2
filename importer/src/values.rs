//! The plain values that cross between the importer and an FMU: the arguments of an
//! instantiation, the logger kind, the messages recorded and the status of a raw value.

use std::ffi::CString;

use fmi2_cs::Status;
use fmi2_cs::types::{fmi2Status, fmi2Type};

/// One message the FMU logged.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Message {
    /// The status it was logged with.
    pub status: Status,
    /// Its category.
    pub category: String,
    /// The text: as passed ([`Logger::Verbatim`]) or after printf formatting ([`Logger::Printf`]).
    pub text: String,
    /// The instance name the FMU passed.
    pub instance: String,
}

/// The status of an `fmi2Status` value; panics (a bug of the FMU) on a value outside the enum.
pub fn status(raw: fmi2Status) -> Status {
    Status::from_raw(raw).unwrap_or_else(|| panic!("the FMU returned fmi2Status {raw}, which is not an fmi2Status"))
}

/// The logger an instance is given (`fmi2CallbackFunctions.logger`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Logger {
    /// Variadic C that formats the message with vsnprintf (`c/logger.c`), as simulators
    /// written in C have it.
    Printf,
    /// The message as the FMU passed it (every `%` still doubled): a non-variadic function
    /// behind the variadic type, as ctypes-based importers (fmpy) have it.
    Verbatim,
    /// NULL: the FMU cannot log.
    Null,
}

/// The arguments of [`Functions::instantiate`].
#[derive(Clone, Debug)]
pub struct InstantiateArgs {
    /// `instanceName` (`None`: NULL).
    pub name: Option<CString>,
    /// `fmuType`.
    pub fmu_type: fmi2Type,
    /// `fmuGUID` (`None`: NULL).
    pub guid: Option<CString>,
    /// `fmuResourceLocation` (`None`: NULL).
    pub resource_location: Option<CString>,
    /// Whether `functions` is passed at all (`false`: NULL).
    pub functions: bool,
    /// `functions->logger`.
    pub logger: Logger,
    /// `loggingOn`.
    pub logging_on: bool,
}
