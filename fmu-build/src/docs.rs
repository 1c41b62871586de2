//! The pictures of the FMU documentation and the README: the Campbell diagram and the frequency
//! response of the RingTire FMU's default parameters (its variable table's start values), drawn
//! by `ringtire-plot` at packaging time.

use fmi2_cs::VarType;
use ringtire::analysis::grid;
use ringtire::{Base, Damping, NewtonOptions, RingParams, Scheme};
use ringtire_plot::{CampbellFigure, FrfFigure, png_bytes, svg_string};

/// A picture of the documentation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DocFigure {
    /// Eigenfrequencies against the rotation speed, 0-200 rad/s, unloaded and loaded.
    Campbell,
    /// Wheel-centre force per unit base force, 0-400 Hz, at the default speed and damping.
    Frf,
}

/// The start value of a variable of the RingTire FMU.
fn start(name: &str) -> Result<f64, String> {
    let v = ringtire_fmu::DESCRIPTION
        .variables
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| format!("the RingTire variable table has no `{name}`"))?;
    let x = match v.kind {
        VarType::Real { start, .. } => start,
        VarType::Integer { start, .. } => start.map(f64::from),
        VarType::Boolean { start } => start.map(|b| if b { 1.0 } else { 0.0 }),
        VarType::String { .. } => None,
    };
    x.ok_or_else(|| format!("the RingTire variable `{name}` has no numeric start value"))
}

/// The FMU's default model: parameters, scheme, Newton settings and Rayleigh damping.
pub fn fmu_defaults() -> Result<(RingParams, Scheme, NewtonOptions, Damping), String> {
    let params = RingParams {
        E: start("E")?,
        rho: start("rho")?,
        R: start("R")?,
        e: start("thickness")?,
        b: start("width")?,
        nu: start("nu")?,
        kR: start("kR")?,
        ktheta: start("kTheta")?,
        p: start("pressure")?,
        F: start("load")?,
        Omega: start("Omega")?,
        nodes: start("nodes")? as usize,
    };
    let scheme = if start("scheme")? == 2.0 { Scheme::Collocated } else { Scheme::Staggered };
    let newton = NewtonOptions { linear: start("nonlinear")? == 0.0, ..Default::default() };
    let damping = Damping { loss_factor: 0.0, alpha_m: start("alphaM")?, beta_k: start("betaK")? };
    Ok((params, scheme, newton, damping))
}

impl DocFigure {
    pub const ALL: [DocFigure; 2] = [DocFigure::Campbell, DocFigure::Frf];

    /// The file name without extension (`campbell`, `frf`).
    pub fn stem(self) -> &'static str {
        match self {
            DocFigure::Campbell => "campbell",
            DocFigure::Frf => "frf",
        }
    }

    /// The `ringtire` command line that redraws the picture (as `<stem>.svg` in its `--out`).
    pub fn command(self) -> &'static str {
        match self {
            DocFigure::Campbell => "ringtire campbell",
            DocFigure::Frf => "ringtire frf --plot --df 0.5",
        }
    }

    /// One sentence under the picture.
    pub fn caption(self) -> &'static str {
        match self {
            DocFigure::Campbell => {
                "Campbell diagram of the default parameters: the 20 lowest eigenfrequencies (free base) \
                 against the rotation speed Omega, 0-200 rad/s (top axis: road speed), for the unloaded \
                 and the loaded tyre. Each pair of wave number n >= 2 splits with the speed; n = 0 and \
                 n = 1 do not."
            }
            DocFigure::Frf => {
                "Frequency response of the default parameters (Omega = 100 rad/s, Rayleigh damping \
                 alphaM = 10 1/s, betaK = 2e-5 s): wheel-centre force per unit force at the base, vertical \
                 (H_zz) and horizontal (H_xx), magnitude and phase, 0-400 Hz."
            }
        }
    }

    fn campbell() -> Result<CampbellFigure, String> {
        let (params, scheme, newton, _) = fmu_defaults()?;
        let speeds = grid(0.0, 200.0, 41).map_err(|e| e.to_string())?;
        CampbellFigure::compute(&params, scheme, &newton, &speeds, 20, Base::Free, &|| {}).map_err(|e| e.to_string())
    }

    fn frf() -> Result<FrfFigure, String> {
        let (params, scheme, newton, damping) = fmu_defaults()?;
        let freqs = grid(0.0, 400.0, 801).map_err(|e| e.to_string())?;
        FrfFigure::compute(&params, scheme, &newton, &[params.Omega], &freqs, &damping, &|| {})
            .map_err(|e| e.to_string())
    }

    /// The picture as PNG (for `documentation/<stem>.png` in the FMU).
    pub fn png(self) -> Result<Vec<u8>, String> {
        match self {
            DocFigure::Campbell => png_bytes(&Self::campbell()?),
            DocFigure::Frf => png_bytes(&Self::frf()?),
        }
        .map_err(|e| e.to_string())
    }

    /// The picture as SVG (for `docs/<stem>.svg`, shown by the README).
    pub fn svg(self) -> Result<String, String> {
        match self {
            DocFigure::Campbell => svg_string(&Self::campbell()?),
            DocFigure::Frf => svg_string(&Self::frf()?),
        }
        .map_err(|e| e.to_string())
    }
}
