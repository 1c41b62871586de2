//! `ringtire`: static shapes, modes and frequency responses of the ring tire model.

mod stability;

use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::sync::Arc;

use ringtire::dynamics::{Contact, LinearRing, Method, QuarterCarParams, Rayleigh, RingQuarterCar, harmonic_response};
use ringtire::road::{RandomRoad, RoadProfile};
use ringtire::{Base, Damping, FrfPoint, NewtonOptions, Ring, RingParams, Scheme, StationaryState};
use ringtire_plot::{CampbellFigure, FrfFigure, FrfMapFigure, ModeShapesFigure, ShapeFigure};
use serde::Serialize;
use stability::Stability;

/// Writes a line to standard output; a closed pipe (`ringtire ... | head`) ends the program
/// quietly, any other failure is an error.
macro_rules! out {
    ($($t:tt)*) => {
        out_raw(&format!("{}\n", format_args!($($t)*)))?
    };
}

fn out_raw(text: &str) -> Result<(), String> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => Err(format!("cannot write to standard output: {e}")),
    }
}

#[derive(Parser, Debug)]
#[command(name = "ringtire", version, about = "Nonlinear rotating ring tire model (Vu, Duhamel, Abbadi, Yin, Gaudin)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Stationary (loaded, rotating) state: base displacement, hub forces, Newton log.
    Static {
        #[command(flatten)]
        model: ModelArgs,
        /// Print the Newton iteration log.
        #[arg(long)]
        verbose: bool,
        /// Machine-readable JSON output.
        #[arg(long)]
        json: bool,
    },
    /// Eigenfrequencies and wave numbers about the stationary state (--plot: mode shapes).
    ///
    /// With --plot, draws the mode shapes for a free and a fixed base (Figs. 8-9) as modes.png,
    /// modes.svg and modes.csv in --out.
    Modes {
        #[command(flatten)]
        model: ModelArgs,
        /// Number of modes (lowest frequencies first) [default: 20, with --plot 8 per base].
        #[arg(long)]
        count: Option<usize>,
        /// Base node free (as loaded) or held (radial and tangential displacement zero); --plot
        /// draws both.
        #[arg(long, default_value = "free")]
        base: Base,
        /// Draw the mode shapes instead of printing the table.
        #[arg(long)]
        plot: bool,
        /// Largest displacement of each drawn mode, m.
        #[arg(long, default_value_t = 0.03, requires = "plot", allow_negative_numbers = true)]
        amplitude: f64,
        #[command(flatten)]
        out: OutArgs,
        #[arg(long)]
        json: bool,
    },
    /// Frequency response: hub force per unit harmonic base force (--plot: magnitude and phase).
    ///
    /// With --plot, draws magnitude (dB) and phase of H_zz and H_xx for one or several speeds
    /// (Figs. 10, 13, 14) as frf.png, frf.svg and frf.csv in --out.
    Frf {
        #[command(flatten)]
        model: ModelArgs,
        #[command(flatten)]
        sweep: SweepArgs,
        /// Draw the response instead of printing the table.
        #[arg(long)]
        plot: bool,
        /// Rotation speeds of the curves, rad/s, comma-separated [default: --omega].
        #[arg(long, value_delimiter = ',', requires = "plot", allow_hyphen_values = true)]
        speeds: Vec<f64>,
        /// Compute the response by time integration instead (average-acceleration Newmark at
        /// this step, s, driven by the exact cosine from rest; Rayleigh damping only): the
        /// steady state fitted over the last --fit seconds of --duration. The difference to the
        /// frequency-domain response is the integrator's own error.
        #[arg(long, conflicts_with = "plot")]
        time_step: Option<f64>,
        /// Length of each time-domain run, s (--time-step).
        #[arg(long, default_value_t = 2.0, requires = "time_step")]
        duration: f64,
        /// Fit window at the end of each time-domain run, s (whole periods; --time-step).
        #[arg(long, default_value_t = 0.2, requires = "time_step")]
        fit: f64,
        #[command(flatten)]
        out: OutArgs,
        #[arg(long)]
        json: bool,
    },
    /// Picture of the stationary shape: undeformed, linear and nonlinear (Figs. 6-7).
    ///
    /// Writes shape.png, shape.svg and shape.csv in --out; the displacements are magnified by
    /// --exaggeration in the picture (the CSV has the true ones).
    Shape {
        #[command(flatten)]
        model: ModelArgs,
        /// Factor on the displacements in the picture (stated on it).
        #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
        exaggeration: f64,
        #[command(flatten)]
        out: OutArgs,
        #[arg(long)]
        json: bool,
    },
    /// Campbell diagram: eigenfrequencies against the rotation speed (Figs. 11-12).
    ///
    /// Two sweeps, the undeformed (load 0) and the loaded tire, on the available cores; writes
    /// campbell.png, campbell.svg and campbell.csv in --out.
    Campbell {
        #[command(flatten)]
        model: ModelArgs,
        #[command(flatten)]
        speed: SpeedArgs,
        /// Number of modes per speed (lowest frequencies first).
        #[arg(long, default_value_t = 20)]
        count: usize,
        /// Base node free or held.
        #[arg(long, default_value = "free")]
        base: Base,
        #[command(flatten)]
        out: OutArgs,
        /// Print the points as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Colour map of |H_zz| in dB over frequency and rotation speed (Fig. 15).
    ///
    /// One frequency response per speed, on the available cores; writes frf-map.png,
    /// frf-map.svg and frf-map.csv in --out.
    FrfMap {
        #[command(flatten)]
        model: ModelArgs,
        #[command(flatten)]
        freq: FreqArgs,
        /// Structural loss factor eta (K -> K (1 + i eta)); light damping keeps the map finite.
        #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
        loss_factor: f64,
        /// Rayleigh mass coefficient alphaM, 1/s.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        alpha_m: f64,
        /// Rayleigh stiffness coefficient betaK, s.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        beta_k: f64,
        #[command(flatten)]
        speed: SpeedArgs,
        #[command(flatten)]
        out: OutArgs,
        /// Print the peak of each speed as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Road height under the contact point over time (the scenarios' input), as CSV.
    Road {
        #[command(flatten)]
        road: RoadArgs,
        #[command(flatten)]
        run: RunArgs,
        /// Rotation speed Omega, rad/s (the road speed is Omega R).
        #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
        omega: f64,
        /// Ring radius R, m.
        #[arg(long, default_value_t = 0.285)]
        radius: f64,
    },
    /// The tyre on a road under a quarter car, integrated as one system (the monolithic
    /// reference for co-simulation): time histories as CSV, peaks and the lowest coupled modes
    /// as JSON.
    Coupled {
        #[command(flatten)]
        model: ModelArgs,
        #[command(flatten)]
        road: RoadArgs,
        #[command(flatten)]
        run: RunArgs,
        #[command(flatten)]
        car: CarArgs,
        #[arg(long)]
        json: bool,
    },
}

/// A road profile.
#[derive(Args, Debug, Clone)]
struct RoadArgs {
    /// flat, bump (1 - cos bump) or random (ISO 8608).
    #[arg(long, default_value = "bump")]
    road: String,
    /// Bump height, m.
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    bump_height: f64,
    /// Bump length, m.
    #[arg(long, default_value_t = 0.2)]
    bump_length: f64,
    /// Distance from the start to the bump, m.
    #[arg(long, default_value_t = 1.0)]
    bump_start: f64,
    /// ISO 8608 roughness class, A-H.
    #[arg(long, default_value = "B")]
    road_class: char,
    /// Seed of the random road.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Fade-in length of the random road, m.
    #[arg(long, default_value_t = 2.0)]
    fade: f64,
}

impl RoadArgs {
    fn profile(&self) -> Result<RoadProfile, String> {
        let p = match self.road.as_str() {
            "flat" => RoadProfile::Flat,
            "bump" => RoadProfile::Bump { height: self.bump_height, length: self.bump_length, start: self.bump_start },
            "random" => {
                RoadProfile::Random(RandomRoad::new(self.road_class, self.seed, self.fade).map_err(|e| e.to_string())?)
            }
            other => return Err(format!("--road `{other}` is not one of flat, bump, random")),
        };
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }
}

/// Duration, step and output of a time-domain run.
#[derive(Args, Debug, Clone)]
struct RunArgs {
    /// Simulated time, s.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    duration: f64,
    /// Time step, s.
    #[arg(long, default_value_t = 1e-4, allow_negative_numbers = true)]
    dt: f64,
    /// Write the time histories to this CSV file ("-" for standard output).
    #[arg(long)]
    csv: Option<std::path::PathBuf>,
}

impl RunArgs {
    fn validate(&self) -> Result<usize, String> {
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(format!("--duration = {} s must be > 0", self.duration));
        }
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= self.duration) {
            return Err(format!("--dt = {} s must be in (0, duration]", self.dt));
        }
        let steps = (self.duration / self.dt).round();
        if steps > 1e8 {
            return Err(format!("{steps:e} steps requested (at most 1e8)"));
        }
        Ok(steps as usize)
    }

    fn write_csv(&self, header: &str, rows: impl Iterator<Item = Vec<f64>>) -> Result<(), String> {
        let Some(path) = &self.csv else { return Ok(()) };
        let mut text = String::from(header);
        text.push('\n');
        for row in rows {
            let line: Vec<String> = row.iter().map(|x| format!("{x:e}")).collect();
            text.push_str(&line.join(","));
            text.push('\n');
        }
        if path.as_os_str() == "-" {
            out_raw(&text)
        } else {
            std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
        }
    }
}

