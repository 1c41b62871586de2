//! Packaging of the FMUs: build each model's shared library in release, generate its
//! `modelDescription.xml` and documentation from the model's variable table, and zip the
//! `.fmu` (deterministically: fixed timestamps and file order).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmi2_cs::{Causality, ModelDescription, ScalarVariable, VarType, model_description_xml};

pub mod docs;
pub mod licenses;
pub use docs::DocFigure;

/// What it takes to package one FMU.
pub struct FmuSpec {
    pub description: &'static ModelDescription,
    /// The workspace package of the `cdylib` exporting the C API, and its library name.
    pub cdylib_package: &'static str,
    pub cdylib_name: &'static str,
    /// The model's prose for `documentation/index.html` (an HTML fragment).
    pub documentation: &'static str,
    /// Where the checked-in model description lives, relative to the workspace root.
    pub checked_in_description: &'static str,
    /// Pictures drawn at packaging time into `documentation/` and shown by `index.html`.
    pub figures: &'static [DocFigure],
    /// Files of `resources/` (name, contents), made at packaging time.
    pub resources: fn() -> Resources,
}

/// The files of `resources/`: (name, contents).
pub type Resources = Result<Vec<(&'static str, String)>, String>;

fn no_resources() -> Resources {
    Ok(Vec::new())
}

/// RingTire's sample roads (`roadFile = "cleat-road.crg"`, `"iso8608-class-b.crg"`).
fn sample_roads() -> Resources {
    ringtire_road::samples::files().map_err(|e| format!("sample roads: {e}"))
}

/// The RingTire FMU.
pub fn ringtire() -> FmuSpec {
    FmuSpec {
        description: &ringtire_fmu::DESCRIPTION,
        cdylib_package: "ringtire-cdylib",
        cdylib_name: "ringtire_cdylib",
        documentation: ringtire_fmu::documentation::PROSE,
        checked_in_description: "modelDescription/modelDescription.xml",
        figures: &DocFigure::ALL,
        resources: sample_roads,
    }
}

/// The QuarterCar FMU, a co-simulation partner for RingTire.
pub fn quarter_car() -> FmuSpec {
    FmuSpec {
        description: &quarter_car_fmu::DESCRIPTION,
        cdylib_package: "quarter-car-cdylib",
        cdylib_name: "quarter_car_cdylib",
        documentation: quarter_car_fmu::documentation::PROSE,
        checked_in_description: "modelDescription/QuarterCar/modelDescription.xml",
        figures: &[],
        resources: no_resources,
    }
}

/// Every FMU of the workspace.
pub fn all() -> Vec<FmuSpec> {
    vec![ringtire(), quarter_car()]
}

/// The workspace root (the parent of this crate).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("fmu-build lives in the workspace").to_path_buf()
}

/// Cargo's target directory: `$CARGO_TARGET_DIR` or `<workspace>/target`.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| workspace_root().join("target"))
}

/// The generated model description, after validating the variable table.
pub fn model_description(spec: &FmuSpec) -> Result<String, String> {
    spec.description.validate().map_err(|e| format!("{} variable table: {e}", spec.description.model_identifier))?;
    Ok(model_description_xml(spec.description))
}

/// The cargo profile of the FMU libraries (release without debug information).
pub const PROFILE: &str = "fmu-release";

