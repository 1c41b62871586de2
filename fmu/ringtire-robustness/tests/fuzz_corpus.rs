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
    let mut total = fuzz::Stats::default();
    for p in &corpus {
        let data = std::fs::read(p).expect("readable");
        total.add(&fuzz::run(&data));
    }
    println!("corpus of {} inputs: {total:?}", corpus.len());
    // The corpus drives the FMU through its statuses, accepted calls and refused misuse both
    // (measured: 548 instances, 326 refused instantiations, 1216 fmi2OK, 531 fmi2Error; the
    // minimums are 80 % of that, so that a harness that stopped calling the FMU fails).
    let [ok, _, _, error, _, pending] = total.statuses;
    assert!(total.instances >= 440 && total.refused_instantiations >= 260, "{total:?}");
    assert!(ok >= 970 && error >= 420 && pending == 0, "{total:?}");
}

#[test]
fn every_crash_the_fuzzer_found_stays_fixed() {
    // (None has been found so far: `fuzz/regressions` holds only its .gitkeep; the loop is
    // ready for the first.)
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
    let mut total = fuzz::Stats::default();
    for _ in 0..300 {
        let n = (next(&mut s) % 600) as usize;
        let data: Vec<u8> = (0..n).map(|_| next(&mut s) as u8).collect();
        total.add(&fuzz::run(&data));
    }
    println!("300 random programs: {total:?}");
    // Measured: 844 instances, 1587 fmi2OK, 4765 fmi2Error, 471 NULL-component rounds; the
    // minimums are 80 % of that.
    let [ok, _, _, error, _, _] = total.statuses;
    assert!(total.instances >= 670 && ok >= 1270 && error >= 3800 && total.null_component_rounds >= 370, "{total:?}");
}
