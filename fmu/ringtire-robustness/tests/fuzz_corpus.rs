//! Replays the fuzz corpus (`fuzz/corpus/fmi_calls`) and every crash the fuzzer found
//! (`fuzz/regressions`) through the harness, plus inputs from a fixed pseudo-random generator,
//! on the stable toolchain: each must keep every promise the harness checks.

use std::path::PathBuf;

use ringtire_robustness::fuzz;

fn files(dir: &str) -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fuzz").join(dir);
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != ".gitkeep" && n != "README.md"))
        .collect();
    v.sort();
    v
}

#[test]
fn the_checked_in_corpus_keeps_every_promise() {
    let corpus = files("corpus/fmi_calls");
    assert!(corpus.len() >= 20, "the corpus has only {} inputs: it was not checked in", corpus.len());
    for p in corpus {
        let data = std::fs::read(&p).expect("readable");
        fuzz::run(&data);
    }
}

#[test]
fn every_crash_the_fuzzer_found_stays_fixed() {
    for p in files("regressions") {
        let data = std::fs::read(&p).expect("readable");
        let r = std::panic::catch_unwind(|| fuzz::run(&data));
        assert!(r.is_ok(), "regression {} fails again", p.display());
    }
}

/// xorshift64*: a fixed, portable sequence.
fn next(s: &mut u64) -> u64 {
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    s.wrapping_mul(0x2545_f491_4f6c_dd1d)
}

#[test]
fn random_call_programs_keep_every_promise() {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    for _ in 0..300 {
        let n = (next(&mut s) % 600) as usize;
        let data: Vec<u8> = (0..n).map(|_| next(&mut s) as u8).collect();
        fuzz::run(&data);
    }
}