/// The quarter car, the road contact and the damping of the coupled run.
#[derive(Args, Debug, Clone)]
struct CarArgs {
    /// Sprung mass, kg.
    #[arg(long, default_value_t = 210.0)]
    ms: f64,
    /// Unsprung mass (without the tyre ring), kg.
    #[arg(long, default_value_t = 40.0)]
    mu: f64,
    /// Suspension stiffness, N/m.
    #[arg(long, default_value_t = 16000.0)]
    ks: f64,
    /// Suspension damping, N s/m.
    #[arg(long, default_value_t = 1000.0)]
    cs: f64,
    /// Gravity, m/s^2.
    #[arg(long, default_value_t = 9.81)]
    gravity: f64,
    /// Road contact stiffness, N/m.
    #[arg(long, default_value_t = 2e6)]
    k_contact: f64,
    /// Road contact damping, N s/m.
    #[arg(long, default_value_t = 50.0)]
    c_contact: f64,
    /// Rayleigh mass coefficient of the ring, 1/s (the FMU's default light damping).
    #[arg(long, default_value_t = 10.0)]
    alpha_m: f64,
    /// Rayleigh stiffness coefficient of the ring, s (the FMU's default light damping).
    #[arg(long, default_value_t = 2e-5)]
    beta_k: f64,
}

