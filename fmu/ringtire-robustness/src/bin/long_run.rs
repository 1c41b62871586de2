//! `cargo run --release -p ringtire-robustness --bin long-run [-- STEPS]`: the default
//! experiment for STEPS steps (default 10^6, i.e. 100 s of simulated time), see
//! `ringtire_robustness::long_run`. Prints the figures and exits non-zero if a bound is broken.

use std::time::Instant;

fn main() {
    let steps: usize = match std::env::args().nth(1) {
        None => 1_000_000,
        Some(a) => a.parse().unwrap_or_else(|_| {
            eprintln!("long-run: STEPS must be a positive integer, got `{a}`");
            std::process::exit(2)
        }),
    };
    let t0 = Instant::now();
    let r = ringtire_robustness::long_run::run(steps);
    let secs = t0.elapsed().as_secs_f64();
    println!(
        "{} steps (to t = {} s) in {secs:.1} s ({:.2} us per step)",
        r.steps,
        r.end_time,
        1e6 * secs / r.steps as f64
    );
    println!("hub force deviation during the forcing: {:.3} N", r.forced_peak);
    println!("largest |hubFz - load| / load over the last tenth: {:.3e}", r.hub_force_drift);
    println!("vibration energy at the end: {:.3e} J", r.final_energy);
    println!("heap in use after each tenth (bytes): {:?}", r.heap_in_use);
    let growth = r.heap_in_use.last().copied().unwrap_or(0) as i64 - r.heap_in_use.first().copied().unwrap_or(0) as i64;
    println!("heap growth from the first tenth to the end: {growth} bytes");
    let drift_ok = r.hub_force_drift.is_finite() && r.hub_force_drift <= 1e-9;
    if !drift_ok || growth > 0 {
        eprintln!("long-run: a bound is broken (drift <= 1e-9, no heap growth)");
        std::process::exit(1);
    }
}
