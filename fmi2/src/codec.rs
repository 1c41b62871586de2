//! The byte codec of serialized FMU states, shared by the layer (which frames a snapshot with
//! it) and the models (which write their own state with it in [`Model::save_state`]): values in
//! little-endian order, floats by their bit patterns (NaN payloads and signed zeros survive), and
//! a reader whose errors name what it expected at which byte offset.
//!
//! A model whose own state exists only after `fmi2ExitInitializationMode` (before it, a fresh
//! [`Model::new`] is the whole model) writes it with [`save_running`] and reads it back with
//! [`restore_running`]: one flag byte, 0 (no state yet) or 1 followed by the state.

use std::fmt;

use crate::model::{Model, ModelError};

/// Appends values to a byte buffer.
pub struct StateWriter<'a> {
    out: &'a mut Vec<u8>,
}

impl<'a> StateWriter<'a> {
    /// A writer appending to `out`.
    pub fn new(out: &'a mut Vec<u8>) -> Self {
        StateWriter { out }
    }

    /// One byte.
    pub fn u8(&mut self, x: u8) {
        self.out.push(x);
    }

    /// A flag: one byte, 0 or 1.
    pub fn bool(&mut self, x: bool) {
        self.out.push(u8::from(x));
    }

    /// Four bytes.
    pub fn u32(&mut self, x: u32) {
        self.out.extend_from_slice(&x.to_le_bytes());
    }

    /// Four bytes.
    pub fn i32(&mut self, x: i32) {
        self.out.extend_from_slice(&x.to_le_bytes());
    }

    /// Eight bytes.
    pub fn u64(&mut self, x: u64) {
        self.out.extend_from_slice(&x.to_le_bytes());
    }

    /// Eight bytes: the bit pattern.
    pub fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }

    /// A flag and eight bytes (zero when `None`).
    pub fn opt_f64(&mut self, x: Option<f64>) {
        self.bool(x.is_some());
        self.f64(x.unwrap_or(0.0));
    }

    /// A list of floats: its length (u64), then each value.
    pub fn f64s(&mut self, xs: &[f64]) {
        self.u64(xs.len() as u64);
        for &x in xs {
            self.f64(x);
        }
    }

    /// A byte string: its length (u32), then the bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        let n = u32::try_from(b.len()).expect("a byte string in an FMU state is shorter than 4 GiB");
        self.u32(n);
        self.out.extend_from_slice(b);
    }

    /// Bytes as they are (a block framed by the caller).
    pub fn raw(&mut self, b: &[u8]) {
        self.out.extend_from_slice(b);
    }
}

/// Why bytes could not be read: what was expected at which offset.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateError {
    message: String,
}

impl StateError {
    /// An error with this message (for a model's own checks of the values it read).
    pub fn new(message: impl Into<String>) -> Self {
        StateError { message: message.into() }
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for StateError {}

/// A model's state that cannot be read: fmi2Error (the instance keeps its own state).
impl From<StateError> for ModelError {
    fn from(e: StateError) -> Self {
        ModelError::error(format!("model state payload: {e}"))
    }
}

/// Reads values in the order a [`StateWriter`] wrote them; each read names what it reads, for
/// the error.
pub struct StateReader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> StateReader<'a> {
    /// A reader at the start of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        StateReader { bytes, pos: 0 }
    }

    /// A reader at offset `pos` of `bytes` (offsets in errors count from the start of `bytes`).
    pub(crate) fn at(bytes: &'a [u8], pos: usize) -> Self {
        StateReader { bytes, pos: pos.min(bytes.len()) }
    }

    /// The offset of the next byte.
    pub fn position(&self) -> usize {
        self.pos
    }