/// Every model parameter, SI units; defaults are the paper's load case (Table 2, p = 2.5 bar,
/// Omega = 100 rad/s, 250 kg) at N = 128.
#[derive(Args, Debug, Clone)]
struct ModelArgs {
    /// Young modulus E, Pa.
    #[arg(long, default_value_t = 2.6611e9)]
    youngs_modulus: f64,
    /// Density rho, kg/m^3.
    #[arg(long, default_value_t = 1160.7)]
    density: f64,
    /// Ring radius R, m.
    #[arg(long, default_value_t = 0.285)]
    radius: f64,
    /// Tread beam thickness e, m.
    #[arg(long, default_value_t = 0.01)]
    thickness: f64,
    /// Tread beam width b, m.
    #[arg(long, default_value_t = 0.085)]
    width: f64,
    /// Poisson coefficient nu.
    #[arg(long, default_value_t = 0.3)]
    poisson: f64,
    /// Radial sidewall stiffness kR, N/m^2.
    #[arg(long, default_value_t = 4.35e6)]
    k_r: f64,
    /// Tangential sidewall stiffness ktheta, N/m^2.
    #[arg(long, default_value_t = 3.19e5)]
    k_theta: f64,
    /// Inflation pressure p, Pa.
    #[arg(long, default_value_t = 2.5e5, allow_negative_numbers = true)]
    pressure: f64,
    /// Rotation speed Omega, rad/s.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    omega: f64,
    /// Vehicle load F at the base, N.
    #[arg(long, default_value_t = 2452.5, allow_negative_numbers = true)]
    load: f64,
    /// Number of nodes N.
    #[arg(long, default_value_t = 128)]
    nodes: usize,
    /// Discretisation scheme: staggered (converges, balances exactly) or collocated (the paper's).
    #[arg(long, default_value = "staggered")]
    scheme: Scheme,
    /// Geometrically linear stationary state (one linear solve about the undeformed ring).
    #[arg(long)]
    linear: bool,
}

impl ModelArgs {
    fn params(&self) -> RingParams {
        RingParams {
            E: self.youngs_modulus,
            rho: self.density,
            R: self.radius,
            e: self.thickness,
            b: self.width,
            nu: self.poisson,
            kR: self.k_r,
            ktheta: self.k_theta,
            p: self.pressure,
            F: self.load,
            Omega: self.omega,
            nodes: self.nodes,
        }
    }

    fn newton(&self) -> NewtonOptions {
        NewtonOptions { linear: self.linear, ..Default::default() }
    }

    /// The parameters, validated.
    fn checked_params(&self) -> Result<RingParams, String> {
        let p = self.params();
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }

    fn solve(&self) -> Result<(Ring, StationaryState), String> {
        let ring = Ring::new(self.params(), self.scheme).map_err(|e| e.to_string())?;
        let opts = NewtonOptions { linear: self.linear, ..Default::default() };
        let state = ring.stationary(&opts).map_err(|e| e.to_string())?;
        Ok((ring, state))
    }
}

/// A frequency grid.
#[derive(Args, Debug, Clone)]
struct FreqArgs {
    /// First frequency, Hz.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    f_min: f64,
    /// Last frequency, Hz.
    #[arg(long, default_value_t = 400.0, allow_negative_numbers = true)]
    f_max: f64,
    /// Frequency step, Hz.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    df: f64,
}

impl FreqArgs {
    fn frequencies(&self) -> Result<Vec<f64>, String> {
        let (a, b, d) = (self.f_min, self.f_max, self.df);
        if !(a.is_finite() && a >= 0.0) {
            return Err(format!("--f-min = {a} Hz must be >= 0"));
        }
        if !(b.is_finite() && b >= a) {
            return Err(format!("--f-max = {b} Hz must be >= --f-min = {a} Hz"));
        }
        if !(d.is_finite() && d > 0.0) {
            return Err(format!("--df = {d} Hz must be > 0"));
        }
        let count = ((b - a) / d + 1e-9).floor() as usize + 1;
        if count > 1_000_000 {
            return Err(format!("{count} frequencies requested (at most 1000000)"));
        }
        Ok((0..count).map(|k| a + k as f64 * d).collect())
    }
}

