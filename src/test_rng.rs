//! The tests' one reproducible generator, xorshift64 (Marsaglia 2003, shifts 13, 7, 17): the
//! same numbers on every machine. The unit tests reach it as `crate::test_rng`, the
//! integration tests as `common::rng` (tests/common includes this file).

/// xorshift64 from a nonzero state.
struct Xorshift64(u64);

impl Xorshift64 {
    fn next(&mut self) -> u64 {
        let x = &mut self.0;
        *x ^= *x << 13;
        *x ^= *x >> 7;
        *x ^= *x << 17;
        *x
    }
}

/// f32 values in [0, 1), the top 24 bits of each state, from `seed` (nonzero) as the state.
pub(crate) fn uniform(seed: u64) -> impl FnMut() -> f32 {
    let mut state = Xorshift64(seed);
    move || (state.next() >> 40) as f32 / (1u64 << 24) as f32
}

/// f64 values in [0, 1), the top 53 bits of each state, from any `seed`: the state is `seed`
/// times the 64-bit golden ratio, made odd so that it is never 0.
pub(crate) fn uniform_f64(seed: u64) -> impl FnMut() -> f64 {
    let mut state = Xorshift64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    move || (state.next() >> 11) as f64 / (1u64 << 53) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every generated test input hangs on these streams: a change here changes them all.
    #[test]
    fn the_streams_are_the_ones_the_tests_were_written_against() {
        let mut f = uniform(7);
        let f32s: Vec<u32> = (0..4).map(|_| f().to_bits()).collect();
        assert_eq!(f32s, [0x0000_0000, 0x3ee0_038e, 0x3f41_581f, 0x3ef1_6f26]);
        let mut g = uniform_f64(1);
        let f64s: Vec<u64> = (0..4).map(|_| g().to_bits()).collect();
        let want = [
            0x3feb_836e_f5c1_7e69,
            0x3fd9_3c3b_ae40_9b98,
            0x3fde_c1f3_a479_6418,
            0x3fc8_2f82_861b_46e4,
        ];
        assert_eq!(f64s, want);
        assert_eq!(uniform_f64(0)().to_bits(), 0x3dd0_2088_0000_0000);
    }
}
