//! Gathering a pixel for the walk: every input's samples there as keys in front-to-back order
//! (depth, then input, then stored index) and its volumes in order of their back depths.
//! Samples that come in order are not sorted; others by one sort of packed integers.

use super::{Scratch, Sweep};
use std::cmp::Ordering;

/// A sample's place in the front-to-back order: depth, then input, then stored index.
/// `zb > z` marks a volume over `[z, zb]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Key {
    pub z: f32,
    pub zb: f32,
    pub input: u32,
    pub sample: usize,
}

impl Key {
    #[inline]
    pub fn is_volume(&self) -> bool {
        self.zb > self.z
    }
}

/// Sorts `depths` by their total order, then their position, into `packed` as
/// `key << 32 | position`; false (nothing sorted) when there are too many to number in 32 bits.
pub(super) fn sort_packed(
    packed: &mut Vec<u64>,
    depths: impl ExactSizeIterator<Item = f32>,
) -> bool {
    if depths.len() > u32::MAX as usize {
        return false;
    }
    packed.clear();
    packed.extend(
        depths
            .enumerate()
            .map(|(i, z)| (u64::from(total_key(z)) << 32) | i as u64),
    );
    packed.sort_unstable();
    true
}

/// `z` as an integer with the order of `f32::total_cmp` (negative values reversed below the
/// positive ones, -0 just below +0).
#[inline]
pub(super) fn total_key(z: f32) -> u32 {
    let bits = z.to_bits();
    if bits >> 31 == 1 {
        !bits
    } else {
        bits | 1 << 31
    }
}

#[inline]
fn order(a: &Key, b: &Key) -> Ordering {
    a.z.total_cmp(&b.z)
        .then(a.input.cmp(&b.input))
        .then(a.sample.cmp(&b.sample))
}

/// The gathered pixel, and room to sort it.
#[derive(Default)]
pub(super) struct Order {
    /// The pixel's samples, front to back.
    pub keys: Vec<Key>,
    /// Volumes by back depth: (ZBack, index into `keys`).
    pub ends: Vec<(f32, usize)>,
    /// Sorting room: packed depth keys, and the keys and ends in their new order.
    packed: Vec<u64>,
    sorted_keys: Vec<Key>,
    sorted_ends: Vec<(f32, usize)>,
}

impl Sweep<'_> {
    /// Fills `scratch.order` with the samples of pixel (`x`, `y`) in front-to-back order and
    /// its volumes in order of their back depth.
    pub(super) fn gather(&self, x: i32, y: i32, scratch: &mut Scratch) {
        let keys = &mut scratch.order.keys;
        keys.clear();
        for (k, src) in self.sources.iter().enumerate() {
            if let Some(p) = src.window.index(x, y) {
                let input = k as u32;
                keys.extend((src.offsets[p]..src.offsets[p + 1]).map(|sample| {
                    let z = src.z[sample];
                    Key {
                        z,
                        zb: src.zback[sample],
                        input,
                        sample,
                    }
                }));
            }
        }
        // Gathered in (input, sample) order, so the order by (depth, gather position) is the
        // order by (depth, input, sample): one sort of packed integers, no comparator chain.
        let Order {
            keys,
            ends,
            packed,
            sorted_keys,
            sorted_ends,
        } = &mut scratch.order;
        if !keys.is_sorted_by(|a, b| order(a, b) != Ordering::Greater) {
            if sort_packed(packed, keys.iter().map(|k| k.z)) {
                sorted_keys.clear();
                sorted_keys.extend(packed.iter().map(|&p| keys[p as u32 as usize]));
                std::mem::swap(keys, sorted_keys);
            } else {
                keys.sort_unstable_by(order);
            }
        }
        ends.clear();
        ends.extend(
            keys.iter()
                .enumerate()
                .filter(|(_, k)| k.is_volume())
                .map(|(i, k)| (k.zb, i)),
        );
        if !ends.is_sorted_by(|a, b| a.0 <= b.0) {
            if sort_packed(packed, ends.iter().map(|e| e.0)) {
                sorted_ends.clear();
                sorted_ends.extend(packed.iter().map(|&p| ends[p as u32 as usize]));
                std::mem::swap(ends, sorted_ends);
            } else {
                ends.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            }
        }
    }
}