#[derive(Args, Debug, Clone)]
struct SweepArgs {
    #[command(flatten)]
    freq: FreqArgs,
    /// Structural loss factor eta (K -> K (1 + i eta)).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    loss_factor: f64,
    /// Rayleigh mass coefficient alphaM, 1/s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    alpha_m: f64,
    /// Rayleigh stiffness coefficient betaK, s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    beta_k: f64,
}

impl SweepArgs {
    fn frequencies(&self) -> Result<Vec<f64>, String> {
        self.freq.frequencies()
    }

    fn damping(&self) -> Damping {
        Damping { loss_factor: self.loss_factor, alpha_m: self.alpha_m, beta_k: self.beta_k }
    }
}

/// An equally spaced range of rotation speeds.
#[derive(Args, Debug, Clone)]
struct SpeedArgs {
    /// Lowest rotation speed, rad/s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    speed_min: f64,
    /// Highest rotation speed, rad/s.
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    speed_max: f64,
    /// Number of speeds from --speed-min to --speed-max.
    #[arg(long, default_value_t = 41)]
    speeds: usize,
}

impl SpeedArgs {
    fn speeds(&self) -> Result<Vec<f64>, String> {
        let (a, b, n) = (self.speed_min, self.speed_max, self.speeds);
        if !(a.is_finite() && a >= 0.0) {
            return Err(format!("--speed-min = {a} rad/s must be >= 0"));
        }
        if !(b.is_finite() && b > a) {
            return Err(format!("--speed-max = {b} rad/s must be > --speed-min = {a} rad/s"));
        }
        if !(2..=10_000).contains(&n) {
            return Err(format!("--speeds = {n} must be in [2, 10000]"));
        }
        ringtire::analysis::grid(a, b, n).map_err(|e| e.to_string())
    }
}

/// Where the pictures go.
#[derive(Args, Debug, Clone)]
struct OutArgs {
    /// Output directory (created if missing) for NAME.png, NAME.svg and NAME.csv.
    #[arg(long, default_value = ".")]
    out: std::path::PathBuf,
    /// No progress bar (it is also hidden when standard error is not a terminal).
    #[arg(long)]
    quiet: bool,
}