    /// The bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    /// The next `n` bytes.
    pub fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], StateError> {
        match self.pos.checked_add(n) {
            Some(end) if end <= self.bytes.len() => {
                let s = &self.bytes[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            _ => Err(StateError::new(format!(
                "truncated: the data ends while reading {what} (offset {}, {n} bytes needed, {} left)",
                self.pos,
                self.remaining()
            ))),
        }
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], StateError> {
        Ok(self.take(N, what)?.try_into().expect("take returned N bytes"))
    }

    /// One byte.
    pub fn u8(&mut self, what: &str) -> Result<u8, StateError> {
        Ok(self.array::<1>(what)?[0])
    }

    /// A flag: a byte that must be 0 or 1.
    pub fn bool(&mut self, what: &str) -> Result<bool, StateError> {
        let at = self.pos;
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            x => Err(StateError::new(format!("invalid {what}: {x} (0 or 1 expected) at offset {at}"))),
        }
    }

    /// Four bytes.
    pub fn u32(&mut self, what: &str) -> Result<u32, StateError> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    /// Four bytes.
    pub fn i32(&mut self, what: &str) -> Result<i32, StateError> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }

    /// Eight bytes.
    pub fn u64(&mut self, what: &str) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }

    /// Eight bytes: a bit pattern.
    pub fn f64(&mut self, what: &str) -> Result<f64, StateError> {
        Ok(f64::from_bits(self.u64(what)?))
    }

    /// What [`StateWriter::opt_f64`] wrote.
    pub fn opt_f64(&mut self, what: &str) -> Result<Option<f64>, StateError> {
        let some = self.bool(what)?;
        let x = self.f64(what)?;
        Ok(some.then_some(x))
    }

    /// What [`StateWriter::f64s`] wrote; the length must fit in the bytes left.
    pub fn f64s(&mut self, what: &str) -> Result<Vec<f64>, StateError> {
        let at = self.pos;
        let n = self.u64(what)?;
        if n > (self.remaining() / 8) as u64 {
            return Err(StateError::new(format!(
                "truncated: {n} values of {what} announced at offset {at}, the {} bytes left hold at most {}",
                self.remaining(),
                self.remaining() / 8
            )));
        }
        (0..n).map(|_| self.f64(what)).collect()
    }

    /// What [`StateWriter::f64s`] wrote, which must be `expected` values.
    pub fn f64s_exact(&mut self, what: &str, expected: usize) -> Result<Vec<f64>, StateError> {
        let at = self.pos;
        let n = self.u64(what)?;
        if n != expected as u64 {
            return Err(StateError::new(format!("{n} values of {what} at offset {at}, {expected} expected")));
        }
        self.pos = at;
        self.f64s(what)
    }

    /// What [`StateWriter::bytes`] wrote.
    pub fn bytes(&mut self, what: &str) -> Result<&'a [u8], StateError> {
        let n = self.u32(what)? as usize;
        self.take(n, what)
    }

    /// The end: every byte must have been read.
    pub fn finish(self, after: &str) -> Result<(), StateError> {
        match self.remaining() {
            0 => Ok(()),
            n => Err(StateError::new(format!("{n} unexpected bytes after {after} (offset {})", self.pos))),
        }
    }
}

