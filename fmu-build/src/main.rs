//! `fmu-build`: builds and packages the workspace's FMUs into `target/fmu/`.
//!
//! ```text
//! cargo run -p fmu-build --release                            # build and package
//! cargo run -p fmu-build --release -- --glibc 2.17             # linux64 for glibc >= 2.17 (cargo zigbuild;
//!                                                              #   scripts/build-fmu installs it and runs this)
//! cargo run -p fmu-build --release -- --platforms linux64,win64  # also binaries/win64 (Debian's rustc-web;
//!                                                              #   scripts/build-fmu --platforms linux64,win64)
//! cargo run -p fmu-build --release -- --out DIR               # another output directory
//! cargo run -p fmu-build --release -- --write-model-description  # refresh modelDescription/
//! cargo run -p fmu-build --release -- --write-docs            # refresh docs/campbell.svg, docs/frf.svg
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

fn run() -> Result<(), String> {
    let mut out = fmu_build::target_dir().join("fmu");
    let mut write_description = false;
    let mut write_docs = false;
    let mut glibc = None;
    let mut win64 = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            "--write-model-description" => write_description = true,
            "--write-docs" => write_docs = true,
            "--glibc" => glibc = Some(args.next().ok_or("--glibc needs a glibc version, e.g. 2.17")?),
            "--platforms" => {
                let list = args.next().ok_or("--platforms needs a list, e.g. linux64,win64")?;
                let names: Vec<&str> = list.split(',').map(str::trim).collect();
                if let Some(bad) = names.iter().find(|p| !matches!(**p, "linux64" | "win64")) {
                    return Err(format!("--platforms {list}: unknown platform `{bad}` (allowed: linux64, win64)"));
                }
                if !names.contains(&"linux64") {
                    return Err(format!("--platforms {list}: linux64 is always built (the tests run it)"));
                }
                win64 = names.contains(&"win64");
            }
            "-h" | "--help" => {
                println!(
                    "usage: fmu-build [--out DIR] [--glibc VERSION] [--platforms linux64[,win64]] \
                     [--write-model-description] [--write-docs]"
                );
                return Ok(());
            }
            other => return Err(format!("unknown argument `{other}` (see --help)")),
        }
    }
    let specs = fmu_build::all();
    let root = fmu_build::workspace_root();
    for spec in &specs {
        let xml = fmu_build::model_description(spec)?;
        let checked_in = root.join(spec.checked_in_description);
        if write_description {
            if let Some(dir) = checked_in.parent() {
                std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            }
            std::fs::write(&checked_in, &xml).map_err(|e| format!("{}: {e}", checked_in.display()))?;
            println!("wrote {}", checked_in.display());
        } else if std::fs::read_to_string(&checked_in).ok().as_deref() != Some(xml.as_str()) {
            eprintln!(
                "warning: {} differs from the generated model description; refresh it with --write-model-description",
                checked_in.display()
            );
        }
    }
    if write_docs {
        let dir = root.join("docs");
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for f in fmu_build::DocFigure::ALL {
            let path = dir.join(format!("{}.svg", f.stem()));
            std::fs::write(&path, f.svg()?).map_err(|e| format!("{}: {e}", path.display()))?;
            println!("wrote {}", path.display());
        }
    }
    let libraries = fmu_build::build_libraries(&specs, glibc.as_deref())?;
    let windows = if win64 { Some(fmu_build::build_win64_libraries(&specs)?) } else { None };
    for (k, (spec, lib)) in specs.iter().zip(&libraries).enumerate() {
        let mut binaries = vec![(fmu_build::Platform::Linux64, lib.as_path())];
        if let Some(dlls) = &windows {
            binaries.push((fmu_build::Platform::Win64, dlls[k].as_path()));
        }
        let fmu = fmu_build::write_fmu_for(spec, &binaries, &out)?;
        println!("wrote {}", fmu.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-build: error: {e}");
            ExitCode::FAILURE
        }
    }
}
