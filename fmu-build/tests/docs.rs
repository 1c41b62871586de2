//! The documentation's pictures: drawn at packaging time into the FMU (deterministically), shown
//! by `index.html`, and checked in as SVG for the README.

use std::io::Read;

fn png_size(bytes: &[u8]) -> (u32, u32) {
    let reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().expect("a PNG");
    (reader.info().width, reader.info().height)
}

#[test]
fn index_html_shows_the_pictures_of_the_ringtire_fmu_only() {
    let html = fmu_build::documentation_html(&fmu_build::ringtire());
    for stem in ["campbell", "frf"] {
        assert!(html.contains(&format!("<img src=\"{stem}.png\"")), "index.html shows {stem}.png");
    }
    let qc = fmu_build::documentation_html(&fmu_build::quarter_car());
    assert!(!qc.contains("<img"));
}

#[test]
fn the_fmu_holds_the_pictures_and_packaging_is_deterministic() {
    let base = std::env::temp_dir().join(format!("fmu-build-docs-{}", std::process::id()));
    let lib = base.join("libfake.so");
    std::fs::create_dir_all(&base).unwrap();
    std::fs::write(&lib, b"not really a shared library").unwrap();
    let spec = fmu_build::ringtire();
    let a = fmu_build::write_fmu(&spec, &lib, &base.join("a")).unwrap();
    let b = fmu_build::write_fmu(&spec, &lib, &base.join("b")).unwrap();
    let bytes = std::fs::read(&a).unwrap();
    assert_eq!(bytes, std::fs::read(&b).unwrap(), "two packagings give the same bytes");
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    for (name, size) in [("documentation/campbell.png", (2 * 720 + 170, 900)), ("documentation/frf.png", (1400, 1000))]
    {
        let mut png = Vec::new();
        zip.by_name(name).unwrap_or_else(|e| panic!("{name}: {e}")).read_to_end(&mut png).unwrap();
        assert_eq!(png_size(&png), size, "{name}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn the_readme_shows_the_checked_in_svg_pictures() {
    let root = fmu_build::workspace_root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert!(readme.contains("## Analysis and plots"));
    assert!(readme.contains("--write-docs"));
    for f in fmu_build::DocFigure::ALL {
        let rel = format!("docs/{}.svg", f.stem());
        assert!(readme.contains(&format!("]({rel})")), "README.md shows {rel}");
        // The caption's command (`cli/tests/cli.rs` checks that it redraws the picture).
        let command = f.command().replacen("ringtire", "cargo run --release -p ringtire-cli --", 1);
        assert!(readme.contains(&format!("`{command} --out target/plots`")), "README.md gives `{command}`");
        let html = fmu_build::documentation_html(&fmu_build::ringtire());
        assert!(html.contains(&format!("Redrawn by <code>{}</code>", f.command())), "index.html gives the command");
        let svg = std::fs::read_to_string(root.join(&rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{rel} is an SVG document");
    }
}