/// [`Model::save_state`] of a model whose own state exists only after
/// `fmi2ExitInitializationMode`: flag 0 for `None` (a fresh model), else flag 1 and what `write`
/// writes of the state.
pub fn save_running<S>(out: &mut Vec<u8>, state: Option<S>, write: impl FnOnce(&mut StateWriter<'_>, S)) {
    let mut w = StateWriter::new(out);
    match state {
        None => w.bool(false),
        Some(s) => {
            w.bool(true);
            write(&mut w, s);
        }
    }
}

/// [`Model::restore_state`] for what [`save_running`] wrote: [`Model::new`] for flag 0, `read`
/// for flag 1 (which reads the state and builds the model from it); every byte must be used.
pub fn restore_running<M: Model>(
    bytes: &[u8],
    read: impl FnOnce(&mut StateReader<'_>) -> Result<M, ModelError>,
) -> Result<M, ModelError> {
    let mut r = StateReader::new(bytes);
    let model = match r.bool("the flag of the model's own state (0 before initialisation, 1 after)")? {
        false => M::new(),
        true => read(&mut r)?,
    };
    r.finish("the model's state")?;
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_bit_for_bit() {
        let mut out = Vec::new();
        let mut w = StateWriter::new(&mut out);
        let nan = f64::from_bits(0x7ff8_dead_beef_0001);
        w.u8(7);
        w.bool(true);
        w.u32(0xdead_beef);
        w.i32(-5);
        w.u64(u64::MAX);
        w.f64(-0.0);
        w.opt_f64(None);
        w.opt_f64(Some(nan));
        w.f64s(&[1.5, f64::INFINITY]);
        w.bytes("é".as_bytes());
        let mut r = StateReader::new(&out);
        assert_eq!(r.u8("a").unwrap(), 7);
        assert!(r.bool("b").unwrap());
        assert_eq!(r.u32("c").unwrap(), 0xdead_beef);
        assert_eq!(r.i32("d").unwrap(), -5);
        assert_eq!(r.u64("e").unwrap(), u64::MAX);
        assert_eq!(r.f64("f").unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(r.opt_f64("g").unwrap(), None);
        assert_eq!(r.opt_f64("h").unwrap().map(f64::to_bits), Some(nan.to_bits()));
        assert_eq!(r.f64s_exact("i", 2).unwrap(), vec![1.5, f64::INFINITY]);
        assert_eq!(r.bytes("j").unwrap(), "é".as_bytes());
        assert_eq!(r.position(), out.len());
        r.finish("the test values").unwrap();
    }

    #[test]
    fn errors_name_what_was_expected_where() {
        let mut out = Vec::new();
        let mut w = StateWriter::new(&mut out);
        w.u8(2);
        w.f64s(&[1.0, 2.0]);
        let mut r = StateReader::new(&out);
        assert_eq!(r.bool("the flag").unwrap_err().message(), "invalid the flag: 2 (0 or 1 expected) at offset 0");
        let e = StateReader::at(&out, 1).f64s_exact("u", 3).unwrap_err();
        assert_eq!(e.message(), "2 values of u at offset 1, 3 expected");
        let e = StateReader::at(&out[..out.len() - 1], 1).f64s("u").unwrap_err();
        assert_eq!(e.message(), "truncated: 2 values of u announced at offset 1, the 15 bytes left hold at most 1");
        let e = StateReader::at(&out, 20).f64("a value").unwrap_err();
        assert_eq!(e.message(), "truncated: the data ends while reading a value (offset 20, 8 bytes needed, 5 left)");
        let mut r = StateReader::at(&out, 1);
        r.f64s("u").unwrap();
        r.finish("u").unwrap();
        let e = StateReader::at(&out, 9).finish("the count").unwrap_err();
        assert_eq!(e.message(), "16 unexpected bytes after the count (offset 9)");
        assert_eq!(
            ModelError::from(e).message(),
            "model state payload: 16 unexpected bytes after the count (offset 9)"
        );
    }

    #[derive(Clone, Debug, PartialEq)]
    struct Two(Option<f64>);

    static DESC: crate::ModelDescription = crate::ModelDescription::new("Two", "Two", &[]);

    impl Model for Two {
        fn description() -> &'static crate::ModelDescription {
            &DESC
        }
        fn new() -> Self {
            Two(None)
        }
        fn exit_initialization_mode(
            &mut self,
            _: &mut crate::Store,
            _: &mut crate::Context<'_>,
        ) -> Result<(), ModelError> {
            Ok(())
        }
        fn update_outputs(&mut self, _: &mut crate::Store, _: &mut crate::Context<'_>) -> Result<(), ModelError> {
            Ok(())
        }
        fn do_step(
            &mut self,
            _: &mut crate::Store,
            _: f64,
            _: f64,
            _: &mut crate::Context<'_>,
        ) -> Result<(), ModelError> {
            Ok(())
        }
        fn save_state(&self, out: &mut Vec<u8>) {
            save_running(out, self.0, |w, x| w.f64(x));
        }
        fn restore_state(_: &crate::Store, b: &[u8], _: &mut crate::Context<'_>) -> Result<Self, ModelError> {
            restore_running(b, |r| Ok(Two(Some(r.f64("x")?))))
        }
    }

    #[test]
    fn the_running_protocol() {
        let restore =
            |b: &[u8]| Two::restore_state(&crate::Store::new(&DESC), b, &mut crate::Context::detached("t", 0.0));
        for m in [Two(None), Two(Some(2.5))] {
            let mut b = Vec::new();
            m.save_state(&mut b);
            assert_eq!(b.len(), if m.0.is_some() { 9 } else { 1 });
            assert_eq!(restore(&b).unwrap(), m);
            b.push(0);
            assert!(restore(&b).unwrap_err().message().contains("1 unexpected bytes after the model's state"));
        }
        assert!(restore(&[2]).unwrap_err().message().contains("invalid the flag of the model's own state"));
        assert!(restore(&[]).unwrap_err().message().contains("truncated"));
        assert!(restore(&[1, 0]).unwrap_err().message().contains("while reading x (offset 1, 8 bytes needed, 1 left)"));
    }
}
