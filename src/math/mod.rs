//! The formulas, each in one place: coincident-group weights here, span integrals beside them.

pub mod coincident;
pub(crate) mod gauss;
