//! The licenses packaged in `documentation/licenses/` of both FMUs: RingTire's own license files,
//! byte for byte the workspace root's, and `THIRD-PARTY.md`, the notices of every crate compiled
//! into the shared library, checked against an independent `cargo tree` of the `cdylib`.
//!
//! Build the FMUs first: `cargo run -p fmu-build --release`.

use std::collections::BTreeSet;
use std::io::Read;
use std::process::Command;

use fmu_build::licenses::{LICENSES_DIR, TARGET};

fn open_fmu(id: &str) -> zip::ZipArchive<std::fs::File> {
    let path = fmu_build::target_dir().join("fmu").join(format!("{id}.fmu"));
    assert!(path.is_file(), "{} not found: run `cargo run -p fmu-build --release` first", path.display());
    zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn entry<R: std::io::Read + std::io::Seek>(zip: &mut zip::ZipArchive<R>, name: &str) -> Vec<u8> {
    let mut bytes = Vec::new();
    zip.by_name(name).unwrap_or_else(|e| panic!("{name}: {e}")).read_to_end(&mut bytes).unwrap();
    bytes
}

fn root_file(name: &str) -> Vec<u8> {
    let path = fmu_build::workspace_root().join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The crates of `package`'s normal dependency graph for the FMU's platform, as `cargo tree`
/// reports them (independently of `cargo metadata`): (name, version, license expression).
fn cargo_tree(package: &str) -> BTreeSet<(String, String, String)> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .current_dir(fmu_build::workspace_root())
        .args(["tree", "-p", package, "-e", "normal", "--target", TARGET, "--prefix", "none", "--format", "{p}|{l}"])
        .output()
        .expect("cargo tree runs");
    assert!(output.status.success(), "cargo tree: {}", String::from_utf8_lossy(&output.stderr));
    let crates: BTreeSet<_> = String::from_utf8(output.stdout)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            // `name vX.Y.Z [(path)] [(proc-macro)]|license [(*)]`
            let (package, license) = line.split_once('|').unwrap_or_else(|| panic!("cargo tree line `{line}`"));
            let mut words = package.split_whitespace();
            let name = words.next().unwrap().to_string();
            let version = words.next().and_then(|v| v.strip_prefix('v')).expect("a version").to_string();
            (name, version, license.trim_end_matches("(*)").trim().to_string())
        })
        .collect();
    assert!(crates.len() > 10, "cargo tree of {package}: {crates:?}");
    crates
}

#[test]
fn the_root_license_files_are_the_standard_texts() {
    let mit = String::from_utf8(root_file("LICENSE-MIT")).unwrap();
    assert!(mit.starts_with("MIT License\n\nCopyright (c) 2026 RingTire developers\n\nPermission is hereby granted"));
    assert!(mit.contains("THE SOFTWARE IS PROVIDED \"AS IS\", WITHOUT WARRANTY OF ANY KIND"));
    let apache = String::from_utf8(root_file("LICENSE-APACHE")).unwrap();
    for needle in [
        "Apache License",
        "Version 2.0, January 2004",
        "TERMS AND CONDITIONS FOR USE, REPRODUCTION, AND DISTRIBUTION",
        "9. Accepting Warranty or Additional Liability.",
        "END OF TERMS AND CONDITIONS",
        "APPENDIX: How to apply the Apache License to your work.",
    ] {
        assert!(apache.contains(needle), "LICENSE-APACHE lacks `{needle}`");
    }
    // What fmu-build embeds is what the root holds.
    assert_eq!(fmu_build::licenses::LICENSE_MIT.as_bytes(), mit.as_bytes());
    assert_eq!(fmu_build::licenses::LICENSE_APACHE.as_bytes(), apache.as_bytes());
}

