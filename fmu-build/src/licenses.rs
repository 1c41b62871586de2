//! The licenses packaged into each FMU under `documentation/licenses/`: RingTire's own
//! (`LICENSE-MIT`, `LICENSE-APACHE`, the workspace root's files) and `THIRD-PARTY.md`, the notices
//! of every crate compiled into the FMU's shared library.
//!
//! The crate list comes from `cargo metadata` at packaging time: the resolved graph of normal
//! dependencies (no build or dev dependencies) reachable from the `cdylib` package, for the
//! FMU's platform. The output is deterministic: crates sorted by name and version, license files
//! by name, no timestamps and no paths.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use serde_json::Value;

use crate::FmuSpec;

/// RingTire's MIT license (the workspace root's `LICENSE-MIT`).
pub const LICENSE_MIT: &str = include_str!("../../LICENSE-MIT");
/// RingTire's Apache-2.0 license (the workspace root's `LICENSE-APACHE`).
pub const LICENSE_APACHE: &str = include_str!("../../LICENSE-APACHE");

/// The platform of the FMU's binary (`binaries/linux64`).
pub const TARGET: &str = "x86_64-unknown-linux-gnu";

/// Where the licenses live inside the FMU.
pub const LICENSES_DIR: &str = "documentation/licenses";

/// The name prefixes (case-insensitive) of the files of a crate's source directory that hold its
/// license, copyright or notice texts.
const NOTICE_PREFIXES: [&str; 6] = ["LICENSE", "LICENCE", "COPYING", "COPYRIGHT", "NOTICE", "UNLICENSE"];

/// One crate compiled for the shared library.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EmbeddedCrate {
    pub name: String,
    pub version: String,
    /// The SPDX license expression of its manifest (`None` when it only names a license file).
    pub license: Option<String>,
    /// The manifest's `license-file`, by file name.
    pub license_file: Option<String>,
    /// `crates.io`, a registry or git URL, or `local path`.
    pub source: String,
    pub repository: Option<String>,
    /// A member of this workspace (RingTire's own code, under RingTire's licenses).
    pub workspace_member: bool,
    /// A procedural macro, or a crate only such macros depend on: it runs inside the compiler and
    /// its code is not linked into the shared library.
    pub compile_time_only: bool,
    /// The license, copyright and notice files the crate ships: (file name, text), by name.
    pub files: Vec<(String, String)>,
}

/// Runs `cargo metadata --format-version 1 --filter-platform x86_64-unknown-linux-gnu` in the
/// workspace.
pub fn cargo_metadata() -> Result<Value, String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .current_dir(crate::workspace_root())
        .args(["metadata", "--format-version", "1", "--filter-platform", TARGET])
        .output()
        .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "cargo metadata failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        ));
    }
    serde_json::from_slice(&output.stdout).map_err(|e| format!("cargo metadata output: {e}"))
}

fn str_field<'a>(v: &'a Value, key: &str) -> Option<&'a str> {
    v.get(key).and_then(Value::as_str)
}

fn is_proc_macro(package: &Value) -> bool {
    package["targets"]
        .as_array()
        .is_some_and(|ts| ts.iter().any(|t| t["kind"].as_array().is_some_and(|k| k.iter().any(|k| k == "proc-macro"))))
}

/// The ids of the normal dependencies of the resolve node `node`.
fn normal_deps(node: &Value) -> impl Iterator<Item = &str> {
    node["deps"].as_array().into_iter().flatten().filter_map(|d| {
        let normal = d["dep_kinds"].as_array().is_some_and(|ks| ks.iter().any(|k| k["kind"].is_null()));
        if normal { str_field(d, "pkg") } else { None }
    })
}

/// Every package id reachable from `root` through normal dependencies; with `stop_at_proc_macros`,
/// without walking into the dependencies of procedural macros (they are built for the host).
fn reachable<'a>(
    root: &'a str,
    nodes: &BTreeMap<&'a str, &'a Value>,
    packages: &BTreeMap<&'a str, &'a Value>,
    stop_at_proc_macros: bool,
) -> Result<BTreeSet<&'a str>, String> {
    let mut seen = BTreeSet::new();
    let mut stack = vec![root];
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        let package = packages.get(id).ok_or_else(|| format!("cargo metadata: no package {id}"))?;
        if stop_at_proc_macros && id != root && is_proc_macro(package) {
            continue;
        }
        let node = nodes.get(id).ok_or_else(|| format!("cargo metadata: {id} is not in the resolved graph"))?;
        stack.extend(normal_deps(node));
    }
    Ok(seen)
}

fn describe_source(source: Option<&str>) -> String {
    match source {
        None => "local path".into(),
        Some("registry+https://github.com/rust-lang/crates.io-index") | Some("sparse+https://index.crates.io/") => {
            "crates.io".into()
        }
        Some(s) => {
            // `git+URL?rev#commit`, `registry+URL`, `sparse+URL`: the URL, without the query.
            let url = s.split_once('+').map_or(s, |(_, rest)| rest);
            url.split(['?', '#']).next().unwrap_or(url).to_string()
        }
    }
}

