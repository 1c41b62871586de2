//! `road-profile FILE WIDTH OFFSET [--ldfi OUT]`: prints the road profile the ring sees on the
//! OpenCRG file FILE, [`ringtire_road::crg::read`] with the tyre width WIDTH (m) and the lateral
//! offset OFFSET (m, positive to the left), as lines `s z` (m, `{:.17e}`), one per row of the
//! grid. With `--ldfi OUT`, also writes the file's grid to OUT with
//! [`ringtire_road::crg::write_ldfi`]. Errors go to stderr with exit status 1; wrong usage
//! exits with status 2. Used by tests/python/test_opencrg.py against pyopencrg.

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use ringtire_road::crg;

const USAGE: &str = "usage: road-profile FILE WIDTH OFFSET [--ldfi OUT]  (WIDTH, OFFSET in m)";

fn run(file: &str, width: f64, offset: f64, ldfi: Option<&str>) -> Result<(), String> {
    let path = Path::new(file);
    let road = crg::read(path, width, offset).map_err(|e| e.to_string())?;
    if let Some(out) = ldfi {
        let grid = crg::read_grid(path).map_err(|e| e.to_string())?;
        std::fs::write(out, crg::write_ldfi(&grid)).map_err(|e| format!("cannot write `{out}`: {e}"))?;
    }
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::new(stdout.lock());
    for &(s, z) in road.points() {
        writeln!(w, "{s:.17e} {z:.17e}").map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (file, width, offset, ldfi) = match args.as_slice() {
        [f, w, o] => (f, w, o, None),
        [f, w, o, flag, out] if flag == "--ldfi" => (f, w, o, Some(out.as_str())),
        _ => {
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    let (Ok(width), Ok(offset)) = (width.parse::<f64>(), offset.parse::<f64>()) else {
        eprintln!("road-profile: WIDTH `{width}` and OFFSET `{offset}` must be numbers (m)\n{USAGE}");
        return ExitCode::from(2);
    };
    match run(file, width, offset, ldfi) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("road-profile: {e}");
            ExitCode::FAILURE
        }
    }
}
