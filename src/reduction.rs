//! What an approximating operation (compression, culling, dropping, consolidation) did:
//! samples before and after, and the largest error it introduced, so that every saving is
//! reported beside its cost in accuracy.

/// Samples kept and error introduced by one approximating operation on one image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reduction {
    /// Samples in the input.
    pub samples_in: u64,
    /// Samples in the output.
    pub samples_out: u64,
    /// Largest absolute error introduced, over every channel the operation guarantees
    /// (see each operation for which function it is measured on).
    pub max_error: f64,
}

impl Reduction {
    /// Adds up the reductions of parts of one image (pixels, rows).
    pub fn combine(self, other: Reduction) -> Reduction {
        Reduction {
            samples_in: self.samples_in + other.samples_in,
            samples_out: self.samples_out + other.samples_out,
            max_error: self.max_error.max(other.max_error),
        }
    }
}
