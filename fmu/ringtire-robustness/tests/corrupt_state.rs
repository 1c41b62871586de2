//! Serialized FMU states that are truncated, bit-flipped (with and without a repaired
//! checksum), of another format version, model or GUID, or plain garbage: fmi2DeSerializeFMUstate
//! returns fmi2Error with a message, never crashes, and the instance stays usable: a state saved
//! before is restored and the run continues bit for bit as it would have.

use fmi2_cs::types::fmi2FMUstate;
use ringtire_fmu::variables::integer as i;
use ringtire_robustness::{Instance, Status, drive, initialised};

const H: f64 = 1e-4;

/// FNV-1a 64, written here independently of the layer's.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

/// Rewrites the trailing checksum so that only the structure is judged.
fn with_checksum(mut b: Vec<u8>) -> Vec<u8> {
    let n = b.len();
    let c = fnv1a(&b[..n - 8]);
    b[n - 8..].copy_from_slice(&c.to_le_bytes());
    b
}

struct Fixture {
    inst: Instance,
    /// A state at step 200, serialized.
    blob: Vec<u8>,
    /// The same state, live in the instance.
    saved: fmi2FMUstate,
    /// The outputs of steps 200..260 from that state.
    continuation: Vec<[u64; 6]>,
}

fn fixture() -> Fixture {
    fixture_with(&[(i::NODES, 24)])
}

fn fixture_with(integers: &[(u32, i32)]) -> Fixture {
    let mut inst = initialised("corrupt", &[], integers).expect("initialise");
    drive(&mut inst, 1, 0.0, H, 200);
    let mut saved = std::ptr::null_mut();
    assert_eq!(inst.get_fmu_state(Some(&mut saved)), Status::Ok);
    let (s, blob) = inst.serialize(&saved);
    assert!(s <= Status::Warning, "serialise: {s:?}");
    let continuation = drive(&mut inst, 1, 200.0 * H, H, 60);
    assert_eq!(inst.set_fmu_state(&saved), Status::Ok);
    Fixture { inst, blob, saved, continuation }
}

impl Fixture {
    /// Deserialises `bytes`: fmi2Error with a message is required when `must_fail`. Then the
    /// saved state is restored and the run must repeat bit for bit.
    fn judge(&mut self, bytes: &[u8], must_fail: bool, case: &str) -> Status {
        let mut slot: fmi2FMUstate = std::ptr::null_mut();
        let s = self.inst.deserialize_raw(Some(bytes), bytes.len(), Some(&mut slot));
        let log = self.inst.take_messages();
        assert!(s != Status::Fatal, "{case}: fmi2Fatal");
        if must_fail {
            assert_eq!(s, Status::Error, "{case}: accepted");
        }
        if s == Status::Error {
            assert!(
                log.iter().any(|m| m.status == Status::Error && m.text.contains("fmi2DeSerializeFMUstate")),
                "{case}: no message: {log:?}"
            );
            assert!(!log.iter().any(|m| m.text.contains("illegal call sequence")), "{case}: {log:?}");
            // Leave the Error state the refusal caused, with the state saved before.
            assert_eq!(self.inst.set_fmu_state(&self.saved), Status::Ok, "{case}: the saved state was lost");
        } else {
            assert_eq!(s, Status::Ok, "{case}");
            // A structurally valid state (a flipped value with a repaired checksum): using it
            // must not crash or report a non-finite output as fmi2OK.
            assert_eq!(self.inst.set_fmu_state(&slot), Status::Ok);
            for k in 0..5 {
                let t = 200.0 * H + k as f64 * H;
                let st = self.inst.do_step(t, H);
                assert!(st != Status::Fatal, "{case}: a step from the altered state: fmi2Fatal");
                if st > Status::Warning {
                    break;
                }
                let (g, y) = self.inst.get_real(&ringtire_robustness::OUTPUTS);
                if g <= Status::Warning {
                    assert!(y.iter().all(|v| v.is_finite()), "{case}: {y:?} reported with {g:?}");
                }
            }
            self.inst.take_messages();
            assert_eq!(self.inst.set_fmu_state(&self.saved), Status::Ok, "{case}: the saved state was lost");
            assert_eq!(self.inst.free_fmu_state(Some(&mut slot)), Status::Ok);
        }
        s
    }