/// Builds the shared libraries of `specs` in release (one cargo invocation) and returns their
/// paths in the same order: with the host's linker, or, for `glibc` = Some("2.17") (a version
/// major.minor), with `cargo zigbuild` against that glibc's symbol versions (cargo-zigbuild and
/// zig on PATH: scripts/build-fmu puts them there).
pub fn build_libraries(specs: &[FmuSpec], glibc: Option<&str>) -> Result<Vec<PathBuf>, String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(workspace_root());
    let dir = match glibc {
        None => {
            cmd.args(["build", "--profile", PROFILE]);
            target_dir().join(PROFILE)
        }
        Some(v) => {
            let valid = v.split_once('.').is_some_and(|(a, b)| {
                !a.is_empty() && !b.is_empty() && a.bytes().chain(b.bytes()).all(|c| c.is_ascii_digit())
            });
            if !valid {
                return Err(format!("--glibc {v}: expected a glibc version major.minor, e.g. 2.17"));
            }
            let triple = "x86_64-unknown-linux-gnu";
            cmd.args(["zigbuild", "--profile", PROFILE, "--target", &format!("{triple}.{v}")]);
            target_dir().join(triple).join(PROFILE)
        }
    };
    for s in specs {
        cmd.args(["-p", s.cdylib_package]);
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(match glibc {
            None => format!("cargo build of the FMU libraries failed ({status})"),
            Some(_) => format!(
                "cargo zigbuild of the FMU libraries failed ({status}); cargo-zigbuild and zig must be on PATH \
                 (scripts/build-fmu installs them into .venv and runs this)"
            ),
        });
    }
    specs
        .iter()
        .map(|s| {
            let lib = dir.join(format!("lib{}.so", s.cdylib_name));
            if lib.is_file() { Ok(lib) } else { Err(format!("{} was not built", lib.display())) }
        })
        .collect()
}

/// The Rust toolchain that builds the win64 binaries: Debian's `rustc-web` and `cargo-web` (1.96,
/// with `rust-web-src`, the standard library's source that `-Zbuild-std` compiles for the
/// target), linked by `x86_64-w64-mingw32-gcc` (`gcc-mingw-w64-x86-64`); the rustup toolchain has
/// no standard library for x86_64-pc-windows-gnu. `RINGTIRE_WIN64_CARGO` and
/// `RINGTIRE_WIN64_RUSTC` name others.
pub const WIN64_CARGO: &str = "/usr/bin/cargo";
pub const WIN64_RUSTC: &str = "/usr/bin/rustc";

/// Builds the win64 DLLs of `specs` (x86_64-pc-windows-gnu, the standard library built from
/// source, into `target/win64/`) and returns their paths in the same order.
pub fn build_win64_libraries(specs: &[FmuSpec]) -> Result<Vec<PathBuf>, String> {
    let cargo = std::env::var_os("RINGTIRE_WIN64_CARGO").unwrap_or_else(|| WIN64_CARGO.into());
    let rustc = std::env::var_os("RINGTIRE_WIN64_RUSTC").unwrap_or_else(|| WIN64_RUSTC.into());
    let triple = "x86_64-pc-windows-gnu";
    let dir = target_dir().join("win64");
    // dlltool names the standard library's import stubs after rustc's random temporary folder
    // unless run through this wrapper (see its comment): another DLL every build otherwise.
    let dlltool = workspace_root().join("fmu-build").join("dlltool-stable-names");
    let dlltool = dlltool
        .to_str()
        .filter(|p| !p.contains(char::is_whitespace))
        .ok_or_else(|| format!("{}: the win64 build needs a checkout path without spaces", dlltool.display()))?
        .to_owned();
    let mut cmd = Command::new(&cargo);
    cmd.current_dir(workspace_root())
        .env_remove("RUSTUP_TOOLCHAIN")
        .env_remove("CARGO")
        .env("RUSTC", &rustc)
        .env("RUSTC_BOOTSTRAP", "1")
        .env("CARGO_TARGET_DIR", &dir)
        .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", "x86_64-w64-mingw32-gcc")
        // GNU ld writes the link time into the PE header and the export directory unless told
        // not to: without it the same sources give a different DLL (and .fmu) every build.
        .env(
            "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS",
            format!("-C link-arg=-Wl,--no-insert-timestamp -C dlltool={dlltool}"),
        )
        .args(["build", "-Zbuild-std=std,panic_abort", "--target", triple, "--profile", PROFILE]);
    for s in specs {
        cmd.args(["-p", s.cdylib_package]);
    }
    let status = cmd.status().map_err(|e| format!("cannot run {}: {e}", cargo.to_string_lossy()))?;
    if !status.success() {
        return Err(format!(
            "the win64 build failed ({status}): it needs {} and {} (Debian's cargo-web, rustc-web with rust-web-src) and \
             x86_64-w64-mingw32-gcc (gcc-mingw-w64-x86-64); scripts/build-fmu --platforms linux64,win64 installs them",
            cargo.to_string_lossy(),
            rustc.to_string_lossy()
        ));
    }
    specs
        .iter()
        .map(|s| {
            let lib = dir.join(triple).join(PROFILE).join(format!("{}.dll", s.cdylib_name));
            if lib.is_file() { Ok(lib) } else { Err(format!("{} was not built", lib.display())) }
        })
        .collect()
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map(|v| format!("{v}")).unwrap_or_default()
}

