//! Reproducible uniform numbers in [0, 1) for the unit tests' generated pixels (xorshift64).

/// A generator of f32 values in [0, 1) from `seed` (nonzero).
pub(crate) fn uniform(seed: u64) -> impl FnMut() -> f32 {
    let mut x = seed;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 40) as f32 / (1u64 << 24) as f32
    }
}