    /// The instance still works: the saved state restores and the run repeats bit for bit.
    fn assert_intact(&mut self, case: &str) {
        assert_eq!(self.inst.set_fmu_state(&self.saved), Status::Ok, "{case}: the saved state was lost");
        let again = drive(&mut self.inst, 1, 200.0 * H, H, 60);
        assert!(again == self.continuation, "{case}: the restored run differs");
        assert_eq!(self.inst.set_fmu_state(&self.saved), Status::Ok);
    }
}

#[test]
fn the_blob_itself_round_trips() {
    let mut f = fixture();
    let blob = f.blob.clone();
    assert_eq!(with_checksum(blob.clone()), blob, "the test's FNV-1a agrees with the layer's");
    assert_eq!(f.judge(&blob, false, "intact"), Status::Ok);
    f.assert_intact("intact");
}

#[test]
fn every_truncation_is_refused() {
    let mut f = fixture();
    let blob = f.blob.clone();
    for n in 0..blob.len() {
        f.judge(&blob[..n], true, &format!("truncated to {n} of {} bytes", blob.len()));
    }
    f.judge(&[blob.clone(), vec![0]].concat(), true, "one trailing byte");
    f.assert_intact("after the truncations");
}

#[test]
fn every_single_bit_flip_is_refused() {
    let mut f = fixture();
    let blob = f.blob.clone();
    for bit in 0..8 * blob.len() {
        let mut b = blob.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        f.judge(&b, true, &format!("bit {bit} flipped"));
    }
    f.assert_intact("after the bit flips");
}

/// With the checksum repaired, a flip reaches the decoder and the model: it may only yield a
/// state that is refused or one that behaves (checked in `judge`), never a crash.
#[test]
fn bit_flips_behind_a_repaired_checksum_never_crash() {
    let mut f = fixture();
    let blob = f.blob.clone();
    let (mut refused, mut accepted) = (0, 0);
    for byte in 0..blob.len() - 8 {
        for bit in [0, 3, 7] {
            let mut b = blob.clone();
            b[byte] ^= 1 << bit;
            match f.judge(&with_checksum(b), false, &format!("byte {byte} bit {bit}, checksum repaired")) {
                Status::Error => refused += 1,
                _ => accepted += 1,
            }
        }
    }
    println!("repaired-checksum flips: {refused} refused, {accepted} accepted as another valid state");
    assert!(refused > 0 && accepted > 0);
    f.assert_intact("after the repaired flips");
}

/// Finds `needle` in `hay`.
fn find(hay: &[u8], needle: &[u8]) -> usize {
    hay.windows(needle.len()).position(|w| w == needle).expect("present")
}

