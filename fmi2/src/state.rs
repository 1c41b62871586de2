//! FMU-state snapshots and their versioned byte format, written and read with the codec the
//! models use for their own part ([`crate::codec`]).
//!
//! Layout (all integers little-endian):
//!
//! | field | bytes |
//! | --- | --- |
//! | magic `FMI2CSST` | 8 |
//! | format version ([`FORMAT_VERSION`]) | u32 |
//! | total length, checksum included | u64 |
//! | model identifier | u32 length + UTF-8 |
//! | GUID | u32 length + UTF-8 |
//! | FMI state code | u8 |
//! | time, start time | f64, f64 |
//! | stop time, tolerance, fixed step size | each u8 flag + f64 |
//! | dirty flag, terminate flag | u8, u8 |
//! | parameter revision | u64 |
//! | Real values | u32 count + f64 each |
//! | Integer values | u32 count + i32 each |
//! | Boolean values | u32 count + u8 (0/1) each |
//! | String values | u32 count + (u32 length + UTF-8) each |
//! | input derivatives (orders 1, 2 of each Real; NaN: not set) | 2 f64 per Real value |
//! | model state version ([`Model::STATE_VERSION`]) | u32 |
//! | model payload ([`Model::save_state`]) | u64 length + bytes |
//! | checksum: FNV-1a 64 of everything before it | u64 |

use std::ffi::CString;

use crate::codec::{StateError, StateReader, StateWriter};
use crate::description::{ModelDescription, fnv1a_64};
use crate::logging::Context;
use crate::model::{Model, ModelError};
use crate::store::Store;

/// The magic at the start of a serialized state.
pub const MAGIC: [u8; 8] = *b"FMI2CSST";
/// The format version written and accepted. It is checked first, before the model and GUID, so
/// that a state of another build is refused by its version. 3: the models' payloads written
/// through the shared codec ([`crate::codec`]), the dynamics' inputs per system (the framing is
/// that of version 2).
pub const FORMAT_VERSION: u32 = 3;
/// Magic + version + total length.
const HEADER_LEN: usize = 8 + 4 + 8;

/// The FMI 2.0 Co-Simulation states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FmiState {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// Asynchronous step running (never entered: steps are synchronous).
    StepInProgress,
    /// fmi2DoStep returned fmi2Discard.
    StepFailed,
    /// After fmi2CancelStep (never entered).
    StepCanceled,
    /// After fmi2Terminate.
    Terminated,
    /// A call returned fmi2Error.
    Error,
    /// A call returned fmi2Fatal.
    Fatal,
}

impl FmiState {
    /// The bit of this state in a mask.
    pub const fn bit(self) -> u16 {
        1 << (self as u16)
    }

    /// The code in the serialized format (only states a snapshot can be taken in).
    pub(crate) const fn code(self) -> u8 {
        match self {
            FmiState::Instantiated => 0,
            FmiState::InitializationMode => 1,
            FmiState::StepComplete => 2,
            FmiState::StepFailed => 3,
            FmiState::StepCanceled => 4,
            FmiState::Terminated => 5,
            // Not reachable for snapshots (the masks forbid fmi2GetFMUstate there).
            FmiState::StepInProgress => 6,
            FmiState::Error => 7,
            FmiState::Fatal => 8,
        }
    }

    pub(crate) const fn from_code(c: u8) -> Option<FmiState> {
        Some(match c {
            0 => FmiState::Instantiated,
            1 => FmiState::InitializationMode,
            2 => FmiState::StepComplete,
            3 => FmiState::StepFailed,
            4 => FmiState::StepCanceled,
            5 => FmiState::Terminated,
            _ => return None,
        })
    }
}

impl std::fmt::Display for FmiState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

/// What `fmi2SetupExperiment` recorded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Setup {
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
}

impl Setup {
    pub(crate) const NONE: Setup = Setup { start_time: 0.0, stop_time: None, tolerance: None };
}

