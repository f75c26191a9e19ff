//! Cutouts generated during rendering (seed §6): a streaming compositor for renderers.
//! Fragments arrive per subpixel, front to back (or in any order, sorted at the end), each
//! with premultiplied colour, mono or coloured alpha and a cutout flag. Accumulation is exact:
//! every fragment, element or cutout, attenuates what is behind it, and an element is seen
//! through all of them, `weight = Π (1 - α)` over the fragments in front —
//! not the seed's literal loop, which is wrong for three or more layers. Subpixels are box
//! filtered to pixels. The result agrees with the deep path: the fragments, recorded as
//! deep images of elements and holdouts, cut out by [`crate::cutout`], give the same pixels:
//! at subpixel resolution ([`Compositor::finish_deep`]), or at pixel resolution with OpenDCX
//! subpixel masks ([`Compositor::finish_deep_masked`]), composited per subpixel.

use crate::channel::{Channel, LANES};
use crate::error::{Error, Result};
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::math::sum::Sum;
use crate::subpixel::{SpMask, SIDE, SP1, SP2};
use crate::window::Window;

/// The alpha of a fragment: mono, or one per colour channel R, G, B.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Alpha {
    /// One alpha in [0, 1] for every colour channel.
    Mono(f32),
    /// The alphas in [0, 1] of R, G and B; other colours take their mean.
    Rgb([f32; 3]),
}

impl Alpha {
    /// Lane values: A (the mean for coloured alpha), then R, G, B.
    fn lanes(self) -> [f64; LANES] {
        match self {
            Alpha::Mono(a) => [f64::from(a); LANES],
            Alpha::Rgb([r, g, b]) => {
                let (r, g, b) = (f64::from(r), f64::from(g), f64::from(b));
                [(r + g + b) / 3.0, r, g, b]
            }
        }
    }
}

/// A fragment as a renderer emits it.
#[derive(Clone, Copy, Debug)]
struct Stored {
    z: f32,
    alpha: Alpha,
    cutout: bool,
    /// Start of its colour in the colour pool.
    colour: usize,
}

/// Per subpixel: the transmittance in front (per lane), and what is seen.
#[derive(Clone, Debug)]
struct Subpixel {
    trans: [f64; LANES],
    alpha: [Sum; LANES],
    colour_start: usize,
}

/// How fragments arrive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arrival {
    /// Already front to back per subpixel: composited as they come, nothing is stored.
    FrontToBack,
    /// In any order: kept and sorted by depth (stably) per subpixel at the end.
    Unsorted,
}

/// The streaming compositor for one image.
pub struct Compositor {
    width: usize,
    height: usize,
    subpixels: usize,
    colours: Vec<String>,
    /// Colour channel index → alpha lane (R, G, B take their own lane, others A).
    lanes_of: Vec<usize>,
    arrival: Arrival,
    record: bool,
    state: Vec<Subpixel>,
    colour_sums: Vec<Sum>,
    /// Kept fragments per subpixel (unsorted arrival, or when recording deep images).
    kept: Vec<Vec<Stored>>,
    pool: Vec<f32>,
}

impl Compositor {
    /// A compositor for `width`×`height` pixels of `subpixels`² subpixels each, with the
    /// named premultiplied colour channels. `record` also keeps every fragment so that
    /// [`Compositor::finish_deep`] can return the elements and the holdouts as deep images
    /// (at subpixel resolution), for redoing the cutout in compositing.
    pub fn new(
        width: u32,
        height: u32,
        subpixels: u32,
        colours: &[&str],
        arrival: Arrival,
        record: bool,
    ) -> Result<Compositor> {
        if subpixels == 0 {
            return Err(Error::invalid_argument("subpixels must be at least 1"));
        }
        let n = (width as usize)
            .checked_mul(height as usize)
            .and_then(|p| p.checked_mul((subpixels as usize).pow(2)))
            .ok_or_else(|| Error::overflow("subpixel count"))?;
        let ncol = colours.len();
        let mut state = crate::alloc::with_capacity(n)?;
        state.extend((0..n).map(|i| Subpixel {
            trans: [1.0; LANES],
            alpha: [Sum::default(); LANES],
            colour_start: i * ncol,
        }));
        let keep = arrival == Arrival::Unsorted || record;
        Ok(Compositor {
            width: width as usize,
            height: height as usize,
            subpixels: subpixels as usize,
            colours: colours.iter().map(|s| s.to_string()).collect(),
            lanes_of: colours
                .iter()
                .map(|c| crate::channel::colour_lane(c))
                .collect(),
            arrival,
            record,
            state,
            colour_sums: crate::alloc::filled(
                n.checked_mul(ncol)
                    .ok_or_else(|| Error::overflow("colour buffer"))?,
                Sum::default(),
            )?,
            kept: if keep {
                (0..n).map(|_| Vec::new()).collect()
            } else {
                Vec::new()
            },
            pool: Vec::new(),
        })
    }

