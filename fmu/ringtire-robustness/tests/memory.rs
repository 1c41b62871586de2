//! Memory: `c/driver.c`, compiled here with the system C compiler, loads the shipped
//! `RingTire.so` (unpacked from `target/fmu/RingTire.fmu`) with dlopen as a simulator does and
//! runs 1000 instantiate/initialise/step/free cycles, 1000 FMU-state get/serialise/deserialise/
//! set/free cycles and the error paths.
//!
//! - natively: the heap in use (glibc mallinfo2) returns exactly to its level before, after
//!   every phase; memory per instance is linear in the number of nodes;
//! - under `valgrind --leak-check=full`: 0 errors, 0 bytes definitely or indirectly lost.
//!
//! Build the FMU first: `cargo run -p fmu-build --release` (scripts/test does).

use std::path::{Path, PathBuf};
use std::process::Command;

fn shipped_so(dir: &Path) -> PathBuf {
    let fmu = fmu_build::target_dir().join("fmu").join("RingTire.fmu");
    assert!(fmu.is_file(), "{} not found: run `cargo run -p fmu-build --release` first", fmu.display());
    let unpacked = fmi2_importer::unpack(&fmu, &dir.join("RingTire")).expect("unpack the FMU");
    let xml = unpacked.model_description;
    assert!(xml.contains(&ringtire_fmu::DESCRIPTION.guid()), "{} is stale: rebuild it with fmu-build", fmu.display());
    unpacked.library
}

fn driver(dir: &Path) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("c/driver.c");
    let exe = dir.join("driver");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(&cc)
        .args(["-std=c11", "-O1", "-g", "-Wall", "-Wextra", "-Werror", "-o"])
        .arg(&exe)
        .arg(&src)
        .args(["-ldl", "-lm"])
        .output()
        .unwrap_or_else(|e| panic!("running the C compiler `{cc}`: {e}"));
    assert!(out.status.success(), "compiling the driver: {}", String::from_utf8_lossy(&out.stderr));
    exe
}

fn setup(name: &str) -> (PathBuf, PathBuf) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    (shipped_so(&dir), driver(&dir))
}

/// The `heap <what> <bytes>` lines of the driver's output.
fn heap(stdout: &str, what: &str) -> usize {
    stdout
        .lines()
        .find_map(|l| l.strip_prefix(&format!("heap {what} ")))
        .unwrap_or_else(|| panic!("no `heap {what}` in {stdout}"))
        .trim()
        .parse()
        .expect("a byte count")
}

#[test]
fn heap_returns_to_its_level_and_grows_linearly_with_the_nodes() {
    let (so, exe) = setup("native");
    // Without glibc's thread cache and fast bins, mallinfo2 counts exactly the bytes in use
    // (otherwise cached free chunks count as used).
    let out = Command::new(&exe)
        .env("GLIBC_TUNABLES", "glibc.malloc.tcache_count=0:glibc.malloc.mxfast=0")
        .arg(&so)
        .arg(ringtire_fmu::DESCRIPTION.guid())
        .arg("1000")
        .output()
        .expect("run the driver");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "driver failed: {stdout}{}", String::from_utf8_lossy(&out.stderr));
    println!("{stdout}");
    for phase in ["after-free-single", "after-cycles", "after-states", "after-errors"] {
        assert_eq!(heap(&stdout, phase), 0, "heap still in use {phase}: something is kept after fmi2FreeInstance");
    }
    let (n128, n1024) = (heap(&stdout, "per-instance-128"), heap(&stdout, "per-instance-1024"));
    println!(
        "memory per initialised instance: {:.1} KiB (128 nodes), {:.1} KiB (1024 nodes)",
        n128 as f64 / 1024.0,
        n1024 as f64 / 1024.0
    );
    // Everything the instance holds is banded (block-cyclic) or a vector: O(N) memory, so
    // eight times the nodes take between four and twelve times the memory (fixed parts and
    // allocator rounding account for the slack), and 128 nodes fit in a few hundred KiB.
    let ratio = n1024 as f64 / n128 as f64;
    assert!((4.0..=12.0).contains(&ratio), "memory 1024 / 128 nodes = {ratio}: not linear in N");
    assert!(n128 < 2 << 20, "{n128} bytes for a 128-node instance");
}

#[test]
fn valgrind_finds_no_error_and_no_leak() {
    let (so, exe) = setup("valgrind");
    let out = Command::new("valgrind")
        .args([
            "--leak-check=full",
            "--show-leak-kinds=definite,indirect",
            "--errors-for-leak-kinds=definite,indirect",
            "--error-exitcode=99",
        ])
        .arg(&exe)
        .arg(&so)
        .arg(ringtire_fmu::DESCRIPTION.guid())
        .arg("1000")
        .output()
        .expect("valgrind is installed (scripts/setup-env.sh: need_valgrind)");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let summary: String = stderr
        .lines()
        .filter(|l| {
            l.contains("SUMMARY")
                || l.contains("lost:")
                || l.contains("in use at exit")
                || l.contains("total heap usage")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    println!("{stdout}{summary}");
    assert!(out.status.success(), "driver under valgrind: status {:?}\n{stdout}\n{stderr}", out.status.code());
    assert!(stderr.contains("ERROR SUMMARY: 0 errors"), "{stderr}");
    let no_leak = stderr.contains("All heap blocks were freed")
        || (stderr.contains("definitely lost: 0 bytes") && stderr.contains("indirectly lost: 0 bytes"));
    assert!(no_leak, "{stderr}");
}
