//! The RingTire FMU model: the variable table ([`variables`]) and the glue between the FMI 2.0
//! layer (`fmi2-cs`, which knows nothing of rings) and the ring physics (`ringtire`, which knows
//! nothing of FMI). The shared library that exports the C API is the `ringtire-cdylib` crate.

pub mod documentation;
mod model;
mod road;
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

    /// Every parameter of the physics' table is a variable of the FMU with the table's facts,
    /// and its declared type carries the table's unit (the FMU layer checks min/max on set; the
    /// physics checks the rest, such as thickness <= R/2, at initialisation).
    #[test]
    fn the_physics_table_is_the_fmus_parameters() {
        use ringtire::spec;
        let damping_and_contact = [&spec::ALPHA_M, &spec::BETA_K, &spec::K_CONTACT, &spec::C_CONTACT];
        for s in RingParams::SPECS.into_iter().chain(damping_and_contact) {
            let v = DESCRIPTION.variable_by_name(s.name).unwrap_or_else(|| panic!("no FMU variable {}", s.name));
            assert_eq!(v.description, Some(s.description), "{}", s.name);
            match v.kind {
                VarType::Real { start, declared_type, unit, .. } => {
                    assert!(!s.integer, "{}", s.name);
                    let (lo, hi) = DESCRIPTION.effective_real_bounds(v);
                    assert_eq!((start, lo, hi), (Some(s.default), Some(s.min), Some(s.max)), "{}", s.name);
                    let ty = declared_type.and_then(|t| DESCRIPTION.type_definition(t));
                    let unit = unit.or(ty.and_then(|t| t.unit));
                    let unit = unit.unwrap_or_else(|| panic!("{} has no unit", s.name));
                    assert_eq!(unit, if s.unit.is_empty() { "1" } else { s.unit }, "{}", s.name);
                }
                VarType::Integer { start, min, max } => {
                    assert!(s.integer, "{}", s.name);
                    let f = |x: Option<i32>| x.map(f64::from);
                    assert_eq!((f(start), f(min), f(max)), (Some(s.default), Some(s.min), Some(s.max)), "{}", s.name);
                }
                _ => panic!("{} is neither Real nor Integer", s.name),
            }
        }
        assert_eq!(RingParams::default(), RingParams::paper_load_case());
    }
}
