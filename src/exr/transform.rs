//! The byte transform of RLE, ZIPS and ZIP blocks (OpenEXR): the block's even bytes, then its
//! odd bytes, each stored as its difference from the byte before plus 128 (mod 256). It runs
//! over every byte a file holds, so both directions are written to vectorise or to work on
//! eight bytes at a time.

/// Encoder side: even bytes of `raw` to the first half of `t`, odd bytes to the second, then
/// `t[i] = t[i] - t[i-1] + 128`. `t` has the length of `raw`.
pub(crate) fn split_and_difference(raw: &[u8], t: &mut [u8]) {
    debug_assert_eq!(raw.len(), t.len());
    let (first, second) = t.split_at_mut(raw.len().div_ceil(2));
    let mut pairs = raw.chunks_exact(2);
    for ((pair, a), b) in (&mut pairs).zip(first.iter_mut()).zip(second.iter_mut()) {
        *a = pair[0];
        *b = pair[1];
    }
    if let ([odd_tail], Some(a)) = (pairs.remainder(), first.last_mut()) {
        *a = *odd_tail;
    }
    // Adding 128 modulo 256 flips the top bit.
    if let Some((head, rest)) = t.split_first_mut() {
        let mut prev = *head;
        for x in rest {
            let cur = *x;
            *x = cur.wrapping_sub(prev) ^ 0x80;
            prev = cur;
        }
    }
}

/// Decoder side: `t[i] = t[i-1] + t[i] - 128` (in place), then the first half of `t` goes to
/// the even bytes of `out`, the second half to the odd ones. `out` has the length of `t`.
pub(crate) fn predict_and_interleave(t: &mut [u8], out: &mut [u8]) {
    debug_assert_eq!(t.len(), out.len());
    let (first, second) = t.split_at_mut(t.len().div_ceil(2));
    // t[0] is stored as is: a sum starting at 128 cancels its -128.
    let last = running_sum(first, 128);
    running_sum(second, last);
    let mut pairs = out.chunks_exact_mut(2);
    for (pair, (&a, &b)) in (&mut pairs).zip(first.iter().zip(second.iter())) {
        pair[0] = a;
        pair[1] = b;
    }
    if let ([o], Some(&a)) = (pairs.into_remainder(), first.last()) {
        *o = a;
    }
}

/// Replaces each byte by `acc` plus the sum of `byte - 128` over it and the bytes before it
/// (mod 256); returns the last sum. Eight bytes at a time: pairs of bytes are added into four
/// 16-bit lanes, one multiplication gives the lanes' running sums (at most 8 × 255 + 255, so
/// no carry crosses a lane), an odd byte's sum is its lane's, an even byte's that minus its odd
/// partner. Only the one-byte carry between words is serial.
fn running_sum(t: &mut [u8], mut acc: u8) -> u8 {
    const LOW: u64 = 0x00ff_00ff_00ff_00ff;
    const LANES: u64 = 0x0001_0001_0001_0001;
    let mut words = t.chunks_exact_mut(8);
    for w in &mut words {
        let mut b = [0u8; 8];
        b.copy_from_slice(w);
        let x = u64::from_le_bytes(b) ^ 0x8080_8080_8080_8080;
        let (even, odd) = (x & LOW, (x >> 8) & LOW);
        let local = (even + odd).wrapping_mul(LANES);
        let sums = local + u64::from(acc) * LANES;
        let r = ((sums - odd) & LOW) | ((sums & LOW) << 8);
        w.copy_from_slice(&r.to_le_bytes());
        acc = acc.wrapping_add((local >> 48) as u8);
    }
    for x in words.into_remainder() {
        acc = acc.wrapping_add(*x ^ 0x80);
        *x = acc;
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::uniform;

    /// The transform as OpenEXR's documentation states it, one byte at a time.
    fn plain_encode(raw: &[u8]) -> Vec<u8> {
        let mut t: Vec<u8> = raw.iter().step_by(2).copied().collect();
        t.extend(raw.iter().skip(1).step_by(2));
        for i in (1..t.len()).rev() {
            t[i] = t[i].wrapping_sub(t[i - 1]).wrapping_add(128);
        }
        t
    }

    #[test]
    fn both_directions_match_the_plain_transform_at_every_length() {
        let mut rng = uniform(7);
        for n in 0..200 {
            for kind in 0..3 {
                let raw: Vec<u8> = (0..n)
                    .map(|i| match kind {
                        0 => (rng() * 256.0) as u8,
                        1 => 255 - (i % 3) as u8,
                        _ => (i / 7) as u8,
                    })
                    .collect();
                let mut t = vec![0u8; n];
                split_and_difference(&raw, &mut t);
                assert_eq!(t, plain_encode(&raw), "encode, {n} bytes, kind {kind}");
                let mut back = vec![0u8; n];
                predict_and_interleave(&mut t, &mut back);
                assert_eq!(back, raw, "decode, {n} bytes, kind {kind}");
            }
        }
    }

    #[test]
    fn transform_matches_openexr_on_a_known_block() {
        // Bytes 0..6: split gives [0,2,4,1,3,5]; differences give [0,130,130,125,130,130].
        let raw = [0u8, 1, 2, 3, 4, 5];
        let mut t = [0u8; 6];
        split_and_difference(&raw, &mut t);
        assert_eq!(t, [0, 130, 130, 125, 130, 130]);
        let mut out = [0u8; 6];
        predict_and_interleave(&mut t, &mut out);
        assert_eq!(out, raw);
    }
}
