//! The C types of the FMI 2.0 API (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`), spelled as
//! the standard spells them, plus a Rust [`Status`] enum.
//!
//! Enumerations that come *from* the importer (`fmi2Type`, `fmi2StatusKind`, `fmi2Status`) are
//! plain `c_int` aliases with constants, never Rust enums: a C caller may pass any integer, and a
//! Rust enum with an undeclared discriminant would be undefined behaviour.
#![allow(non_camel_case_types, non_upper_case_globals)]

use core::ffi::{c_char, c_double, c_int, c_uint, c_void};
use std::fmt;
use std::mem::MaybeUninit;

/// `fmi2Component`: the opaque instance pointer returned by `fmi2Instantiate`.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's opaque pointer, handed back to its logger.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: the opaque FMU-state pointer.
pub type fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference`.
pub type fmi2ValueReference = c_uint;
/// `fmi2Real`.
pub type fmi2Real = c_double;
/// `fmi2Integer`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean` (an `int` in the default types platform).
pub type fmi2Boolean = c_int;
/// `fmi2Char`.
pub type fmi2Char = c_char;
/// `fmi2String`.
pub type fmi2String = *const fmi2Char;
/// `fmi2Byte`.
pub type fmi2Byte = c_char;

/// `fmi2True`.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`.
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2Status` as it crosses the C boundary.
pub type fmi2Status = c_int;
/// `fmi2OK`.
pub const fmi2OK: fmi2Status = 0;
/// `fmi2Warning`.
pub const fmi2Warning: fmi2Status = 1;
/// `fmi2Discard`.
pub const fmi2Discard: fmi2Status = 2;
/// `fmi2Error`.
pub const fmi2Error: fmi2Status = 3;
/// `fmi2Fatal`.
pub const fmi2Fatal: fmi2Status = 4;
/// `fmi2Pending`.
pub const fmi2Pending: fmi2Status = 5;

/// `fmi2Type`.
pub type fmi2Type = c_int;
/// `fmi2ModelExchange`.
pub const fmi2ModelExchange: fmi2Type = 0;
/// `fmi2CoSimulation`.
pub const fmi2CoSimulation: fmi2Type = 1;

/// `fmi2StatusKind`.
pub type fmi2StatusKind = c_int;
/// `fmi2DoStepStatus`.
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// `fmi2PendingStatus`.
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// `fmi2LastSuccessfulTime`.
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// `fmi2Terminated`.
pub const fmi2Terminated: fmi2StatusKind = 3;

/// The logger callback: `void logger(fmi2ComponentEnvironment, fmi2String instanceName,
/// fmi2Status status, fmi2String category, fmi2String message, ...)`.
///
/// It is variadic in C. This layer always passes a fully formatted message with every `%`
/// doubled and no variadic argument, so a printf-style logger prints it verbatim and a
/// non-variadic logger (such as fmpy's ctypes callback) receives exactly its five arguments.
/// `None` is a NULL pointer.
pub type fmi2CallbackLogger =
    Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...)>;
/// `void* allocateMemory(size_t nobj, size_t size)` (never called: this layer uses Rust's
/// allocator and its descriptions default to `canNotUseMemoryManagementFunctions="true"`).
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `void freeMemory(void* obj)` (never called).
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `void stepFinished(fmi2ComponentEnvironment, fmi2Status)` (never called: steps are synchronous).
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// `fmi2CallbackFunctions`, laid out exactly as in `fmi2FunctionTypes.h`.
#[repr(C)]
#[derive(Clone, Copy)]
#[allow(non_snake_case)]
pub struct fmi2CallbackFunctions {
    /// The logger (may be NULL; then nothing is logged).
    pub logger: fmi2CallbackLogger,
    /// Unused by this layer.
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Unused by this layer.
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Unused by this layer.
    pub stepFinished: fmi2StepFinished,
    /// Passed back as the first argument of every logger call.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// `fmi2TypesPlatform` as returned by `fmi2GetTypesPlatform`.
pub const TYPES_PLATFORM: &core::ffi::CStr = c"default";
/// `fmi2Version` as returned by `fmi2GetVersion`.
pub const FMI_VERSION: &core::ffi::CStr = c"2.0";

/// The status of an FMI call, ordered by severity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(i32)]
pub enum Status {
    /// `fmi2OK`.
    Ok = 0,
    /// `fmi2Warning`.
    Warning = 1,
    /// `fmi2Discard`.
    Discard = 2,
    /// `fmi2Error`.
    Error = 3,
    /// `fmi2Fatal`.
    Fatal = 4,
    /// `fmi2Pending` (never produced by this layer).
    Pending = 5,
}

impl Status {
    /// The C value.
    pub const fn raw(self) -> fmi2Status {
        self as fmi2Status
    }

    /// The status name as in the standard (`fmi2OK`, ...).
    pub const fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }

    /// Parses a C status value.
    pub const fn from_raw(raw: fmi2Status) -> Option<Status> {
        Some(match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            _ => return None,
        })
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A write-only output array: the importer may pass uninitialized memory, so it is seen as
/// `MaybeUninit` and only ever written with initialized values. Made by the C boundary
/// ([`crate::abi`]) from a C array, or from a Rust slice with `Out::from`.
pub struct Out<'a, T>(pub(crate) &'a mut [MaybeUninit<T>]);

impl<T> Out<'_, T> {
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there is no element.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Writes element `i` (panics if out of bounds).
    pub fn set(&mut self, i: usize, value: T) {
        self.0[i].write(value);
    }
}

impl<T: Copy> Out<'_, T> {
    /// Writes `values` to the first `values.len()` elements.
    pub fn copy_from(&mut self, values: &[T]) {
        for (o, v) in self.0.iter_mut().zip(values) {
            o.write(*v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_values_match_the_header() {
        for (s, raw) in [
            (Status::Ok, fmi2OK),
            (Status::Warning, fmi2Warning),
            (Status::Discard, fmi2Discard),
            (Status::Error, fmi2Error),
            (Status::Fatal, fmi2Fatal),
            (Status::Pending, fmi2Pending),
        ] {
            assert_eq!(s.raw(), raw);
            assert_eq!(Status::from_raw(raw), Some(s));
        }
        assert_eq!(Status::from_raw(6), None);
        assert_eq!(Status::from_raw(-1), None);
        assert!(Status::Warning < Status::Discard && Status::Error < Status::Fatal);
    }

    #[test]
    fn callback_struct_has_the_c_layout() {
        use core::mem::{align_of, size_of};
        // Five pointer-sized members, no padding.
        assert_eq!(size_of::<fmi2CallbackFunctions>(), 5 * size_of::<*const c_void>());
        assert_eq!(align_of::<fmi2CallbackFunctions>(), align_of::<*const c_void>());
        assert_eq!(size_of::<fmi2CallbackLogger>(), size_of::<*const c_void>());
    }

    #[test]
    fn platform_strings() {
        assert_eq!(TYPES_PLATFORM.to_str().unwrap(), "default");
        assert_eq!(FMI_VERSION.to_str().unwrap(), "2.0");
    }
}