#[test]
fn both_fmus_carry_the_licenses_and_the_notices_of_every_embedded_crate() {
    let root = fmu_build::workspace_root();
    let home = std::env::var("HOME").unwrap_or_default();
    for spec in fmu_build::all() {
        let id = spec.description.model_identifier;
        let mut zip = open_fmu(id);
        let in_dir: BTreeSet<String> =
            zip.file_names().filter_map(|n| n.strip_prefix(&format!("{LICENSES_DIR}/")).map(str::to_string)).collect();
        let expected: BTreeSet<String> =
            ["LICENSE-APACHE", "LICENSE-MIT", "THIRD-PARTY.md"].into_iter().map(str::to_string).collect();
        assert_eq!(in_dir, expected, "{id}.fmu: {LICENSES_DIR}/");
        for name in ["LICENSE-MIT", "LICENSE-APACHE"] {
            assert!(entry(&mut zip, &format!("{LICENSES_DIR}/{name}")) == root_file(name), "{id}.fmu: {name}");
        }
        let notices = String::from_utf8(entry(&mut zip, &format!("{LICENSES_DIR}/THIRD-PARTY.md"))).unwrap();
        assert!(notices.contains("Rust standard library") && notices.contains("MIT OR Apache-2.0"), "{id}: std");

        // Every crate of the cdylib's graph has its section, with its version and license.
        let tree = cargo_tree(spec.cdylib_package);
        for (name, version, license) in &tree {
            let section = format!("\n### {name} {version}\n\n- License: `{license}`\n");
            assert!(notices.contains(&section), "{id}.fmu: THIRD-PARTY.md lacks `{}`", section.trim());
            assert!(notices.contains(&format!("\n| {name} | {version} | {license} | ")), "{id}: summary row of {name}");
        }
        // The solver both models use, with the notices it ships (the Eigen-derived code's MPL-2.0).
        let faer = tree.iter().find(|(n, ..)| n == "faer").unwrap_or_else(|| panic!("{id} embeds faer"));
        assert_eq!(faer.2, "MIT");
        let faer_section = format!("### faer {}\n\n- License: `MIT`\n", faer.1);
        let start = notices.find(&faer_section).unwrap();
        let end = notices[start + 4..].find("\n### ").map_or(notices.len(), |e| start + 4 + e);
        assert!(notices[start..end].contains("Mozilla Public License"), "{id}: faer's COPYING.EIGEN.MPL2");
        // A crate's own license files are quoted: libc ships both of its licenses.
        let libc = &notices[notices.find("\n### libc ").expect("libc is listed")..];
        assert!(libc.contains(": LICENSE-APACHE\n") && libc.contains(": LICENSE-MIT\n"));

        // Reproducible: no paths of this machine.
        assert!(!notices.contains(root.to_str().unwrap()), "{id}: workspace path in THIRD-PARTY.md");
        assert!(!notices.contains("registry/src"), "{id}: registry path in THIRD-PARTY.md");
        if home.len() > 1 {
            assert!(!notices.contains(&home), "{id}: home directory in THIRD-PARTY.md");
        }
        // Up to date with the dependency graph of today.
        let metadata = fmu_build::licenses::cargo_metadata().unwrap();
        let crates = fmu_build::licenses::embedded_crates(&metadata, spec.cdylib_package).unwrap();
        assert!(
            notices == fmu_build::licenses::third_party_notices(&spec, &crates),
            "{id}.fmu is stale: run `cargo run -p fmu-build --release`"
        );

        let html = String::from_utf8(entry(&mut zip, "documentation/index.html")).unwrap();
        for file in ["LICENSE-MIT", "LICENSE-APACHE", "THIRD-PARTY.md"] {
            assert!(html.contains(&format!("<a href=\"licenses/{file}\">")), "{id}: index.html links {file}");
        }
    }
}

#[test]
fn the_crate_list_follows_the_resolved_graph() {
    let metadata = fmu_build::licenses::cargo_metadata().unwrap();
    for spec in fmu_build::all() {
        let crates = fmu_build::licenses::embedded_crates(&metadata, spec.cdylib_package).unwrap();
        let find = |name: &str| crates.iter().find(|c| c.name == name);
        let me = find(spec.cdylib_package).expect("the cdylib itself");
        assert!(me.workspace_member && !me.compile_time_only && me.files.is_empty());
        let faer = find("faer").expect("faer");
        assert!(!faer.workspace_member && !faer.compile_time_only && faer.license.as_deref() == Some("MIT"));
        assert!(faer.files.iter().any(|(n, _)| n.starts_with("COPYING")), "faer's notices: {:?}", faer.files);
        // serde's derive macro runs in the compiler: listed, but not as linked code.
        assert!(find("serde").is_some_and(|c| !c.compile_time_only));
        assert!(find("serde_derive").is_some_and(|c| c.compile_time_only));
        assert!(find("syn").is_some_and(|c| c.compile_time_only));
        // Neither build nor dev dependencies: fmu-build and the test tools are not in the library.
        for absent in ["fmu-build", "zip", "serde_json", "criterion", "fmi", "fmi-schema", "png"] {
            assert!(find(absent).is_none(), "{absent} is not compiled into {}", spec.cdylib_package);
        }
        let keys: Vec<(&str, &str)> = crates.iter().map(|c| (c.name.as_str(), c.version.as_str())).collect();
        let mut sorted = keys.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(keys, sorted, "sorted by name, each crate once");
    }
    // The other model is not in RingTire's library.
    let ringtire = fmu_build::licenses::embedded_crates(&metadata, "ringtire-cdylib").unwrap();
    assert!(ringtire.iter().all(|c| c.name != "quarter-car-fmu"));
}

#[test]
fn packaging_with_the_licenses_is_deterministic() {
    let base = std::env::temp_dir().join(format!("fmu-build-licenses-{}", std::process::id()));
    let lib = base.join("libfake.so");
    std::fs::create_dir_all(&base).unwrap();
    std::fs::write(&lib, b"not really a shared library").unwrap();
    let spec = fmu_build::quarter_car();
    let a = std::fs::read(fmu_build::write_fmu(&spec, &lib, &base.join("a")).unwrap()).unwrap();
    let b = std::fs::read(fmu_build::write_fmu(&spec, &lib, &base.join("b")).unwrap()).unwrap();
    assert!(a == b, "two packagings give the same bytes");
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(a)).unwrap();
    assert_eq!(entry(&mut zip, &format!("{LICENSES_DIR}/LICENSE-MIT")), root_file("LICENSE-MIT"));
    let _ = std::fs::remove_dir_all(&base);
}
