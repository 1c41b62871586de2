//! Replays fuzz inputs (files or directories given as arguments) through the harness and
//! prints the time each took, slowest last: `cargo run --release -p ringtire-robustness
//! --example replay -- fuzz/corpus/fmi_calls`.

use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let mut files: Vec<PathBuf> = Vec::new();
    for a in std::env::args().skip(1) {
        let p = PathBuf::from(a);
        if p.is_dir() {
            files.extend(std::fs::read_dir(&p).expect("readable directory").map(|e| e.expect("entry").path()));
        } else {
            files.push(p);
        }
    }
    let mut times = Vec::new();
    let t0 = Instant::now();
    for f in &files {
        let data = std::fs::read(f).expect("readable file");
        let t = Instant::now();
        ringtire_robustness::fuzz::run(&data);
        times.push((t.elapsed().as_secs_f64(), f.clone()));
    }
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (t, f) in times.iter().rev().take(5).rev() {
        println!("{:10.3} ms  {}", t * 1e3, f.display());
    }
    let total = t0.elapsed().as_secs_f64();
    println!(
        "{} inputs in {total:.3} s: {:.3} ms each on average",
        files.len(),
        1e3 * total / files.len().max(1) as f64
    );
}
