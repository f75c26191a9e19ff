//! The lookup index of a shadow map, built once per map so that a lookup costs a binary search
//! and no allocation. Every sample is its own layer (transmittances multiply), so the
//! transmittance at depth `z` is the product over the samples that end at or before `z` (kept
//! per pixel as a running product, samples ordered by back depth) times the partial
//! transmittance of the volumes that straddle `z` (found through the least front depth of the
//! samples behind, which for a tidy map stops after at most one).

use crate::alloc;
use crate::error::Result;
use crate::image::DeepImage;
use crate::math::split::front_transmittance;
use crate::options::Model;
use crate::window::Window;

/// Per pixel, the map's samples by back depth with the running transmittance through them.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Lookup {
    window: Window,
    model: Model,
    /// 1 (mono map) or 3 (R, G, B).
    lanes: usize,
    offsets: Vec<usize>,
    front: Vec<f32>,
    back: Vec<f32>,
    /// `lanes` alphas per sample.
    alpha: Vec<f64>,
    /// `lanes` values per sample: `Π (1 - α)` over this and the earlier samples of its pixel.
    through: Vec<f64>,
    /// The least front depth of this and the later samples of its pixel.
    reach: Vec<f32>,
}

impl Lookup {
    /// Indexes `image` (Z, optional ZBack, `A` or `AR, AG, AB`) for lookups under `model`.
    pub fn new(image: &DeepImage, model: Model) -> Result<Lookup> {
        let layout = image.layout();
        let z = image.float_at(layout.z);
        let zback = layout.zback.map(|c| image.float_at(c));
        let alphas: Vec<&[f32]> = match (layout.coloured_alpha, layout.alpha) {
            (Some(rgb), _) => rgb.iter().map(|&c| image.float_at(c)).collect(),
            (None, Some(a)) => vec![image.float_at(a)],
            (None, None) => unreachable!("a deep image has an alpha channel"),
        };
        let lanes = alphas.len();
        let n = image.total_samples();
        let offsets = image.offsets().to_vec();
        let mut order: Vec<usize> = alloc::with_capacity(n)?;
        let mut front = alloc::with_capacity(n)?;
        let mut back = alloc::with_capacity(n)?;
        let mut alpha = alloc::with_capacity(n.saturating_mul(lanes))?;
        let mut through = alloc::with_capacity(n.saturating_mul(lanes))?;
        let mut reach = alloc::filled(n, f32::INFINITY)?;
        for p in 0..offsets.len().saturating_sub(1) {
            let range = offsets[p]..offsets[p + 1];
            let back_of = |i: usize| zback.map_or(z[i], |zb| zb[i]).max(z[i]);
            order.clear();
            order.extend(range.clone());
            order.sort_by(|&a, &b| {
                back_of(a)
                    .total_cmp(&back_of(b))
                    .then(z[a].total_cmp(&z[b]))
            });
            let mut t = [1.0f64; 3];
            for &i in &order {
                front.push(z[i]);
                back.push(back_of(i));
                for (l, a) in alphas.iter().enumerate() {
                    let a = f64::from(a[i]);
                    alpha.push(a);
                    t[l] *= 1.0 - a;
                    through.push(t[l]);
                }
            }
            let mut least = f32::INFINITY;
            for j in range.rev() {
                least = least.min(front[j]);
                reach[j] = least;
            }
        }
        Ok(Lookup {
            window: image.window(),
            model,
            lanes,
            offsets,
            front,
            back,
            alpha,
            through,
            reach,
        })
    }

    /// Transmittance (R, G, B) at `depth` (not NaN) through pixel (`x`, `y`): everything in
    /// front of `depth`, points at `depth` included; 1 outside the window.
    #[inline]
    pub fn at(&self, x: i32, y: i32, depth: f32) -> [f64; 3] {
        let Some(p) = self.window.index(x, y) else {
            return [1.0; 3];
        };
        let (start, end) = (self.offsets[p], self.offsets[p + 1]);
        let lanes = self.lanes;
        let done = start + self.back[start..end].partition_point(|&b| b <= depth);
        let mut t = [1.0f64; 3];
        if done > start {
            t[..lanes].copy_from_slice(&self.through[(done - 1) * lanes..done * lanes]);
        }
        let mut j = done;
        while j < end && self.reach[j] < depth {
            let (f, b) = (self.front[j], self.back[j]);
            if f < depth {
                let len = f64::from(b) - f64::from(f);
                let width = f64::from(depth) - f64::from(f);
                for (l, tl) in t.iter_mut().enumerate().take(lanes) {
                    *tl *= front_transmittance(self.model, self.alpha[j * lanes + l], len, width);
                }
            }
            j += 1;
        }
        if lanes == 1 {
            t = [t[0]; 3];
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::Channel;
    use crate::engine::{Part, Scratch, Sweep};
    use crate::options::Options;

    /// Two pixels of `n` overlapping volumes, zero-length volumes, coincident points and an
    /// opaque lane, with coloured alpha (xorshift, reproducible).
    fn crowd(n: usize, seed: u64) -> DeepImage {
        let mut next = crate::test_rng::uniform(seed);
        let mut cols: Vec<Vec<f32>> = vec![Vec::new(); 5];
        for i in 0..2 * n {
            let z = if i % 7 == 3 { 5.0 } else { next() * 10.0 };
            let len = if i % 3 == 0 { 0.0 } else { next() * 4.0 };
            for (c, v) in cols.iter_mut().zip([z, z + len, next(), next(), next()]) {
                c.push(v);
            }
        }
        cols[2][1] = 1.0;
        let names = ["Z", "ZBack", "AR", "AG", "AB"];
        let channels = names
            .iter()
            .zip(cols)
            .map(|(n, c)| Channel::float(*n, c))
            .collect();
        DeepImage::new(Window::new(0, 0, 1, 0), &[n as u32, n as u32], channels).unwrap()
    }

    #[test]
    fn the_index_agrees_with_the_sweep_at_every_depth() {
        for model in [Model::Exponential, Model::Linear] {
            let options = Options {
                model,
                ..Options::default()
            };
            for (n, seed) in [(1, 1), (3, 2), (8, 3), (16, 4)] {
                let img = crowd(n, seed);
                let index = Lookup::new(&img, model).unwrap();
                let inputs = [(&img, Part::Element)];
                let sweep = Sweep::new(&inputs, &options).unwrap();
                let mut scratch = Scratch::default();
                for x in 0..2 {
                    for k in -4..=60 {
                        let z = k as f32 * 0.25;
                        let want = sweep.transmittance_at(x, 0, z, &mut scratch);
                        let got = index.at(x, 0, z);
                        for l in 0..3 {
                            // Both multiply at most 2·16 factors in [0, 1], each a few ulps
                            // off (the sweep's pieces as 1 - piece alpha): ≤ 64 · 4 · 2⁻⁵³.
                            assert!(
                                (got[l] - want[l + 1]).abs() <= 1e-13,
                                "{model:?} n={n} x={x} z={z}: {got:?} vs {want:?}"
                            );
                        }
                    }
                }
            }
        }
    }
}
