//! The formulas, each in one place: weights of coincident samples, and pieces of volumes.

pub mod coincident;
pub(crate) mod gauss;
pub mod mixed;
pub mod split;
pub mod sum;
