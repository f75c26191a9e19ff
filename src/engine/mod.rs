//! The one engine behind every composite. Per pixel it gathers the samples of every input,
//! sorts them front to back and walks groups of coincident points and spans of open volumes,
//! keeping the transmittance in front (`sweep`, over the inputs resolved to slices in
//! `source`); the inputs' channels are mapped onto the output's by a plan (`plan`), and
//! exponential spans are summed in O(1) (`media`). The output stages make flat and deep images
//! of the walk (`flat_out`, `deep_out`); their fast paths, children of each, take the pixels
//! whose inputs are already layered (see [`crate::image::Layered`]), found by scanning an
//! output row (`rows`) and merging the inputs' sorted lists (`merge`). The operations that
//! rebuild one image read its samples as the engine does (`samples`). Which fast paths run is
//! one switch (`route`): every operation takes [`Route::Auto`].

pub(crate) mod deep_out;
pub(crate) mod flat_out;
mod media;
mod merge;
mod plan;
mod route;
mod rows;
mod samples;
mod source;
mod sweep;
#[cfg(test)]
mod test_cases;

pub use plan::Part;
pub(crate) use route::Route;
pub(crate) use samples::{Alphas, OnAlphas, Samples};
pub(crate) use sweep::{Scratch, Sweep};
