//! What the commands write: standard output (a closed pipe ends the program quietly), the JSON
//! switch, the pictures' directory and progress bar, and CSV tables; the output options every
//! subcommand shares.

use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

/// Writes a line to standard output; a closed pipe (`ringtire ... | head`) ends the program
/// quietly, any other failure is an error.
macro_rules! out {
    ($($t:tt)*) => {
        $crate::output::out_raw(&format!("{}\n", format_args!($($t)*)))?
    };
}
pub(crate) use out;

pub fn out_raw(text: &str) -> Result<(), String> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => Err(format!("cannot write to standard output: {e}")),
    }
}

/// Prints `value` as pretty JSON on standard output.
pub fn print_json<T: Serialize + ?Sized>(value: &T) -> Result<(), String> {
    out!("{}", serde_json::to_string_pretty(value).map_err(|e| e.to_string())?);
    Ok(())
}

/// `--json`: the machine-readable form of what a command prints.
#[derive(Args, Debug, Clone)]
pub struct JsonArg {
    /// Print the result as JSON on standard output instead of text (warnings go to standard
    /// error and into the JSON).
    #[arg(long)]
    pub json: bool,
}

/// Where the pictures go: NAME.png, NAME.svg and NAME.csv in one directory.
#[derive(Args, Debug, Clone)]
pub struct PlotDir {
    /// Output directory (created if missing) for NAME.png, NAME.svg and NAME.csv.
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub out: PathBuf,
    /// No progress bar (it is also hidden when standard error is not a terminal).
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Serialize)]
pub struct FilesOut {
    pub png: String,
    pub svg: String,
    pub csv: String,
}

impl PlotDir {
    /// A progress bar over `total` speeds on standard error, or a hidden one.
    pub fn progress(&self, total: usize, what: &str) -> ProgressBar {
        use std::io::IsTerminal;
        if self.quiet || !std::io::stderr().is_terminal() {
            return ProgressBar::hidden();
        }
        let style = ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} speeds, {elapsed} (eta {eta})")
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| ProgressStyle::default_bar());
        ProgressBar::new(total as u64).with_style(style).with_message(what.to_string())
    }

    /// Writes the figure and reports the files on standard output (or returns them for JSON).
    pub fn write<F: ringtire_plot::Figure>(&self, figure: &F, name: &str, json: bool) -> Result<FilesOut, String> {
        let w = ringtire_plot::write_figure(figure, &self.out, name).map_err(|e| e.to_string())?;
        let files = FilesOut {
            png: w.png.display().to_string(),
            svg: w.svg.display().to_string(),
            csv: w.csv.display().to_string(),
        };
        if !json {
            out!("wrote {}", files.png);
            out!("wrote {}", files.svg);
            out!("wrote {}", files.csv);
        }
        Ok(files)
    }
}

/// Whether `path` means standard output (`-`).
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Writes a CSV table to `path` (its directory created if missing) or, for `-`, to standard
/// output. The first column is the time, written at 12 significant digits (k dt, without the
/// round-off of the product: 3e-4, not 3.0000000000000003e-4); the others in full precision
/// (the shortest text that reads back as the same number).
pub fn write_time_csv(path: &Path, header: &str, rows: impl Iterator<Item = Vec<f64>>) -> Result<(), String> {
    let mut text = String::from(header);
    text.push('\n');
    for row in rows {
        let line: Vec<String> =
            row.iter().enumerate().map(|(k, &x)| if k == 0 { time(x) } else { format!("{x:e}") }).collect();
        text.push_str(&line.join(","));
        text.push('\n');
    }
    if is_stdout(path) {
        return out_raw(&text);
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create the directory {} for {}: {e}", dir.display(), path.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// A time at 12 significant digits, in the CSV's exponent notation.
fn time(t: f64) -> String {
    format!("{:e}", rounded(t, 12))
}

/// `x` rounded to `digits` significant digits.
fn rounded(x: f64, digits: usize) -> f64 {
    format!("{x:.*e}", digits.max(1) - 1).parse().unwrap_or(x)
}

/// A number for people: at most `digits` significant digits, without trailing zeros or the
/// round-off of arithmetic (28.5, not 28.499999999999996; 1e-4, 2.6611e9).
pub fn human(x: f64, digits: usize) -> String {
    ringtire::ring::params::fmt_num(rounded(x, digits))
}

/// A magnitude in dB re 1.
pub fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_written_without_the_round_off_of_k_dt() {
        assert_eq!(time(3.0 * 1e-4), "3e-4");
        assert_eq!(time(0.0), "0e0");
        assert_eq!(time(12345.0 * 1e-4), "1.2345e0");
        // Twelve digits distinguish 1e8 steps.
        assert_ne!(time(99_999_999.0 * 1e-4), time(99_999_998.0 * 1e-4));
    }

    #[test]
    fn numbers_for_people_have_no_round_off() {
        assert_eq!(human(100.0 * 0.285, 12), "28.5");
        assert_eq!(human(0.009999974999, 6), "0.00999997");
        assert_eq!(human(0.0, 6), "0");
        assert_eq!(human(2.6611e9, 12), "2.6611e9");
        assert_eq!(human(3.0 * 1e-4, 12), "3e-4");
    }
}