/// A copy of everything that defines an instance's behaviour.
#[derive(Clone)]
pub(crate) struct Snapshot<M> {
    pub state: FmiState,
    pub time: f64,
    pub setup: Setup,
    pub fixed_step: Option<f64>,
    pub dirty: bool,
    pub terminated: bool,
    pub store: Store,
    pub model: M,
    /// The serialized form, computed on demand and kept for fmi2SerializeFMUstate.
    pub bytes: Option<Vec<u8>>,
}

/// Why a serialized state was refused.
#[derive(Debug)]
pub(crate) enum DecodeError {
    /// The bytes are not a valid state of this FMU.
    Format(String),
    /// `Model::restore_state` failed.
    Model(ModelError),
}

/// Serializes a snapshot.
pub(crate) fn encode<M: Model>(s: &Snapshot<M>, guid: &str) -> Vec<u8> {
    let desc = s.store.description();
    let mut out = Vec::with_capacity(256);
    let mut w = StateWriter::new(&mut out);
    w.raw(&MAGIC);
    w.u32(FORMAT_VERSION);
    w.u64(0); // total length, patched below
    w.bytes(desc.model_identifier.as_bytes());
    w.bytes(guid.as_bytes());
    w.u8(s.state.code());
    w.f64(s.time);
    w.f64(s.setup.start_time);
    w.opt_f64(s.setup.stop_time);
    w.opt_f64(s.setup.tolerance);
    w.opt_f64(s.fixed_step);
    w.bool(s.dirty);
    w.bool(s.terminated);
    w.u64(s.store.parameter_revision());

    let st = &s.store;
    w.u32(st.reals().len() as u32);
    for &x in st.reals() {
        w.f64(x);
    }
    w.u32(st.integers().len() as u32);
    for &x in st.integers() {
        w.i32(x);
    }
    w.u32(st.booleans().len() as u32);
    for &x in st.booleans() {
        w.bool(x);
    }
    w.u32(st.strings().len() as u32);
    for x in st.strings() {
        w.bytes(x.as_bytes());
    }
    // The input derivatives set for the next step (NaN where none).
    for &x in st.derivatives().iter().flatten() {
        w.f64(x);
    }

    w.u32(M::STATE_VERSION);
    let mut payload = Vec::new();
    s.model.save_state(&mut payload);
    w.u64(payload.len() as u64);
    w.raw(&payload);

    let total = (out.len() + 8) as u64;
    out[12..20].copy_from_slice(&total.to_le_bytes());
    let sum = fnv1a_64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

impl From<StateError> for DecodeError {
    fn from(e: StateError) -> Self {
        DecodeError::Format(e.message().to_string())
    }
}

/// Checks a count read at the front of a store section against the model's.
fn count(r: &mut StateReader<'_>, what: &str, expected: usize) -> Result<(), DecodeError> {
    let n = r.u32(what)? as usize;
    if n != expected {
        return Err(DecodeError::Format(format!(
            "store layout mismatch: the state has {n} {what}, this model has {expected}"
        )));
    }
    Ok(())
}

fn format_err<T>(msg: String) -> Result<T, DecodeError> {
    Err(DecodeError::Format(msg))
}

/// Parses a serialized state of the model `M` with GUID `guid`, checking every field.
pub(crate) fn decode<M: Model>(
    bytes: &[u8],
    desc: &'static ModelDescription,
    guid: &str,
    ctx: &mut Context<'_>,
) -> Result<Snapshot<M>, DecodeError> {
    if bytes.len() < HEADER_LEN + 8 {
        return format_err(format!(
            "truncated: {} bytes given, a serialized FMU state has at least {}",
            bytes.len(),
            HEADER_LEN + 8
        ));
    }
    if bytes[..8] != MAGIC {
        return format_err("wrong magic: these bytes are not an FMU state serialized by an fmi2-cs FMU".into());
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        let by = if version < FORMAT_VERSION { "an earlier" } else { "a later" };
        return format_err(format!(
            "unsupported format version {version} (this FMU reads version {FORMAT_VERSION}; the state was written by \
             {by} build of an fmi2-cs FMU and cannot be read by this one)"
        ));
    }
    let total = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    if total != bytes.len() as u64 {
        return format_err(if total > bytes.len() as u64 {
            format!("truncated: the header announces {total} bytes but only {} were given", bytes.len())
        } else {
            format!("length mismatch: the header announces {total} bytes but {} were given", bytes.len())
        });
    }
    let body = &bytes[..bytes.len() - 8];
    let sum = u64::from_le_bytes(bytes[bytes.len() - 8..].try_into().expect("8 bytes"));
    if fnv1a_64(body) != sum {
        return format_err("checksum mismatch: the serialized FMU state is corrupted".into());
    }

    let mut r = StateReader::at(body, HEADER_LEN);
    let id = r.bytes("the model identifier")?;
    if id != desc.model_identifier.as_bytes() {
        return format_err(format!(
            "wrong model: the state belongs to model \"{}\", this FMU is \"{}\"",
            String::from_utf8_lossy(id),
            desc.model_identifier
        ));
    }
    let g = r.bytes("the GUID")?;
    if g != guid.as_bytes() {
        return format_err(format!(
            "wrong GUID: the state was saved by an FMU with GUID {}, this FMU has {guid}",
            String::from_utf8_lossy(g)
        ));
    }
    let code = r.u8("the FMI state")?;
    let Some(state) = FmiState::from_code(code) else {
        return format_err(format!("invalid FMI state code {code}"));
    };
    let time = r.f64("the time")?;
    let start_time = r.f64("the start time")?;
    let stop_time = r.opt_f64("the stop time")?;
    let tolerance = r.opt_f64("the tolerance")?;
    let fixed_step = r.opt_f64("the fixed step size")?;
    if !time.is_finite() || !start_time.is_finite() {
        return format_err(format!("invalid time {time} or start time {start_time} (must be finite)"));
    }
    let dirty = r.bool("the dirty flag")?;
    let terminated = r.bool("the terminate flag")?;
    let revision = r.u64("the parameter revision")?;

    let mut store = Store::new(desc);
    store.set_parameter_revision(revision);
    count(&mut r, "Real values", store.reals().len())?;
    for x in store.reals_mut() {
        *x = r.f64("a Real value")?;
    }
    count(&mut r, "Integer values", store.integers().len())?;
    for x in store.integers_mut() {
        *x = r.i32("an Integer value")?;
    }
    count(&mut r, "Boolean values", store.booleans().len())?;
    for x in store.booleans_mut() {
        *x = r.bool("a Boolean value")?;
    }
    count(&mut r, "String values", store.strings().len())?;
    for x in store.strings_mut() {
        let b = r.bytes("a String value")?;
        let s = std::str::from_utf8(b).map_err(|_| DecodeError::Format("a String value is not valid UTF-8".into()))?;
        *x = CString::new(s).map_err(|_| DecodeError::Format("a String value contains NUL".into()))?;
    }
    for x in store.derivatives_mut().iter_mut().flatten() {
        *x = r.f64("an input derivative")?;
    }

    let mv = r.u32("the model state version")?;
    if mv != M::STATE_VERSION {
        return format_err(format!(
            "model state version mismatch: the state has version {mv}, this FMU reads version {} (the state was \
             saved by another build of {})",
            M::STATE_VERSION,
            desc.model_identifier
        ));
    }
    let n = r.u64("the model payload length")?;
    let n = usize::try_from(n)
        .map_err(|_| DecodeError::Format(format!("model payload length {n} does not fit in memory")))?;
    let payload = r.take(n, "the model payload")?;
    if r.remaining() != 0 {
        return format_err(format!("{} unexpected bytes after the model payload", r.remaining()));
    }
    let model = M::restore_state(&store, payload, ctx).map_err(DecodeError::Model)?;
    Ok(Snapshot {
        state,
        time,
        setup: Setup { start_time, stop_time, tolerance },
        fixed_step,
        dirty,
        terminated,
        store,
        model,
        bytes: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::{Causality as C, ScalarVariable, Variability as V};
    use crate::logging::Context;

    static VARS: &[ScalarVariable] = &[
        ScalarVariable::real("x", 0, C::Parameter, V::Fixed).start(1.0),
        ScalarVariable::integer("n", 0, C::Parameter, V::Fixed).start_integer(2),
        ScalarVariable::boolean("b", 0, C::Parameter, V::Fixed).start_boolean(false),
        ScalarVariable::string("s", 0, C::Parameter, V::Fixed).start_string("abc"),
    ];
    static DESC: ModelDescription = ModelDescription::new("St", "St", VARS);

    #[derive(Clone, Debug, PartialEq)]
    struct M(u64);

    impl Model for M {
        fn description() -> &'static ModelDescription {
            &DESC
        }
        fn new() -> Self {
            M(0)
        }
        fn exit_initialization_mode(&mut self, _: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
            Ok(())
        }
        fn update_outputs(&mut self, _: &mut Store, _: &mut Context<'_>) -> Result<(), ModelError> {
            Ok(())
        }
        fn do_step(&mut self, _: &mut Store, _: f64, _: f64, _: &mut Context<'_>) -> Result<(), ModelError> {
            Ok(())
        }
        fn save_state(&self, out: &mut Vec<u8>) {
            out.extend_from_slice(&self.0.to_le_bytes());
        }
        fn restore_state(_: &Store, b: &[u8], _: &mut Context<'_>) -> Result<Self, ModelError> {
            let a: [u8; 8] = b.try_into().map_err(|_| ModelError::error("payload must be 8 bytes"))?;
            Ok(M(u64::from_le_bytes(a)))
        }
    }

    fn snap() -> Snapshot<M> {
        let mut store = Store::new(&DESC);
        store.set_real(0, -0.0);
        store.set_integer(0, -7);
        store.set_boolean(0, true);
        store.set_string(0, "é");
        Snapshot {
            state: FmiState::StepComplete,
            time: 0.30000000000000004,
            setup: Setup { start_time: 0.1, stop_time: Some(2.0), tolerance: None },
            fixed_step: Some(0.01),
            dirty: true,
            terminated: false,
            store,
            model: M(0xDEAD_BEEF),
            bytes: None,
        }
    }

    fn dec(b: &[u8], guid: &str) -> Result<Snapshot<M>, DecodeError> {
        decode::<M>(b, &DESC, guid, &mut Context::detached("t", 0.0))
    }

    fn format_msg(r: Result<Snapshot<M>, DecodeError>) -> String {
        match r {
            Err(DecodeError::Format(m)) => m,
            Err(DecodeError::Model(e)) => panic!("model error {e}"),
            Ok(_) => panic!("accepted"),
        }
    }

    /// Recomputes the checksum after tampering, so that a field check (not the checksum) must
    /// catch it.
    fn reseal(b: &mut [u8]) {
        let n = b.len();
        let sum = fnv1a_64(&b[..n - 8]);
        b[n - 8..].copy_from_slice(&sum.to_le_bytes());
    }

    #[test]
    fn round_trip_is_exact() {
        let s = snap();
        let b = encode(&s, "{g}");
        let d = dec(&b, "{g}").unwrap();
        assert_eq!(d.state, s.state);
        assert_eq!(d.time.to_bits(), s.time.to_bits());
        assert_eq!(d.setup, s.setup);
        assert_eq!(d.fixed_step, s.fixed_step);
        assert_eq!((d.dirty, d.terminated), (true, false));
        assert_eq!(d.store.real(0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(d.store.integer(0), -7);
        assert!(d.store.boolean(0));
        assert_eq!(d.store.string(0), "é");
        assert_eq!(d.store.parameter_revision(), s.store.parameter_revision());
        assert_eq!(d.model, M(0xDEAD_BEEF));
        assert_eq!(encode(&d, "{g}"), b, "re-encoding gives the same bytes");
    }

    #[test]
    fn every_corruption_is_named() {
        let good = encode(&snap(), "{g}");

        assert!(format_msg(dec(&good[..10], "{g}")).starts_with("truncated"));
        assert!(format_msg(dec(&good[..good.len() - 1], "{g}")).starts_with("truncated"));
        let mut longer = good.clone();
        longer.push(0);
        assert!(format_msg(dec(&longer, "{g}")).starts_with("length mismatch"));

        let mut b = good.clone();
        b[0] = b'X';
        assert!(format_msg(dec(&b, "{g}")).starts_with("wrong magic"));

        let mut b = good.clone();
        b[8] = 1;
        assert!(format_msg(dec(&b, "{g}")).starts_with("unsupported format version 1"));
        // A state of the previous format is refused by both versions, before the model and GUID
        // (which another build may not share) are read.
        let mut b = good.clone();
        b[8..12].copy_from_slice(&(FORMAT_VERSION - 1).to_le_bytes());
        b[24] = b'X';
        let m = format_msg(dec(&b, "{g}"));
        assert_eq!(
            m,
            format!(
                "unsupported format version {} (this FMU reads version {FORMAT_VERSION}; the state was written by an \
                 earlier build of an fmi2-cs FMU and cannot be read by this one)",
                FORMAT_VERSION - 1
            )
        );
        b[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
        assert!(format_msg(dec(&b, "{g}")).contains("written by a later build"));

        // Flip one bit in the middle: only the checksum can tell.
        let mut b = good.clone();
        let mid = b.len() / 2;
        b[mid] ^= 0x10;
        assert!(format_msg(dec(&b, "{g}")).starts_with("checksum mismatch"));

        assert!(format_msg(dec(&good, "{other}")).starts_with("wrong GUID"));

        // Model identifier "St" starts at offset 24.
        let mut b = good.clone();
        b[24] = b'X';
        reseal(&mut b);
        assert!(format_msg(dec(&b, "{g}")).contains("wrong model"));

        // FMI state code right after "St" (2) and "{g}" (3) with their length prefixes.
        let state_at = HEADER_LEN + 4 + 2 + 4 + 3;
        let mut b = good.clone();
        b[state_at] = 9;
        reseal(&mut b);
        assert_eq!(format_msg(dec(&b, "{g}")), "invalid FMI state code 9");

        // The Real count follows state, 2 times, 3 optionals, 2 flags, revision.
        let reals_at = state_at + 1 + 16 + 27 + 2 + 8;
        let mut b = good.clone();
        b[reals_at] = 5;
        reseal(&mut b);
        assert!(format_msg(dec(&b, "{g}")).starts_with("store layout mismatch: the state has 5 Real values"));
    }

    #[test]
    fn model_payload_errors_are_reported() {
        let mut b = encode(&snap(), "{g}");
        // Shorten the payload length field by one and drop one payload byte.
        let n = b.len();
        let len_at = n - 8 - 8 - 8;
        b[len_at..len_at + 8].copy_from_slice(&7u64.to_le_bytes());
        b.remove(n - 9);
        let total = b.len() as u64;
        b[12..20].copy_from_slice(&total.to_le_bytes());
        reseal(&mut b);
        match dec(&b, "{g}") {
            Err(DecodeError::Model(e)) => assert_eq!(e.message(), "payload must be 8 bytes"),
            Err(DecodeError::Format(m)) => panic!("{m}"),
            Ok(_) => panic!("accepted"),
        }
    }

    #[test]
    fn state_codes_round_trip() {
        for s in [
            FmiState::Instantiated,
            FmiState::InitializationMode,
            FmiState::StepComplete,
            FmiState::StepFailed,
            FmiState::StepCanceled,
            FmiState::Terminated,
        ] {
            assert_eq!(FmiState::from_code(s.code()), Some(s));
        }
        assert_eq!(FmiState::from_code(FmiState::Error.code()), None);
        assert_eq!(FmiState::from_code(FmiState::Fatal.code()), None);
    }
}
