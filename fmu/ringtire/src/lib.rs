//! The RingTire FMU model: the variable table ([`variables`]) and the glue between the FMI 2.0
//! layer (`fmi2-cs`, which knows nothing of rings) and the ring physics (`ringtire`, which knows
//! nothing of FMI). The shared library that exports the C API is the `ringtire-cdylib` crate.

pub mod documentation;
mod model;
pub mod variables;

pub use model::RingTire;
pub use variables::DESCRIPTION;

#[cfg(test)]
mod tests {
    use fmi2_cs::VarType;
    use ringtire::RingParams;

    use super::DESCRIPTION;

    #[test]
    fn the_variable_table_is_valid() {
        DESCRIPTION.validate().unwrap();
    }

    /// The table's start values are the physics defaults, and its bounds are the physics
    /// validation's (the FMU layer checks min/max on set; the physics checks the rest, such as
    /// thickness <= R/2, at initialisation).
    #[test]
    fn table_bounds_agree_with_the_physics_validation() {
        let defaults = RingParams::paper_load_case();
        let set = |p: &mut RingParams, name: &str, x: f64| match name {
            "E" => p.E = x,
            "rho" => p.rho = x,
            "R" => p.R = x,
            "nu" => p.nu = x,
            "pressure" => p.p = x,
            "Omega" => p.Omega = x,
            "load" => p.F = x,
            "kR" => p.kR = x,
            "kTheta" => p.ktheta = x,
            "width" => p.b = x,
            _ => unreachable!(),
        };
        for name in ["E", "rho", "R", "nu", "pressure", "Omega", "load", "kR", "kTheta", "width"] {
            let v = DESCRIPTION.variable_by_name(name).unwrap();
            let VarType::Real { start, .. } = v.kind else { panic!("{name} is not Real") };
            let (lo, hi) = DESCRIPTION.effective_real_bounds(v);
            let (lo, hi, start) = (lo.unwrap(), hi.unwrap(), start.unwrap());
            let mut p = defaults;
            set(&mut p, name, start);
            assert_eq!(p, defaults, "start value of {name} is the physics default");
            set(&mut p, name, hi);
            p.validate().unwrap_or_else(|e| panic!("{name} at its table maximum: {e}"));
            set(&mut p, name, hi * (1.0 + 1e-9) + 1e-300);
            assert_eq!(p.validate().unwrap_err().name, name, "{name} above the table maximum");
            let mut p = defaults;
            set(&mut p, name, lo - 1e-9 * lo.abs().max(1.0));
            assert_eq!(p.validate().unwrap_err().name, name, "{name} below the table minimum");
        }
    }
}
