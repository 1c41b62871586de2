//! `ringtire static`: the stationary (loaded, rotating) state.

use serde::Serialize;

use crate::args::ModelArgs;
use crate::output::{JsonArg, out, print_json};
use crate::stability::{self, Stability};
use ringtire::Scheme;

/// Stationary (loaded, rotating) state: base displacement, hub forces, Newton, contact stiffness.
///
/// Prints the base node's displacement, the force on the wheel centre, the Newton iterations and
/// the static contact-point stiffness (the FMU's verticalStiffness, longitudinalStiffness); a
/// statically unstable state is said on standard error. --json: the same as JSON.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print the Newton iteration log on standard error.
    #[arg(long)]
    pub verbose: bool,
    #[command(flatten)]
    pub json: JsonArg,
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

pub fn run(args: Args) -> Result<(), String> {
    let Args { model, verbose, json } = args;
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
    if json.json {
        print_json(&out)?;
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
    Ok(())
}