fn variable_row(desc: &ModelDescription, v: &ScalarVariable) -> String {
    let (kind, start, range) = match v.kind {
        VarType::Real { start, .. } => {
            let (lo, hi) = desc.effective_real_bounds(v);
            let range = if lo.is_some() || hi.is_some() {
                format!("[{}, {}]", fmt_opt(lo), fmt_opt(hi))
            } else {
                String::new()
            };
            ("Real", fmt_opt(start), range)
        }
        VarType::Integer { start, min, max } => {
            let range = match (min, max) {
                (None, None) => String::new(),
                (lo, hi) => format!(
                    "[{}, {}]",
                    lo.map(|x| x.to_string()).unwrap_or_default(),
                    hi.map(|x| x.to_string()).unwrap_or_default()
                ),
            };
            ("Integer", start.map(|x| x.to_string()).unwrap_or_default(), range)
        }
        VarType::Boolean { start } => ("Boolean", start.map(|x| x.to_string()).unwrap_or_default(), String::new()),
        VarType::String { start } => ("String", start.map(str::to_string).unwrap_or_default(), String::new()),
    };
    format!(
        "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        escape(v.name),
        v.causality.as_str(),
        v.variability.as_str(),
        kind,
        escape(desc.effective_unit(v).unwrap_or("")),
        escape(&start),
        escape(&range),
        escape(v.description.unwrap_or("")),
    )
}

