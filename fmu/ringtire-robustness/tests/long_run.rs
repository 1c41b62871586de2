//! The long run (`src/long_run.rs`): 10^6 steps of the default experiment, 100 s of simulated
//! time. The hub force returns to the static load within 1e-9 relative after the forcing has
//! died away, the communication points stay accepted over 10^6 accumulated steps, and the heap
//! in use is the same after the first tenth of the run and at its end. Run in its own process
//! (the `long-run` binary) so that no other test's allocations are counted.

use std::process::Command;

#[test]
fn a_million_steps_without_drift_or_memory_growth() {
    let out = Command::new(env!("CARGO_BIN_EXE_long-run"))
        .arg("1000000")
        // Exact heap figures: no thread cache or fast bins holding freed chunks.
        .env("GLIBC_TUNABLES", "glibc.malloc.tcache_count=0:glibc.malloc.mxfast=0")
        .output()
        .expect("run the long-run binary");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    let value = |prefix: &str| -> f64 {
        let line = stdout.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no `{prefix}`"));
        line.rsplit(' ')
            .nth(if line.ends_with("bytes") || line.ends_with(" J") || line.ends_with(" N") { 1 } else { 0 })
            .expect("a value")
            .parse()
            .unwrap_or_else(|e| panic!("{line}: {e}"))
    };
    assert!(value("hub force deviation during the forcing") > 1.0, "the forcing moved the hub force");
    assert!(value("largest |hubFz - load| / load over the last tenth") <= 1e-9);
    assert!(value("vibration energy at the end") < 1e-12, "the vibration has died away");
    assert_eq!(value("heap growth from the first tenth to the end"), 0.0);
    assert!(stdout.starts_with("1000000 steps (to t = 100.0"), "{stdout}");
}
