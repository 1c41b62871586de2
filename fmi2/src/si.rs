//! SI units and declared types for model descriptions, defined once for every model of the
//! layer (a unit's base-unit exponents are easy to get wrong when written twice).

use crate::description::{BaseUnit, TypeDefinition, UnitDefinition};

/// Units (name and SI base-unit exponents); each constant is named after its unit.
#[allow(missing_docs)]
pub mod unit {
    use super::*;

    pub const ONE: UnitDefinition = UnitDefinition::new("1", BaseUnit::ONE);
    pub const M: UnitDefinition = UnitDefinition::new("m", BaseUnit::ONE.m(1));
    pub const KG: UnitDefinition = UnitDefinition::new("kg", BaseUnit::ONE.kg(1));
    pub const S: UnitDefinition = UnitDefinition::new("s", BaseUnit::ONE.s(1));
    pub const PER_S: UnitDefinition = UnitDefinition::new("1/s", BaseUnit::ONE.s(-1));
    pub const RAD_PER_S: UnitDefinition = UnitDefinition::new("rad/s", BaseUnit::ONE.rad(1).s(-1));
    pub const M_PER_S2: UnitDefinition = UnitDefinition::new("m/s2", BaseUnit::ONE.m(1).s(-2));
    pub const KG_PER_M3: UnitDefinition = UnitDefinition::new("kg/m3", BaseUnit::ONE.kg(1).m(-3));
    pub const N: UnitDefinition = UnitDefinition::new("N", BaseUnit::ONE.kg(1).m(1).s(-2));
    pub const N_PER_M: UnitDefinition = UnitDefinition::new("N/m", BaseUnit::ONE.kg(1).s(-2));
    pub const N_PER_M2: UnitDefinition = UnitDefinition::new("N/m2", BaseUnit::ONE.kg(1).m(-1).s(-2));
    pub const N_S_PER_M: UnitDefinition = UnitDefinition::new("N.s/m", BaseUnit::ONE.kg(1).s(-1));
    pub const N_S_PER_M2: UnitDefinition = UnitDefinition::new("N.s/m2", BaseUnit::ONE.kg(1).m(-1).s(-1));
    pub const N_M: UnitDefinition = UnitDefinition::new("N.m", BaseUnit::ONE.kg(1).m(2).s(-2));
    pub const PA: UnitDefinition = UnitDefinition::new("Pa", BaseUnit::ONE.kg(1).m(-1).s(-2));
    pub const J: UnitDefinition = UnitDefinition::new("J", BaseUnit::ONE.kg(1).m(2).s(-2));
}

/// Declared Real types (name, quantity and unit); each constant is named after its type.
#[allow(missing_docs)]
pub mod types {
    use super::*;

    const fn t(name: &'static str, quantity: &'static str, unit: &'static str) -> TypeDefinition {
        TypeDefinition::real(name).quantity(quantity).unit(unit)
    }

    pub const RATIO: TypeDefinition = t("Ratio", "Ratio", "1");
    pub const LENGTH: TypeDefinition = t("Length", "Length", "m");
    pub const MASS: TypeDefinition = t("Mass", "Mass", "kg");
    pub const TIME: TypeDefinition = t("Time", "Time", "s");
    pub const INVERSE_TIME: TypeDefinition = t("InverseTime", "InverseTime", "1/s");
    pub const ANGULAR_VELOCITY: TypeDefinition = t("AngularVelocity", "AngularVelocity", "rad/s");
    pub const ACCELERATION: TypeDefinition = t("Acceleration", "Acceleration", "m/s2");
    pub const DENSITY: TypeDefinition = t("Density", "Density", "kg/m3");
    pub const FORCE: TypeDefinition = t("Force", "Force", "N");
    pub const STIFFNESS: TypeDefinition = t("Stiffness", "TranslationalStiffness", "N/m");
    pub const DAMPING: TypeDefinition = t("Damping", "TranslationalDampingConstant", "N.s/m");
    pub const PRESSURE: TypeDefinition = t("Pressure", "Pressure", "Pa");
    pub const ENERGY: TypeDefinition = t("Energy", "Energy", "J");
    pub const TORQUE: TypeDefinition = t("Torque", "Torque", "N.m");
}
