//! The QuarterCar FMU model: a sprung and an unsprung mass on a suspension spring and damper,
//! driven by the tyre's force on the wheel centre. A co-simulation partner for RingTire, built on
//! the same FMI layer (`fmi2-cs`); the dynamics are `ringtire_vehicle::QuarterCar`.

pub mod documentation;
mod model;
pub mod variables;

pub use model::QuarterCarModel;
pub use variables::DESCRIPTION;

#[cfg(test)]
mod tests {
    #[test]
    fn the_variable_table_is_valid() {
        super::DESCRIPTION.validate().unwrap();
    }
}