    fn index(&self, x: u32, y: u32, sx: u32, sy: u32) -> Result<usize> {
        let (x, y, sx, sy) = (x as usize, y as usize, sx as usize, sy as usize);
        if x >= self.width || y >= self.height || sx >= self.subpixels || sy >= self.subpixels {
            return Err(Error::invalid_argument(format!(
                "fragment at pixel ({x}, {y}) subpixel ({sx}, {sy}) is outside the image"
            )));
        }
        let s = self.subpixels;
        Ok(((y * s + sy) * self.width * s) + x * s + sx)
    }

    /// Adds a fragment to subpixel (`sx`, `sy`) of pixel (`x`, `y`). A cutout fragment's
    /// alpha only holds out; its colour is ignored.
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        x: u32,
        y: u32,
        sx: u32,
        sy: u32,
        z: f32,
        colour: &[f32],
        alpha: Alpha,
        cutout: bool,
    ) -> Result<()> {
        let i = self.index(x, y, sx, sy)?;
        if colour.len() != self.colours.len() {
            return Err(Error::invalid_argument(format!(
                "{} colour values for {} channels",
                colour.len(),
                self.colours.len()
            )));
        }
        let lanes = alpha.lanes();
        if z.is_nan() || lanes.iter().any(|a| !(0.0..=1.0).contains(a)) {
            return Err(Error::invalid_value(format!(
                "fragment with depth {z} and alpha {alpha:?}: depth must be a number and alpha in [0, 1]"
            )));
        }
        if colour.iter().any(|c| !c.is_finite()) {
            return Err(Error::invalid_value("fragment colour is not finite"));
        }
        if !self.kept.is_empty() {
            let start = self.pool.len();
            self.pool.extend_from_slice(colour);
            self.kept[i].push(Stored {
                z,
                alpha,
                cutout,
                colour: start,
            });
        }
        if self.arrival == Arrival::FrontToBack {
            self.composite(i, alpha, cutout, colour);
        }
        Ok(())
    }

    /// The exact front-to-back step: the element is seen through everything in front.
    fn composite(&mut self, i: usize, alpha: Alpha, cutout: bool, colour: &[f32]) {
        let lanes = alpha.lanes();
        let sp = &mut self.state[i];
        if !cutout {
            for (l, a) in lanes.iter().enumerate() {
                sp.alpha[l].add(sp.trans[l] * a);
            }
            for (ch, c) in colour.iter().enumerate() {
                let t = sp.trans[self.lanes_of[ch]];
                self.colour_sums[sp.colour_start + ch].add(t * f64::from(*c));
            }
        }
        for (t, a) in sp.trans.iter_mut().zip(lanes) {
            *t *= 1.0 - a;
        }
    }

    /// Finishes: sorts kept fragments when they arrived unsorted, and box-filters the
    /// subpixels into a flat image of the colours, `A`, `AR`, `AG`, `AB` and `Z` (the front
    /// visible depth is not tracked here: `Z` is left out).
    pub fn finish(&mut self) -> Result<FlatImage> {
        if self.arrival == Arrival::Unsorted {
            let mut kept = std::mem::take(&mut self.kept);
            for (i, frags) in kept.iter_mut().enumerate() {
                frags.sort_by(|a, b| a.z.total_cmp(&b.z));
                let pool = std::mem::take(&mut self.pool);
                for f in frags.iter() {
                    let colour = &pool[f.colour..f.colour + self.colours.len()];
                    self.composite(i, f.alpha, f.cutout, colour);
                }
                self.pool = pool;
            }
            self.kept = kept;
            self.arrival = Arrival::FrontToBack;
        }
        let ncol = self.colours.len();
        let mut names = self.colours.clone();
        names.extend(["A", "AR", "AG", "AB"].map(String::from));
        let nch = names.len();
        let s = self.subpixels;
        let share = 1.0 / (s * s) as f64;
        let mut data = crate::alloc::filled(self.width * self.height * nch, 0.0f32)?;
        let mut acc = vec![0.0f64; nch];
        for y in 0..self.height {
            for x in 0..self.width {
                acc.iter_mut().for_each(|a| *a = 0.0);
                for sy in 0..s {
                    for sx in 0..s {
                        let sp = &self.state[((y * s + sy) * self.width * s) + x * s + sx];
                        let sums = &self.colour_sums[sp.colour_start..][..ncol];
                        for (a, c) in acc.iter_mut().zip(sums) {
                            *a += c.value() * share;
                        }
                        for (a, v) in acc[ncol..].iter_mut().zip(&sp.alpha) {
                            *a += v.value() * share;
                        }
                    }
                }
                let out = &mut data[(y * self.width + x) * nch..][..nch];
                for (o, v) in out.iter_mut().zip(&acc) {
                    *o = *v as f32;
                }
            }
        }
        let window = Window::from_origin(0, 0, self.width as u32, self.height as u32)?;
        Ok(FlatImage::from_parts(window, names, data))
    }

    /// The recorded fragments as deep images at subpixel resolution: (elements, holdouts),
    /// each with Z, AR, AG, AB, A and the colours. Cutting the elements out by the holdouts
    /// and box-filtering gives [`Compositor::finish`]'s pixels.
    pub fn finish_deep(&self) -> Result<(DeepImage, DeepImage)> {
        if !self.record {
            return Err(Error::invalid_argument(
                "the compositor was made without recording fragments",
            ));
        }
        let s = self.subpixels;
        let window = Window::from_origin(0, 0, (self.width * s) as u32, (self.height * s) as u32)?;
        let build = |holdout: bool| -> Result<DeepImage> {
            let mut counts = Vec::with_capacity(self.kept.len());
            let mut cols: Vec<Vec<f32>> = vec![Vec::new(); 5 + self.colours.len()];
            for frags in &self.kept {
                let mut n = 0u32;
                for f in frags.iter().filter(|f| f.cutout == holdout) {
                    n += 1;
                    let [a, r, g, b] = f.alpha.lanes();
                    let vals = [f.z, a as f32, r as f32, g as f32, b as f32];
                    for (c, v) in cols.iter_mut().zip(vals) {
                        c.push(v);
                    }
                    for ch in 0..self.colours.len() {
                        let v = if holdout {
                            0.0
                        } else {
                            self.pool[f.colour + ch]
                        };
                        cols[5 + ch].push(v);
                    }
                }
                counts.push(n);
            }
            let names = self.sample_channels();
            let channels = names
                .into_iter()
                .zip(cols)
                .map(|(n, d)| Channel::float(n, d))
                .collect();
            DeepImage::new(window, &counts, channels)
        };
        Ok((build(false)?, build(true)?))
    }

    /// The recorded fragments as deep images at pixel resolution with OpenDCX subpixel masks
    /// (`deepabuf.sp1`, `deepabuf.sp2`): (elements, holdouts). Each fragment is a sample
    /// covering its subpixel's share of the 8×8 mask (the compositor's subpixels per side must
    /// divide 8), and the same fragment (depth, alpha, colour) in several subpixels of a pixel
    /// is one sample covering them all. Cut out per subpixel ([`crate::cutout`] with the
    /// default options) they give [`Compositor::finish`]'s pixels: each subpixel the same
    /// fragments in the same order, weighted as the box filter weighs them.
    pub fn finish_deep_masked(&self) -> Result<(DeepImage, DeepImage)> {
        if !self.record {
            return Err(Error::invalid_argument(
                "the compositor was made without recording fragments",
            ));
        }
        let s = self.subpixels;
        if s > SIDE || SIDE % s != 0 {
            return Err(Error::invalid_argument(format!(
                "{s} subpixels per side do not divide OpenDCX's 8x8 mask"
            )));
        }
        let k = SIDE / s;
        // The mask bits of compositor subpixel (sx, sy), sy counted down from the top.
        let bits = |sx: usize, sy: usize| -> u64 {
            let mut m = 0u64;
            for row in SIDE - (sy + 1) * k..SIDE - sy * k {
                for col in sx * k..(sx + 1) * k {
                    m |= SpMask::subpixel(col, row).0;
                }
            }
            m
        };
        let ncol = self.colours.len();
        let window = Window::from_origin(0, 0, self.width as u32, self.height as u32)?;
        let build = |holdout: bool| -> Result<DeepImage> {
            let mut counts = Vec::with_capacity(self.width * self.height);
            let mut cols: Vec<Vec<f32>> = vec![Vec::new(); 5 + ncol];
            let (mut sp1, mut sp2) = (Vec::new(), Vec::new());
            // Per pixel: each distinct fragment (its bits, and which repeat of it within its
            // subpixel it is) with the mask of the subpixels holding it, in first-seen order.
            let mut found: Vec<(Vec<u32>, usize, u64)> = Vec::new();
            for y in 0..self.height {
                for x in 0..self.width {
                    found.clear();
                    for sy in 0..s {
                        for sx in 0..s {
                            let i = ((y * s + sy) * self.width * s) + x * s + sx;
                            let mut here: Vec<Vec<u32>> = Vec::new();
                            for f in self.kept[i].iter().filter(|f| f.cutout == holdout) {
                                let key = self.fragment_bits(f, holdout);
                                let repeat = here.iter().filter(|k| **k == key).count();
                                here.push(key.clone());
                                match found.iter_mut().find(|(k, r, _)| *k == key && *r == repeat) {
                                    Some((_, _, m)) => *m |= bits(sx, sy),
                                    None => found.push((key, repeat, bits(sx, sy))),
                                }
                            }
                        }
                    }
                    counts.push(found.len() as u32);
                    for (key, _, mask) in &found {
                        for (c, v) in cols.iter_mut().zip(key) {
                            c.push(f32::from_bits(*v));
                        }
                        let (lo, hi) = SpMask(*mask).halves();
                        sp1.push(lo);
                        sp2.push(hi);
                    }
                }
            }
            let names = self.sample_channels();
            let mut channels: Vec<Channel> = names
                .into_iter()
                .zip(cols)
                .map(|(n, d)| Channel::float(n, d))
                .collect();
            channels.push(Channel::uint(SP1, sp1));
            channels.push(Channel::uint(SP2, sp2));
            DeepImage::new(window, &counts, channels)
        };
        Ok((build(false)?, build(true)?))
    }

    /// The float channels of the recorded fragments as deep samples, in the order
    /// `finish_deep` and `finish_deep_masked` fill them: depth, the alphas, then the colours.
    fn sample_channels(&self) -> Vec<String> {
        let mut names: Vec<String> = ["Z", "A", "AR", "AG", "AB"].map(String::from).into();
        names.extend(self.colours.iter().cloned());
        names
    }

    /// A fragment's values as bits: Z, A, AR, AG, AB, then its colours (0 for a holdout).
    fn fragment_bits(&self, f: &Stored, holdout: bool) -> Vec<u32> {
        let [a, r, g, b] = f.alpha.lanes();
        let mut v = vec![
            f.z.to_bits(),
            (a as f32).to_bits(),
            (r as f32).to_bits(),
            (g as f32).to_bits(),
            (b as f32).to_bits(),
        ];
        for ch in 0..self.colours.len() {
            let c = if holdout {
                0.0
            } else {
                self.pool[f.colour + ch]
            };
            v.push(c.to_bits());
        }
        v
    }
}