/// `documentation/index.html`: the model's prose followed by the variable table generated from
/// the description.
pub fn documentation_html(spec: &FmuSpec) -> String {
    let d = spec.description;
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{name}</title>\n<style>\n\
         body {{ font-family: sans-serif; max-width: 72em; margin: 2em auto; line-height: 1.45; }}\n\
         table {{ border-collapse: collapse; }} td, th {{ border: 1px solid #bbb; padding: 0.2em 0.5em; vertical-align: top; }}\n\
         th {{ background: #eee; }} code {{ white-space: nowrap; }}\n</style>\n</head>\n<body>\n<h1>{name}</h1>\n\
         <p>{desc}</p>\n<p>FMI 2.0 Co-Simulation, model identifier <code>{id}</code>, version {version}, GUID <code>{guid}</code>.</p>\n",
        name = escape(d.model_name),
        desc = escape(d.description.unwrap_or("")),
        id = escape(d.model_identifier),
        version = escape(d.version.unwrap_or("")),
        guid = d.guid(),
    );
    html.push_str(spec.documentation);
    if !spec.figures.is_empty() {
        html.push_str("\n<h2>Analysis of the default parameters</h2>\n");
        for f in spec.figures {
            let _ = write!(
                html,
                "<figure>\n<img src=\"{stem}.png\" alt=\"{caption}\" style=\"max-width: 100%\">\n\
                 <figcaption>{caption} Redrawn by <code>{command}</code>.</figcaption>\n</figure>\n",
                stem = f.stem(),
                caption = escape(f.caption()),
                command = escape(f.command()),
            );
        }
        html.push_str(
            "<p>Drawn with the <code>ringtire</code> command line (the command under each picture), which \
             also writes the CSV behind each picture.</p>\n",
        );
    }
    html.push_str(
        "\n<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>causality</th><th>variability</th><th>type</th>\
         <th>unit</th><th>start</th><th>range</th><th>description</th></tr>\n",
    );
    let order = [
        Causality::Parameter,
        Causality::Input,
        Causality::Output,
        Causality::CalculatedParameter,
        Causality::Local,
        Causality::Independent,
    ];
    for c in order {
        for v in d.variables.iter().filter(|v| v.causality == c) {
            html.push_str(&variable_row(d, v));
        }
    }
    html.push_str("</table>\n");
    let _ = write!(
        html,
        "\n<h2>Licenses</h2>\n<p>{name} is licensed under {license}, at your option: \
         <a href=\"licenses/LICENSE-MIT\">licenses/LICENSE-MIT</a>, \
         <a href=\"licenses/LICENSE-APACHE\">licenses/LICENSE-APACHE</a>. Its shared library also contains \
         the Rust standard library and third-party crates, listed with their licenses and notices in \
         <a href=\"licenses/THIRD-PARTY.md\">licenses/THIRD-PARTY.md</a>.</p>\n",
        name = escape(d.model_name),
        license = escape(env!("CARGO_PKG_LICENSE")),
    );
    html.push_str("</body>\n</html>\n");
    html
}

/// Writes `<out_dir>/<modelIdentifier>.fmu` from the shared library at `library`, with the
/// documentation's pictures drawn now and the licenses of `documentation/licenses/` (the
/// embedded crates from `cargo metadata`), the same bytes every time: the zip is deterministic.
pub fn write_fmu(spec: &FmuSpec, library: &Path, out_dir: &Path) -> Result<PathBuf, String> {
    write_fmu_for(spec, &[(Platform::Linux64, library)], out_dir)
}

/// An FMI 2.0 platform of `binaries/`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    Linux64,
    Win64,
}

impl Platform {
    /// The folder name under `binaries/` and the library's extension.
    pub fn folder_and_extension(self) -> (&'static str, &'static str) {
        match self {
            Platform::Linux64 => ("linux64", "so"),
            Platform::Win64 => ("win64", "dll"),
        }
    }
}

/// [`write_fmu`] with a binary for each platform of `libraries`.
pub fn write_fmu_for(spec: &FmuSpec, libraries: &[(Platform, &Path)], out_dir: &Path) -> Result<PathBuf, String> {
    let xml = model_description(spec)?;
    let binaries = libraries
        .iter()
        .map(|(platform, path)| {
            let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            let (folder, ext) = platform.folder_and_extension();
            Ok((format!("binaries/{folder}/{}.{ext}", spec.description.model_identifier), bytes))
        })
        .collect::<Result<Vec<(String, Vec<u8>)>, String>>()?;
    std::fs::create_dir_all(out_dir).map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let id = spec.description.model_identifier;
    let path = out_dir.join(format!("{id}.fmu"));
    let tmp = out_dir.join(format!(".{id}.fmu.tmp"));
    let file = std::fs::File::create(&tmp).map_err(|e| format!("cannot create {}: {e}", tmp.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644);
    let doc = documentation_html(spec);
    let pictures = spec
        .figures
        .iter()
        .map(|f| Ok((format!("documentation/{}.png", f.stem()), f.png()?)))
        .collect::<Result<Vec<(String, Vec<u8>)>, String>>()?;
    let mut entries: Vec<(String, &[u8], u32)> = vec![("modelDescription.xml".into(), xml.as_bytes(), 0o644)];
    entries.extend(binaries.iter().map(|(name, bytes)| (name.clone(), bytes.as_slice(), 0o755)));
    entries.push(("documentation/index.html".into(), doc.as_bytes(), 0o644));
    entries.extend(pictures.iter().map(|(name, png)| (name.clone(), png.as_slice(), 0o644)));
    let resources = (spec.resources)()?;
    entries.extend(resources.iter().map(|(name, text)| (format!("resources/{name}"), text.as_bytes(), 0o644)));
    let licenses = licenses::license_entries(spec)?;
    entries.extend(licenses.iter().map(|(name, text)| (name.clone(), text.as_slice(), 0o644)));
    for (name, data, mode) in entries {
        zip.start_file(name.as_str(), options.unix_permissions(mode)).map_err(|e| format!("zip {name}: {e}"))?;
        zip.write_all(data).map_err(|e| format!("zip {name}: {e}"))?;
    }
    zip.finish().map_err(|e| format!("zip: {e}"))?;
    std::fs::rename(&tmp, &path).map_err(|e| format!("cannot move {} into place: {e}", path.display()))?;
    Ok(path)
}
