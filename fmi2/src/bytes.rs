//! Little-endian byte encoding helpers for a model's FMU-state payload
//! ([`crate::Model::save_state`] / [`crate::Model::restore_state`]).

/// Appends values to a payload.
#[derive(Debug)]
pub struct ByteWriter<'a> {
    out: &'a mut Vec<u8>,
}

impl<'a> ByteWriter<'a> {
    /// Writes into `out`.
    pub fn new(out: &'a mut Vec<u8>) -> Self {
        ByteWriter { out }
    }

    fn buf(&mut self) -> &mut Vec<u8> {
        self.out
    }

    /// A byte.
    pub fn u8(&mut self, x: u8) -> &mut Self {
        self.buf().push(x);
        self
    }

    /// A u64.
    pub fn u64(&mut self, x: u64) -> &mut Self {
        self.buf().extend_from_slice(&x.to_le_bytes());
        self
    }

    /// An f64 (bit pattern preserved).
    pub fn f64(&mut self, x: f64) -> &mut Self {
        self.buf().extend_from_slice(&x.to_le_bytes());
        self
    }

    /// A length-prefixed slice of f64.
    pub fn f64s(&mut self, xs: &[f64]) -> &mut Self {
        self.u64(xs.len() as u64);
        for &x in xs {
            self.f64(x);
        }
        self
    }
}

/// Reads values back; every error names what was being read.
#[derive(Debug)]
pub struct ByteReader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> ByteReader<'a> {
    /// Reads `bytes` from the start.
    pub fn new(bytes: &'a [u8]) -> Self {
        ByteReader { bytes, pos: 0 }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(format!("truncated while reading {what} (at byte {} of {})", self.pos, self.bytes.len())),
        }
    }

    /// A byte.
    pub fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }

    /// A u64.
    pub fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes")))
    }

    /// An f64.
    pub fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes")))
    }

    /// A length-prefixed slice of f64 whose length must be `expected` (if given) and at most
    /// `max`.
    pub fn f64s(&mut self, what: &str, expected: Option<usize>, max: usize) -> Result<Vec<f64>, String> {
        let n = self.u64(what)?;
        if n > max as u64 || expected.is_some_and(|e| n != e as u64) {
            return Err(match expected {
                Some(e) => format!("{what}: {n} values saved, {e} expected"),
                None => format!("{what}: {n} values saved, at most {max} allowed"),
            });
        }
        (0..n).map(|_| self.f64(what)).collect()
    }

    /// Fails unless every byte was read.
    pub fn finish(&self) -> Result<(), String> {
        if self.pos == self.bytes.len() {
            Ok(())
        } else {
            Err(format!("{} trailing bytes", self.bytes.len() - self.pos))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_errors() {
        let mut buf = Vec::new();
        ByteWriter::new(&mut buf).u8(7).f64(-0.0).f64s(&[1.5, f64::NAN]).u64(42);
        let mut r = ByteReader::new(&buf);
        assert_eq!(r.u8("flag").unwrap(), 7);
        assert_eq!(r.f64("x").unwrap().to_bits(), (-0.0f64).to_bits());
        let v = r.f64s("v", Some(2), 10).unwrap();
        assert_eq!(v[0], 1.5);
        assert!(v[1].is_nan());
        assert_eq!(r.u64("n").unwrap(), 42);
        r.finish().unwrap();
        assert!(ByteReader::new(&buf[..5]).f64("x").unwrap_err().contains("truncated while reading x"));
        let mut r = ByteReader::new(&buf);
        r.u8("flag").unwrap();
        r.f64("x").unwrap();
        assert!(r.f64s("v", Some(3), 10).unwrap_err().contains("3 expected"));
        let r = ByteReader::new(&buf);
        assert!(r.finish().unwrap_err().contains("trailing"));
    }
}