/// The license, copyright and notice files in `dir` (and the manifest's `license-file`), sorted
/// by name.
fn notice_files(dir: &Path, license_file: Option<&str>) -> Result<Vec<(String, String)>, String> {
    let mut files = BTreeMap::new();
    let entries = std::fs::read_dir(dir).map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
    for entry in entries {
        let entry = entry.map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let upper = name.to_ascii_uppercase();
        if NOTICE_PREFIXES.iter().any(|p| upper.starts_with(p)) && entry.path().is_file() {
            files.insert(name, entry.path());
        }
    }
    if let Some(file) = license_file {
        let path = dir.join(file);
        if path.is_file() {
            let name = path.file_name().map_or_else(|| file.to_string(), |n| n.to_string_lossy().into_owned());
            files.insert(name, path);
        }
    }
    files
        .into_iter()
        .map(|(name, path)| {
            let bytes = std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            Ok((name, String::from_utf8_lossy(&bytes).into_owned()))
        })
        .collect()
}

/// The crates compiled into the shared library of the workspace package `cdylib_package`,
/// according to `metadata` (the output of [`cargo_metadata`]), sorted by name and version.
/// Includes the package itself and the workspace's own crates.
pub fn embedded_crates(metadata: &Value, cdylib_package: &str) -> Result<Vec<EmbeddedCrate>, String> {
    let packages: BTreeMap<&str, &Value> = metadata["packages"]
        .as_array()
        .ok_or("cargo metadata: no packages")?
        .iter()
        .filter_map(|p| Some((str_field(p, "id")?, p)))
        .collect();
    let nodes: BTreeMap<&str, &Value> = metadata["resolve"]["nodes"]
        .as_array()
        .ok_or("cargo metadata: no resolved graph")?
        .iter()
        .filter_map(|n| Some((str_field(n, "id")?, n)))
        .collect();
    let members: BTreeSet<&str> =
        metadata["workspace_members"].as_array().into_iter().flatten().filter_map(Value::as_str).collect();
    let root = members
        .iter()
        .copied()
        .find(|id| packages.get(id).and_then(|p| str_field(p, "name")) == Some(cdylib_package))
        .ok_or_else(|| format!("cargo metadata: no workspace package `{cdylib_package}`"))?;
    let all = reachable(root, &nodes, &packages, false)?;
    let linked = reachable(root, &nodes, &packages, true)?;
    let mut crates = all
        .iter()
        .map(|&id| {
            let p = packages[id];
            let name = str_field(p, "name").ok_or_else(|| format!("cargo metadata: {id} has no name"))?;
            let manifest =
                str_field(p, "manifest_path").ok_or_else(|| format!("cargo metadata: {id} has no manifest"))?;
            let workspace_member = members.contains(id);
            let compile_time_only = is_proc_macro(p) || !linked.contains(id);
            let license_file = str_field(p, "license_file");
            // The workspace's crates are under the root's licenses, packaged next to this list.
            let files = if workspace_member {
                Vec::new()
            } else {
                let dir = Path::new(manifest).parent().ok_or_else(|| format!("{manifest}: no directory"))?;
                notice_files(dir, license_file)?
            };
            Ok(EmbeddedCrate {
                name: name.to_string(),
                version: str_field(p, "version").unwrap_or_default().to_string(),
                license: str_field(p, "license").map(str::to_string),
                license_file: license_file.map(|f| {
                    Path::new(f).file_name().map_or_else(|| f.to_string(), |n| n.to_string_lossy().into_owned())
                }),
                source: describe_source(str_field(p, "source")),
                repository: str_field(p, "repository").map(str::to_string),
                workspace_member,
                compile_time_only,
                files,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    crates.sort_by(|a, b| (&a.name, version_key(&a.version)).cmp(&(&b.name, version_key(&b.version))));
    Ok(crates)
}

/// Orders versions numerically (`0.10` after `0.9`), then textually.
fn version_key(v: &str) -> (Vec<u64>, &str) {
    let core = v.split(['-', '+']).next().unwrap_or(v);
    (core.split('.').map(|x| x.parse().unwrap_or(u64::MAX)).collect(), v)
}

fn license_text(c: &EmbeddedCrate) -> String {
    match (&c.license, &c.license_file) {
        (Some(l), _) => format!("`{l}`"),
        (None, Some(f)) => format!("see `{f}` (the manifest names a license file)"),
        (None, None) => "not declared in the manifest".into(),
    }
}

/// A Markdown code fence longer than any run of backticks in `text`.
fn fence(text: &str) -> String {
    let mut longest = 0;
    let mut run = 0;
    for ch in text.chars() {
        run = if ch == '`' { run + 1 } else { 0 };
        longest = longest.max(run);
    }
    "`".repeat(longest.max(2) + 1)
}

fn crate_section(out: &mut String, c: &EmbeddedCrate) {
    let _ = writeln!(out, "### {} {}\n", c.name, c.version);
    let _ = writeln!(out, "- License: {}", license_text(c));
    let _ = writeln!(out, "- Source: {}", if c.workspace_member { "this workspace" } else { c.source.as_str() });
    if let Some(r) = &c.repository {
        let _ = writeln!(out, "- Repository: <{r}>");
    }
    if c.workspace_member {
        let _ = writeln!(out, "- RingTire's own code: see `LICENSE-MIT` and `LICENSE-APACHE` in this directory.");
    } else if c.files.is_empty() {
        let _ = writeln!(
            out,
            "- The crate ships no license, copyright or notice file; the license is the one its manifest declares."
        );
    } else {
        let names: Vec<String> = c.files.iter().map(|(n, _)| format!("`{n}`")).collect();
        let _ = writeln!(out, "- Files: {}", names.join(", "));
    }
    out.push('\n');
    for (name, text) in &c.files {
        let f = fence(text);
        let _ = writeln!(out, "#### {} {}: {name}\n\n{f}text\n{}\n{f}\n", c.name, c.version, text.trim_end());
    }
}

/// `THIRD-PARTY.md` of the FMU whose shared library is built from `spec.cdylib_package`.
pub fn third_party_notices(spec: &FmuSpec, crates: &[EmbeddedCrate]) -> String {
    let id = spec.description.model_identifier;
    let mut out = String::new();
    let _ = write!(
        out,
        "# Third-party notices of {id}.fmu\n\n\
         The shared library `binaries/linux64/{id}.so` is compiled from the Rust crate `{pkg}`. \
         This file lists every crate of its resolved dependency graph (normal dependencies, platform \
         `{TARGET}`, as `cargo metadata` reports it when the FMU is packaged) with its version, \
         license expression and the license, copyright and notice files the crate ships.\n\n\
         RingTire itself is licensed under MIT OR Apache-2.0, at your option: see `LICENSE-MIT` and \
         `LICENSE-APACHE` in this directory.\n\n\
         ## The Rust standard library\n\n\
         The shared library also contains the Rust standard library (`std`, `core`, `alloc` and their \
         runtime support), licensed under MIT OR Apache-2.0 (<https://github.com/rust-lang/rust>). \
         It is linked dynamically against the system's C library, which is not part of the FMU.\n\n",
        pkg = spec.cdylib_package,
    );
    let _ = writeln!(out, "## Summary\n\n| crate | version | license | in the shared library |\n|---|---|---|---|");
    for c in crates {
        let role = if c.workspace_member {
            "yes (RingTire)"
        } else if c.compile_time_only {
            "no (compile time only)"
        } else {
            "yes"
        };
        let license = c.license.as_deref().or(c.license_file.as_deref()).unwrap_or("?");
        let _ = writeln!(out, "| {} | {} | {} | {role} |", c.name, c.version, license.replace('|', "\\|"));
    }
    // The sections, by (workspace member, compile time only).
    let sections = [
        ("RingTire's own crates", "", (true, false)),
        ("Crates linked into the shared library", "", (false, false)),
        (
            "Crates used at compile time only",
            "Procedural macros and the crates only they depend on: they run inside the compiler \
             while the shared library is built and their code is not linked into it. They are listed \
             for completeness.\n\n",
            (false, true),
        ),
    ];
    for (title, intro, kind) in sections {
        while !out.ends_with("\n\n") {
            out.push('\n');
        }
        let _ = write!(out, "## {title}\n\n{intro}");
        let selected = |c: &&EmbeddedCrate| (c.workspace_member, c.compile_time_only && !c.workspace_member) == kind;
        for c in crates.iter().filter(selected) {
            crate_section(&mut out, c);
        }
    }
    while out.ends_with("\n\n") {
        out.pop();
    }
    out
}

/// The files of `documentation/licenses/` for `spec`: (path inside the FMU, contents), in a
/// fixed order.
pub fn license_entries(spec: &FmuSpec) -> Result<Vec<(String, Vec<u8>)>, String> {
    let crates = embedded_crates(&cargo_metadata()?, spec.cdylib_package)?;
    Ok(vec![
        (format!("{LICENSES_DIR}/LICENSE-MIT"), LICENSE_MIT.as_bytes().to_vec()),
        (format!("{LICENSES_DIR}/LICENSE-APACHE"), LICENSE_APACHE.as_bytes().to_vec()),
        (format!("{LICENSES_DIR}/THIRD-PARTY.md"), third_party_notices(spec, &crates).into_bytes()),
    ])
}