#[test]
fn other_versions_models_and_guids_are_refused_by_name() {
    let mut f = fixture();
    let blob = f.blob.clone();
    let mut cases: Vec<(&str, Vec<u8>, &str)> = Vec::new();
    let mut v = blob.clone();
    let other = fmi2_cs::STATE_FORMAT_VERSION + 1;
    v[8..12].copy_from_slice(&other.to_le_bytes());
    cases.push(("another format version", with_checksum(v), "version"));
    let mut m = blob.clone();
    let at = find(&m, b"RingTire");
    m[at..at + 8].copy_from_slice(b"QuarterC");
    cases.push(("model QuarterC", with_checksum(m), "QuarterC"));
    let mut g = blob.clone();
    let guid = ringtire_fmu::DESCRIPTION.guid();
    let at = find(&g, guid.as_bytes()) + 1;
    g[at] = if g[at] == b'0' { b'1' } else { b'0' };
    cases.push(("another GUID", with_checksum(g), "GUID"));
    // The model payload's version: the u32 before the payload length (u64) and the payload.
    let payload_version_at = {
        // Search backwards for the model state version followed by a plausible length.
        let version = <ringtire_fmu::RingTire as fmi2_cs::Model>::STATE_VERSION;
        let n = blob.len() - 8;
        (0..n - 12)
            .rev()
            .find(|&k| {
                let ver = u32::from_le_bytes(blob[k..k + 4].try_into().expect("4"));
                let len = u64::from_le_bytes(blob[k + 4..k + 12].try_into().expect("8"));
                ver == version && k + 12 + len as usize == n
            })
            .expect("the payload header")
    };
    let mut p = blob.clone();
    p[payload_version_at..payload_version_at + 4].copy_from_slice(&99u32.to_le_bytes());
    cases.push(("model state version 99", with_checksum(p), "version"));
    cases.push(("empty", Vec::new(), "fmi2DeSerializeFMUstate"));
    cases.push(("garbage", (0..blob.len()).map(|k| (k * 37 % 251) as u8).collect(), "fmi2DeSerializeFMUstate"));
    let mut magic = blob.clone();
    magic[0] = b'X';
    cases.push(("wrong magic", with_checksum(magic), "fmi2DeSerializeFMUstate"));
    for (case, bytes, fragment) in cases {
        let mut slot: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(f.inst.deserialize_raw(Some(&bytes), bytes.len(), Some(&mut slot)), Status::Error, "{case}");
        let log = f.inst.take_log();
        assert!(log.contains(fragment), "{case}: `{fragment}` in {log}");
        assert!(!log.contains("illegal call sequence"), "{case}: {log}");
        f.assert_intact(case);
    }
    // NULL bytes with a non-zero size.
    let mut slot: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(f.inst.deserialize_raw(None, 100, Some(&mut slot)), Status::Error);
    assert!(f.inst.take_log().contains("NULL"));
    f.assert_intact("NULL buffer");
}

/// After a refused state the instance is in the Error state, from which fmi2Reset also
/// recovers it.
#[test]
fn reset_after_a_refused_state() {
    let mut f = fixture();
    let mut slot: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(f.inst.deserialize_raw(Some(&f.blob[..10]), 10, Some(&mut slot)), Status::Error);
    ringtire_robustness::assert_recovers(&mut f.inst, 24, "a refused state");
}

/// The footprint on a road fed by the master (contact = 3, road = 8): its state carries the fed
/// road's samples. Every truncation is refused; flips behind a repaired checksum in the samples
/// (every 7th byte of the last 3200, the fed road's end of the payload) are refused or give a
/// state that behaves, never a crash; the saved state still repeats its run bit for bit.
#[test]
fn a_fed_road_state_refuses_truncations_and_survives_repaired_flips() {
    let mut f = fixture_with(&[(i::NODES, 32), (i::CONTACT, 3), (i::ROAD, 8)]);
    let blob = f.blob.clone();
    for n in (0..blob.len()).step_by(3) {
        f.judge(&blob[..n], true, &format!("fed road state truncated to {n} of {} bytes", blob.len()));
    }
    let (mut refused, mut accepted) = (0, 0);
    for byte in (blob.len().saturating_sub(3208)..blob.len() - 8).step_by(7) {
        let mut b = blob.clone();
        b[byte] ^= 1 << 6;
        match f.judge(&with_checksum(b), false, &format!("fed road state, byte {byte} bit 6, checksum repaired")) {
            Status::Error => refused += 1,
            _ => accepted += 1,
        }
    }
    println!("fed road state, repaired-checksum flips: {refused} refused, {accepted} accepted");
    assert!(refused + accepted > 400);
    f.assert_intact("fed road state, after the corruptions");
}
