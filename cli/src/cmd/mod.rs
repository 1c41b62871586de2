//! One module per subcommand: its arguments (`Args`, whose doc comment is its help) and `run`.
//! The argument groups they share are in [`crate::args`] and [`crate::output`].

pub mod campbell;
pub mod cleat;
pub mod coupled;
pub mod footprint;
pub mod frf;
pub mod frf_map;
pub mod modes;
pub mod road;
pub mod shape;
pub mod stationary;
