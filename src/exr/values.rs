//! Channel values to and from their little-endian bytes in a block, a slice at a time: the
//! per-value loops these replace cost a sixth of a flat write and most of what a deep write
//! spends outside zlib.

use half::slice::{HalfBitsSliceExt, HalfFloatSliceExt};

/// Appends `values` as HALF (rounded to nearest even, as `half::f16::from_f32`) or FLOAT
/// bytes; `bits` is scratch reused between calls.
pub(crate) fn put_floats(out: &mut Vec<u8>, values: &[f32], as_half: bool, bits: &mut Vec<u16>) {
    let start = out.len();
    if as_half {
        bits.clear();
        bits.resize(values.len(), 0);
        bits.reinterpret_cast_mut::<half::f16>()
            .convert_from_f32_slice(values);
        out.resize(start + 2 * values.len(), 0);
        for (d, b) in out[start..].chunks_exact_mut(2).zip(bits.iter()) {
            d.copy_from_slice(&b.to_le_bytes());
        }
    } else {
        out.resize(start + 4 * values.len(), 0);
        for (d, v) in out[start..].chunks_exact_mut(4).zip(values) {
            d.copy_from_slice(&v.to_le_bytes());
        }
    }
}

/// Appends `values` as UINT bytes.
pub(crate) fn put_uints(out: &mut Vec<u8>, values: &[u32]) {
    let start = out.len();
    out.resize(start + 4 * values.len(), 0);
    for (d, v) in out[start..].chunks_exact_mut(4).zip(values) {
        d.copy_from_slice(&v.to_le_bytes());
    }
}

/// Fills `out` from HALF (`as_half`) or FLOAT bytes `src`, which hold at least as many values;
/// `bits` is scratch reused between calls.
pub(crate) fn get_floats(src: &[u8], out: &mut [f32], as_half: bool, bits: &mut Vec<u16>) {
    if as_half {
        bits.clear();
        bits.extend(
            src.chunks_exact(2)
                .take(out.len())
                .map(|b| u16::from_le_bytes([b[0], b[1]])),
        );
        let n = bits.len();
        bits.reinterpret_cast::<half::f16>()
            .convert_to_f32_slice(&mut out[..n]);
    } else {
        for (d, b) in out.iter_mut().zip(src.chunks_exact(4)) {
            *d = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        }
    }
}

/// Fills `out` from UINT bytes `src`, which hold at least as many values.
pub(crate) fn get_uints(src: &[u8], out: &mut [u32]) {
    for (d, b) in out.iter_mut().zip(src.chunks_exact(4)) {
        *d = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_through_their_bytes_as_one_value_at_a_time_does() {
        let values: Vec<f32> = [0.0, -0.0, 1.0, 65504.0, 65520.0, 6e-8, 1e-40, 2049.0, -3.3]
            .into_iter()
            .chain((0..37).map(|i| i as f32 * 0.37 - 5.0))
            .collect();
        let mut bits = Vec::new();
        for as_half in [true, false] {
            let mut bytes = vec![9u8];
            put_floats(&mut bytes, &values, as_half, &mut bits);
            let one_by_one: Vec<u8> = std::iter::once(9u8)
                .chain(values.iter().flat_map(|&v| {
                    if as_half {
                        half::f16::from_f32(v).to_bits().to_le_bytes().to_vec()
                    } else {
                        v.to_le_bytes().to_vec()
                    }
                }))
                .collect();
            assert_eq!(bytes, one_by_one);
            let mut back = vec![0f32; values.len()];
            get_floats(&bytes[1..], &mut back, as_half, &mut bits);
            for (b, v) in back.iter().zip(&values) {
                let want = if as_half {
                    half::f16::from_f32(*v).to_f32()
                } else {
                    *v
                };
                assert_eq!(b.to_bits(), want.to_bits());
            }
        }
        let ids = [0u32, 1, 0xdead_beef, u32::MAX];
        let mut bytes = Vec::new();
        put_uints(&mut bytes, &ids);
        assert_eq!(&bytes[8..12], &0xdead_beefu32.to_le_bytes());
        let mut back = [0u32; 4];
        get_uints(&bytes, &mut back);
        assert_eq!(back, ids);
    }
}