impl OutArgs {
    /// A progress bar over `total` steps on standard error, or a hidden one.
    fn progress(&self, total: usize, what: &str) -> ProgressBar {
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
    fn write<F: ringtire_plot::Figure>(&self, figure: &F, name: &str, json: bool) -> Result<FilesOut, String> {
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

#[derive(Serialize)]
struct FilesOut {
    png: String,
    svg: String,
    csv: String,
}

#[derive(Serialize)]
struct StaticOut {
    base_u_m: f64,
    base_w_m: f64,
    base_alpha_rad: f64,
    hub_fx_n: f64,
    hub_fz_n: f64,
    load_n: f64,
    newton_iterations: usize,
    continuation_steps: usize,
    residual: f64,
    residual_relative: f64,
    linear: bool,
    scheme: Scheme,
    nodes: usize,
    /// Both contact-point stiffnesses > 0.
    statically_stable: bool,
    /// Contact-point stiffness [longitudinal, vertical], N/m (null if it could not be computed).
    contact_stiffness: Option<[f64; 2]>,
    warnings: Vec<String>,
}

#[derive(Serialize)]
struct ModeOut {
    index: usize,
    frequency_hz: f64,
    wave_number: usize,
    growth_rate_per_s: f64,
    /// The growth rate is positive (beyond the eigensolver's noise): a vibration in it grows.
    growing: bool,
}

impl ModeOut {
    fn new(index: usize, m: &ringtire::Mode) -> Self {
        ModeOut {
            index,
            frequency_hz: m.frequency_hz,
            wave_number: m.wave_number,
            growth_rate_per_s: m.growth_rate,
            growing: stability::grows(m),
        }
    }
}

#[derive(Serialize)]
struct FrfOut {
    frequency_hz: f64,
    /// Vertical hub force per unit vertical base force: magnitude, dB re 1, phase in degrees.
    zz_abs: f64,
    zz_db: f64,
    zz_phase_deg: f64,
    /// Horizontal hub force per unit horizontal base force.
    xx_abs: f64,
    xx_db: f64,
    xx_phase_deg: f64,
    /// Horizontal hub force per unit vertical base force.
    xz_abs: f64,
    xz_db: f64,
    xz_phase_deg: f64,
}

fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Static { model, verbose, json } => {
            let (ring, st) = model.solve()?;
            let check = Stability::of(&ring.linearise(&st));
            let warnings = stability::static_warnings(std::slice::from_ref(&check), "");
            let [fx, fz] = ring.hub_force(&st.q);
            let out = StaticOut {
                base_u_m: st.q[0],
                base_w_m: st.q[1],
                base_alpha_rad: st.q[2],
                hub_fx_n: fx,
                hub_fz_n: fz,
                load_n: ring.params().F,
                newton_iterations: st.iterations,
                continuation_steps: st.continuation_steps,
                residual: st.residual,
                residual_relative: st.residual_relative,
                linear: st.linear,
                scheme: ring.scheme(),
                nodes: ring.nodes(),
                statically_stable: check.is_stable(),
                contact_stiffness: check.stiffness(),
                warnings,
            };
            if verbose {
                eprintln!("{:>8} {:>4} {:>14} {:>14} {:>14}", "lambda", "it", "residual N/m", "relative", "increment");
                for r in &st.log {
                    eprintln!(
                        "{:8.5} {:4} {:14.6e} {:14.6e} {:14.6e}",
                        r.lambda, r.iteration, r.residual, r.residual_relative, r.increment
                    );
                }
            }
            if json {
                out!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
            } else {
                out!(
                    "scheme              {:?}, N = {}, {}",
                    out.scheme,
                    out.nodes,
                    if out.linear { "linear" } else { "nonlinear" }
                );
                out!("base u (radial)     {:+.6e} m", out.base_u_m);
                out!("base w (tangential) {:+.6e} m", out.base_w_m);
                out!("hub force x         {:+.6e} N", out.hub_fx_n);
                out!("hub force z         {:+.6e} N (load {} N)", out.hub_fz_n, out.load_n);
                out!(
                    "Newton              {} iterations in {} continuation steps",
                    out.newton_iterations,
                    out.continuation_steps
                );
                out!("residual            {:.3e} N/m ({:.3e} relative)", out.residual, out.residual_relative);
                if let Some([kx, kz]) = out.contact_stiffness {
                    out!("contact stiffness   {kz:.6e} N/m vertical, {kx:.6e} N/m longitudinal");
                }
            }
            stability::print(&out.warnings);
        }
        Command::Modes { model, count, base, plot, amplitude, out: dest, json } => {
            if plot {
                let count = count.unwrap_or(8);
                if count == 0 || count > 64 {
                    return Err(format!("--count = {count} must be in [1, 64] with --plot"));
                }
                if !(amplitude.is_finite() && amplitude > 0.0) {
                    return Err(format!("--amplitude = {amplitude} m must be > 0"));
                }
                let p = model.checked_params()?;
                let fig = ModeShapesFigure::compute(
                    &p,
                    model.scheme,
                    &model.newton(),
                    count,
                    &[Base::Free, Base::Fixed],
                    amplitude,
                )
                .map_err(|e| e.to_string())?;
                // The figure keeps the stationary displacement only: solve again for the matrices.
                let (ring, st) = model.solve()?;
                let check = Stability::of(&ring.linearise(&st));
                let mut warnings = stability::static_warnings(std::slice::from_ref(&check), "");
                for g in &fig.groups {
                    let what = if g.base == Base::Free { "free-base " } else { "fixed-base " };
                    warnings.extend(stability::growth_warning(&g.modes, p.Omega, what));
                }
                let files = dest.write(&fig, "modes", json)?;
                if json {
                    let groups: Vec<_> = fig
                        .groups
                        .iter()
                        .map(|g| {
                            serde_json::json!({
                                "base": g.base,
                                "modes": g.modes.iter().enumerate().map(|(k, m)| ModeOut::new(k + 1, m))
                                    .collect::<Vec<_>>(),
                            })
                        })
                        .collect();
                    let v = serde_json::json!({
                        "files": files,
                        "groups": groups,
                        "statically_stable": check.is_stable(),
                        "contact_stiffness": check.stiffness(),
                        "warnings": warnings,
                    });
                    out!("{}", serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?);
                }
                stability::print(&warnings);
                return Ok(());
            }
            let count = count.unwrap_or(20);
            if count == 0 || count > 2000 {
                return Err(format!("--count = {count} must be in [1, 2000]"));
            }
            let (ring, st) = model.solve()?;
            let matrices = ring.linearise(&st);
            let modes = matrices.modes(count, base).map_err(|e| e.to_string())?;
            let mut warnings = stability::static_warnings(&[Stability::of(&matrices)], "");
            warnings.extend(stability::growth_warning(&modes, ring.params().Omega, ""));
            let out: Vec<ModeOut> = modes.iter().enumerate().map(|(k, m)| ModeOut::new(k + 1, m)).collect();
            if json {
                out!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
            } else {
                out!("{:>4} {:>12} {:>5} {:>14}", "#", "f [Hz]", "n", "Re(lambda) 1/s");
                for m in &out {
                    out!("{:4} {:12.4} {:5} {:14.3e}", m.index, m.frequency_hz, m.wave_number, m.growth_rate_per_s);
                }
            }
            stability::print(&warnings);
        }
        Command::Frf { model, sweep, plot, speeds, time_step, duration, fit, out: dest, json } => {
            if plot {
                let freqs = sweep.frequencies()?;
                let p = model.checked_params()?;
                let speeds = if speeds.is_empty() { vec![p.Omega] } else { speeds };
                if let Some(s) = speeds.iter().find(|s| !s.is_finite()) {
                    return Err(format!("--speeds: {s} rad/s is not a finite speed"));
                }
                let damping = sweep.damping();
                damping.validate().map_err(|e| e.to_string())?;
                let bar = dest.progress(speeds.len(), "frequency response");
                let fig =
                    FrfFigure::compute(&p, model.scheme, &model.newton(), &speeds, &freqs, &damping, &|| bar.inc(1))
                        .map_err(|e| e.to_string())?;
                bar.finish_and_clear();
                let checks = stability::sweep(&p, model.scheme, &model.newton(), &speeds)?;
                let warnings = stability::static_warnings(&checks, "");
                let files = dest.write(&fig, "frf", json)?;
                if json {
                    let peaks: Vec<_> = fig
                        .curves
                        .iter()
                        .zip(&checks)
                        .map(|(c, check)| {
                            let peak = c.points.iter().max_by(|a, b| a.zz().norm().total_cmp(&b.zz().norm()));
                            serde_json::json!({
                                "omega_rad_s": c.omega,
                                "zz_peak_hz": peak.map(|p| p.frequency_hz),
                                "zz_peak_db": peak.map(|p| db(p.zz().norm())),
                                "statically_stable": check.is_stable(),
                                "contact_stiffness": check.stiffness(),
                            })
                        })
                        .collect();
                    let v = serde_json::json!({ "files": files, "curves": peaks, "warnings": warnings });
                    out!("{}", serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?);
                }
                stability::print(&warnings);
                return Ok(());
            }
            let freqs = sweep.frequencies()?;
            let (ring, st) = model.solve()?;
            let matrices = ring.linearise(&st);
            let warnings = stability::static_warnings(&[Stability::of(&matrices)], "");
            let points = match time_step {
                None => matrices.frf(&freqs, &sweep.damping()).map_err(|e| e.to_string())?,
                Some(dt) => {
                    if sweep.loss_factor != 0.0 {
                        return Err(format!(
                            "--loss-factor = {} is a frequency-domain damping; with --time-step use --alpha-m and --beta-k",
                            sweep.loss_factor
                        ));
                    }
                    let rayleigh = Rayleigh { alpha_m: sweep.alpha_m, beta_k: sweep.beta_k };
                    let sys = Arc::new(LinearRing::new(matrices, rayleigh).map_err(|e| e.to_string())?);
                    let mut points = Vec::new();
                    for &f in &freqs {
                        let run = |along_x| {
                            harmonic_response(&sys, Method::default(), dt, f, duration, fit, along_x)
                                .map_err(|e| e.to_string())
                        };
                        let ([xx, zx], [xz, zz]) = (run(true)?, run(false)?);
                        points.push(FrfPoint { frequency_hz: f, h: [[xx, xz], [zx, zz]] });
                    }
                    points
                }
            };
            let out: Vec<FrfOut> = points
                .iter()
                .map(|p| {
                    let (zz, xx, xz) = (p.zz(), p.xx(), p.xz());
                    FrfOut {
                        frequency_hz: p.frequency_hz,
                        zz_abs: zz.norm(),
                        zz_db: db(zz.norm()),
                        zz_phase_deg: zz.arg().to_degrees(),
                        xx_abs: xx.norm(),
                        xx_db: db(xx.norm()),
                        xx_phase_deg: xx.arg().to_degrees(),
                        xz_abs: xz.norm(),
                        xz_db: db(xz.norm()),
                        xz_phase_deg: xz.arg().to_degrees(),
                    }
                })
                .collect();
            if json {
                out!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
            } else {
                out!(
                    "{:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
                    "f [Hz]",
                    "|Hzz| dB",
                    "arg Hzz",
                    "|Hxx| dB",
                    "arg Hxx",
                    "|Hxz| dB"
                );
                for o in &out {
                    out!(
                        "{:10.3} {:10.3} {:10.2} {:10.3} {:10.2} {:10.3}",
                        o.frequency_hz,
                        o.zz_db,
                        o.zz_phase_deg,
                        o.xx_db,
                        o.xx_phase_deg,
                        o.xz_db
                    );
                }
            }
            stability::print(&warnings);
        }
        Command::Shape { model, exaggeration, out: dest, json } => {
            if !(exaggeration.is_finite() && exaggeration > 0.0) {
                return Err(format!("--exaggeration = {exaggeration} must be > 0"));
            }
            let p = model.checked_params()?;
            let fig =
                ShapeFigure::compute(&p, model.scheme, &model.newton(), exaggeration).map_err(|e| e.to_string())?;
            // The stability of the (nonlinear) state drawn; the figure keeps only its displacement.
            let ring = Ring::new(p, model.scheme).map_err(|e| e.to_string())?;
            let st = ring.stationary(&NewtonOptions { linear: false, ..model.newton() }).map_err(|e| e.to_string())?;
            let check = Stability::of(&ring.linearise(&st));
            let warnings = stability::static_warnings(std::slice::from_ref(&check), "");
            let files = dest.write(&fig, "shape", json)?;
            if json {
                let v = serde_json::json!({
                    "files": files,
                    "exaggeration": exaggeration,
                    "linear_base_u_m": fig.linear[0],
                    "nonlinear_base_u_m": fig.nonlinear[0],
                    "statically_stable": check.is_stable(),
                    "contact_stiffness": check.stiffness(),
                    "warnings": warnings,
                });
                out!("{}", serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?);
            }
            stability::print(&warnings);
        }
        Command::Campbell { model, speed, count, base, out: dest, json } => {
            if count == 0 || count > 200 {
                return Err(format!("--count = {count} must be in [1, 200]"));
            }
            let speeds = speed.speeds()?;
            let p = model.checked_params()?;
            let bar = dest.progress(2 * speeds.len(), "Campbell");
            let fig = CampbellFigure::compute(&p, model.scheme, &model.newton(), &speeds, count, base, &|| bar.inc(1))
                .map_err(|e| e.to_string())?;
            bar.finish_and_clear();
            // The stationary state of each panel (load 0 and the load) at each speed.
            let mut stable = Vec::new();
            let mut warnings = Vec::new();
            for panel in &fig.panels {
                let params = RingParams { F: panel.load, ..p };
                let checks = stability::sweep(&params, model.scheme, &model.newton(), &speeds)?;
                let what = if panel.load == 0.0 {
                    " of the undeformed ring (load 0)".to_string()
                } else {
                    format!(" of the loaded ring (load {} N)", panel.load)
                };
                warnings.extend(stability::static_warnings(&checks, &what));
                stable.push(checks.iter().map(Stability::json).collect::<Vec<_>>());
            }
            let files = dest.write(&fig, "campbell", json)?;
            if json {
                let v = serde_json::json!({
                    "files": files,
                    "undeformed": fig.panels[0].points,
                    "loaded": fig.panels[1].points,
                    "stability": { "undeformed": stable[0], "loaded": stable[1] },
                    "warnings": warnings,
                });
                out!("{}", serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?);
            }
            stability::print(&warnings);
        }
        Command::FrfMap { model, freq, loss_factor, alpha_m, beta_k, speed, out: dest, json } => {
            let freqs = freq.frequencies()?;
            let speeds = speed.speeds()?;
            let p = model.checked_params()?;
            let damping = Damping { loss_factor, alpha_m, beta_k };
            damping.validate().map_err(|e| e.to_string())?;
            let bar = dest.progress(speeds.len(), "FRF map");
            let fig =
                FrfMapFigure::compute(&p, model.scheme, &model.newton(), &speeds, &freqs, &damping, &|| bar.inc(1))
                    .map_err(|e| e.to_string())?;
            bar.finish_and_clear();
            let checks = stability::sweep(&p, model.scheme, &model.newton(), &speeds)?;
            let warnings = stability::static_warnings(&checks, "");
            let files = dest.write(&fig, "frf-map", json)?;
            if json {
                let rows: Vec<_> = fig
                    .speeds
                    .iter()
                    .zip(&fig.map)
                    .zip(&checks)
                    .map(|((omega, row), check)| {
                        let peak = row.iter().max_by(|a, b| a.zz().norm().total_cmp(&b.zz().norm()));
                        serde_json::json!({
                            "omega_rad_s": omega,
                            "zz_peak_hz": peak.map(|p| p.frequency_hz),
                            "zz_peak_db": peak.map(|p| db(p.zz().norm())),
                            "statically_stable": check.is_stable(),
                            "contact_stiffness": check.stiffness(),
                        })
                    })
                    .collect();
                let v = serde_json::json!({ "files": files, "speeds": rows, "warnings": warnings });
                out!("{}", serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?);
            }
            stability::print(&warnings);
        }
        Command::Road { road, run, omega, radius } => {
            let steps = run.validate()?;
            let profile = road.profile()?;
            let speed = omega * radius;
            let csv = RunArgs { csv: Some(run.csv.clone().unwrap_or_else(|| "-".into())), ..run };
            csv.write_csv(
                "time,roadZ",
                (0..=steps).map(|k| {
                    let t = k as f64 * csv.dt;
                    vec![t, profile.height_at(speed * t)]
                }),
            )?;
        }
        Command::Coupled { model, road, run, car, json } => {
            run.validate()?;
            let profile = road.profile()?;
            let (ring, st) = model.solve()?;
            let speed = ring.params().Omega * ring.params().R;
            let rayleigh = Rayleigh { alpha_m: car.alpha_m, beta_k: car.beta_k };
            let contact = Contact { stiffness: car.k_contact, damping: car.c_contact };
            let matrices = ring.linearise(&st);
            let check = Stability::of(&matrices);
            let warnings = stability::static_warnings(std::slice::from_ref(&check), "");
            // Before the run: an unstable state can make it fail (a growing vibration).
            stability::print(&warnings);
            let linear =
                LinearRing::new(matrices, rayleigh).and_then(|l| l.with_contact(contact)).map_err(|e| e.to_string())?;
            let qc = QuarterCarParams { ms: car.ms, mu: car.mu, ks: car.ks, cs: car.cs, g: car.gravity };
            let sys = Arc::new(RingQuarterCar::new(Arc::new(linear), qc).map_err(|e| e.to_string())?);
            let res =
                sys.run_on_road(&profile, speed, run.duration, run.dt, Method::default()).map_err(|e| e.to_string())?;
            run.write_csv(
                "time,roadZ,hubFz,hubZ,bodyZ,bodyAcc,contactForce",
                res.time
                    .iter()
                    .zip(&res.road_z)
                    .zip(&res.outputs)
                    .map(|((t, z), o)| vec![*t, *z, o.hub_fz, o.hub_z, o.body_z, o.body_acc, o.contact_force]),
            )?;
            let modes = sys.eigenvalues(2).map_err(|e| e.to_string())?;
            let load = ring.params().F;
            let peak = |f: &dyn Fn(&ringtire::dynamics::CoupledOutputs) -> f64| {
                res.outputs.iter().map(f).fold(0.0f64, |m, x| m.max(x.abs()))
            };
            let summary = CoupledOut {
                road_speed_m_per_s: speed,
                peak_dynamic_hub_fz_n: peak(&|o| o.hub_fz - load),
                peak_body_acc_m_per_s2: peak(&|o| o.body_acc),
                peak_hub_z_m: peak(&|o| o.hub_z),
                min_contact_force_n: res.outputs.iter().map(|o| o.contact_force).fold(f64::INFINITY, f64::min),
                airborne_time_s: res.outputs.iter().filter(|o| o.contact_force == 0.0).count() as f64 * run.dt,
                modes: modes
                    .iter()
                    .map(|l| CoupledMode {
                        frequency_hz: l.norm() / (2.0 * std::f64::consts::PI),
                        damped_frequency_hz: l.im / (2.0 * std::f64::consts::PI),
                        damping_ratio: -l.re / l.norm(),
                    })
                    .collect(),
                statically_stable: check.is_stable(),
                contact_stiffness: check.stiffness(),
                warnings,
            };
            if json {
                out!("{}", serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?);
            } else if run.csv.as_deref().is_none_or(|p| p.as_os_str() != "-") {
                out!("road speed             {:.3} m/s", summary.road_speed_m_per_s);
                out!("peak dynamic hub force {:.3} N", summary.peak_dynamic_hub_fz_n);
                out!("peak body acceleration {:.4} m/s2", summary.peak_body_acc_m_per_s2);
                out!(
                    "min contact force      {:.3} N, airborne {:.4} s",
                    summary.min_contact_force_n,
                    summary.airborne_time_s
                );
                for m in &summary.modes {
                    out!(
                        "mode {:.4} Hz (damped {:.4} Hz), damping ratio {:.4}",
                        m.frequency_hz,
                        m.damped_frequency_hz,
                        m.damping_ratio
                    );
                }
            }
        }
    }
    Ok(())
}

#[derive(Serialize)]
struct CoupledMode {
    /// |lambda| / (2 pi), Hz.
    frequency_hz: f64,
    /// Im(lambda) / (2 pi), Hz.
    damped_frequency_hz: f64,
    damping_ratio: f64,
}

#[derive(Serialize)]
struct CoupledOut {
    road_speed_m_per_s: f64,
    peak_dynamic_hub_fz_n: f64,
    peak_body_acc_m_per_s2: f64,
    peak_hub_z_m: f64,
    min_contact_force_n: f64,
    airborne_time_s: f64,
    /// The body and wheel-hop modes (lowest first).
    modes: Vec<CoupledMode>,
    /// The stationary state of the ring: both contact-point stiffnesses > 0.
    statically_stable: bool,
    /// Contact-point stiffness of the ring [longitudinal, vertical], N/m (before the road contact).
    contact_stiffness: Option<[f64; 2]>,
    warnings: Vec<String>,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // One line: clap's message up to the usage block, its lines joined.
            let text = e.to_string();
            let message: Vec<&str> =
                text.lines().map(str::trim).take_while(|l| !l.is_empty() && !l.starts_with("Usage:")).collect();
            let message = if message.is_empty() { "invalid arguments".to_string() } else { message.join(" ") };
            let message = message.strip_prefix("error: ").unwrap_or(&message);
            eprintln!("ringtire: error: {message}");
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("ringtire: error: {msg}");
            ExitCode::FAILURE
        }
    }
}
