//! Grade by depth (Nuke's DeepColorCorrect): per sample, saturation, gain, offset and gamma on
//! the colour unpremultiplied by the sample's own alpha, premultiplied back, alpha untouched;
//! limited to a depth range `[near, far)` with soft edges (ramps of given widths outside it),
//! weighted by a flat mask channel and a mix. A volume that straddles an edge of the range or
//! of its ramps is cut there (as `slice` cuts) so the grade covers exactly the part inside;
//! within a ramp a piece takes the weight at its middle.
//!
//! What it keeps: a grade that changes nothing (gain 1, offset 0, gamma 1, saturation 1), a
//! weight of 0 (mask 0, mix 0, outside the range) and the samples outside it leave every bit
//! as it was; a grade limited to `[a, b)` is the slices at `a` and `b` with the middle graded.

use super::pieces::Pieces;
use crate::channel::{colour_lane, Channel, ChannelData};
use crate::error::{Error, Result};
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::Options;
use crate::validate::ValuePolicy;
use crate::window::Window;

/// A colour correction by depth (see the module docs). Per colour lane (R, G, B) gain, offset
/// and gamma; other colour channels are left as they are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grade {
    /// Multiplies the unpremultiplied colour.
    pub gain: [f32; 3],
    /// Added after the gain.
    pub offset: [f32; 3],
    /// The result `v` becomes `v^(1/gamma)` where positive (1: unchanged).
    pub gamma: [f32; 3],
    /// Around Rec. 709 luma, before the gain (1: unchanged, 0: grey).
    pub saturation: f32,
    /// The range graded in full, `[near, far)`.
    pub near: f32,
    /// The range's far end.
    pub far: f32,
    /// The width of the ramp in front of `near`, over which the grade rises from 0 to 1.
    pub near_ramp: f32,
    /// The width of the ramp behind `far`, over which it falls back to 0.
    pub far_ramp: f32,
    /// How much of the grade to apply, 0 to 1.
    pub mix: f32,
}

impl Default for Grade {
    fn default() -> Self {
        Grade {
            gain: [1.0; 3],
            offset: [0.0; 3],
            gamma: [1.0; 3],
            saturation: 1.0,
            near: f32::NEG_INFINITY,
            far: f32::INFINITY,
            near_ramp: 0.0,
            far_ramp: 0.0,
            mix: 1.0,
        }
    }
}

impl Grade {
    /// True when the correction changes no colour.
    pub fn is_identity(&self) -> bool {
        self.gain == [1.0; 3]
            && self.offset == [0.0; 3]
            && self.gamma == [1.0; 3]
            && self.saturation == 1.0
    }

    /// Refuses settings out of range: gains, offsets, saturation not finite; gammas not
    /// above 0; a mix outside 0 to 1; ramps negative or not finite; no `near < far`.
    pub(crate) fn check(&self) -> Result<()> {
        let bad = |what: &str, v: f32| Err(Error::invalid_argument(format!("grade: {what} = {v}")));
        for k in 0..3 {
            if !self.gain[k].is_finite() {
                return bad("gain", self.gain[k]);
            }
            if !self.offset[k].is_finite() {
                return bad("offset", self.offset[k]);
            }
            if !(self.gamma[k].is_finite() && self.gamma[k] > 0.0) {
                return bad("gamma (it must be above 0)", self.gamma[k]);
            }
        }
        if !self.saturation.is_finite() {
            return bad("saturation", self.saturation);
        }
        if !(0.0..=1.0).contains(&self.mix) {
            return bad("mix (it must be within 0 to 1)", self.mix);
        }
        for (what, r) in [("near ramp", self.near_ramp), ("far ramp", self.far_ramp)] {
            if !(r.is_finite() && r >= 0.0) {
                return bad(what, r);
            }
        }
        if self.near.is_nan() || self.far.is_nan() || self.near >= self.far {
            return Err(Error::invalid_argument(format!(
                "grade: a range needs near < far (got [{}, {}))",
                self.near, self.far
            )));
        }
        Ok(())
    }

    /// The weight of the range at depth `z`: 1 in `[near, far)`, rising over the near ramp and
    /// falling over the far ramp, 0 beyond.
    pub fn range_weight(&self, z: f64) -> f64 {
        let (near, far) = (f64::from(self.near), f64::from(self.far));
        let (rn, rf) = (f64::from(self.near_ramp), f64::from(self.far_ramp));
        if z >= near && z < far {
            1.0
        } else if z < near && rn > 0.0 && z >= near - rn {
            (z - (near - rn)) / rn
        } else if z >= far && rf > 0.0 && z < far + rf {
            1.0 - (z - far) / rf
        } else {
            0.0
        }
    }

    /// The depths where the weight's formula changes: cuts for the volumes across them.
    fn edges(&self) -> Vec<f32> {
        let mut e = vec![self.near, self.far];
        if self.near_ramp > 0.0 {
            e.push(self.near - self.near_ramp);
        }
        if self.far_ramp > 0.0 {
            e.push(self.far + self.far_ramp);
        }
        e.retain(|z| z.is_finite());
        e.sort_by(f32::total_cmp);
        e.dedup();
        e
    }

    /// The corrected unpremultiplied colour `c` (R, G, B) .
    fn correct(&self, c: [f64; 3]) -> [f64; 3] {
        let s = f64::from(self.saturation);
        let luma = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let mut out = [0.0; 3];
        for k in 0..3 {
            let v = luma + s * (c[k] - luma);
            let v = v * f64::from(self.gain[k]) + f64::from(self.offset[k]);
            out[k] = if v > 0.0 && self.gamma[k] != 1.0 {
                v.powf(1.0 / f64::from(self.gamma[k]))
            } else {
                v
            };
        }
        out
    }
}

/// A flat mask: the channel `channel` of `image`, read at each deep pixel's coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Mask<'a> {
    /// The flat image; its window must hold the deep image's.
    pub image: &'a FlatImage,
    /// The channel whose value (0 to 1) weights the grade.
    pub channel: &'a str,
}

impl Mask<'_> {
    /// The mask's values over `window`, row by row: refused (`what` naming the call) when
    /// the channel is missing, when the mask's window does not hold `window`, or when a value
    /// is NaN or outside 0 to 1.
    pub(crate) fn values_over(&self, window: Window, what: &str) -> Result<Vec<f32>> {
        let c = self.image.channel_index(self.channel).ok_or_else(|| {
            Error::invalid_argument(format!(
                "{what}: the mask has no channel {} (it has {})",
                self.channel,
                self.image.channel_names().join(", ")
            ))
        })?;
        let mw = self.image.window();
        let holds = mw.x_min <= window.x_min
            && mw.y_min <= window.y_min
            && mw.x_max >= window.x_max
            && mw.y_max >= window.y_max;
        if !holds && !window.is_empty() {
            return Err(Error::invalid_argument(format!(
                "{what}: the mask's window {mw:?} does not hold the image's {window:?}"
            )));
        }
        let mut out = crate::alloc::with_capacity(window.pixel_count()?)?;
        let n = self.image.channel_names().len();
        for y in window.y_min..=window.y_max {
            if window.is_empty() {
                break;
            }
            let row = (y - mw.y_min) as usize * mw.width();
            for x in window.x_min..=window.x_max {
                let m = self.image.data()[(row + (x - mw.x_min) as usize) * n + c];
                if !(0.0..=1.0).contains(&m) {
                    return Err(Error::invalid_value(format!(
                        "{what}: the mask is {m} at pixel ({x}, {y}) (it must lie within 0 to 1)"
                    )));
                }
                out.push(m);
            }
        }
        Ok(out)
    }
}

/// `image` graded by `grade` (see the module docs), weighted per pixel by `mask` when given.
pub fn grade(
    image: &DeepImage,
    grade: &Grade,
    mask: Option<Mask>,
    options: &Options,
) -> Result<DeepImage> {
    grade.check()?;
    let mask = mask
        .map(|m| m.values_over(image.window(), "grade"))
        .transpose()?;
    if grade.is_identity() || grade.mix == 0.0 {
        return Ok(image.clone());
    }
    let pieces = Pieces::new(image, image.model_under(options), options);
    let l = image.layout();
    // The colour channels graded, and which of R, G, B each is; the lanes of R, G, B.
    let graded: Vec<(usize, usize)> = l
        .colours
        .iter()
        .filter_map(|&i| match colour_lane(&image.channels()[i].name) {
            k @ 1..=3 => Some((i, k - 1)),
            _ => None,
        })
        .collect();
    let edges = grade.edges();
    let mut offsets = crate::alloc::with_capacity(image.offsets().len())?;
    offsets.push(0usize);
    let mut out: Vec<Channel> = image.channels().iter().map(Channel::empty_like).collect();
    let mut n = 0usize;
    for (p, span) in image.offsets().windows(2).enumerate() {
        let weight = f64::from(grade.mix) * mask.as_ref().map_or(1.0, |m| f64::from(m[p]));
        for s in span[0]..span[1] {
            let (front, back) = pieces.depths(s);
            if weight == 0.0 {
                pieces.copy(&mut out, s);
                n += 1;
                continue;
            }
            // The volume's pieces between the edges it straddles.
            let mut cuts = vec![front];
            if back > front {
                cuts.extend(edges.iter().copied().filter(|&e| e > front && e < back));
            }
            cuts.push(back);
            for piece in cuts.windows(2) {
                let (lo, hi) = (piece[0], piece[1]);
                if back > front {
                    pieces.cut(&mut out, s, lo, hi);
                } else {
                    pieces.copy(&mut out, s);
                }
                n += 1;
                let middle = (f64::from(lo) + f64::from(hi)) / 2.0;
                let wz = weight * grade.range_weight(middle);
                if wz > 0.0 {
                    apply(&mut out, n - 1, &graded, &pieces, grade, wz);
                }
            }
        }
        offsets.push(n);
    }
    let (img, _) = DeepImage::from_offsets(image.window(), offsets, out, ValuePolicy::Reject)?;
    Ok(img.with_volume_model(image.volume_model()))
}

/// Grades output sample `o` of `out` in place with weight `w`.
fn apply(
    out: &mut [Channel],
    o: usize,
    graded: &[(usize, usize)],
    pieces: &Pieces,
    grade: &Grade,
    w: f64,
) {
    if graded.is_empty() {
        return;
    }
    let value = |out: &[Channel], i: usize| match &out[i].data {
        ChannelData::Float(v) => f64::from(v[o]),
        ChannelData::Uint(_) => 0.0,
    };
    // The sample's alpha in each graded channel's lane, from the output piece.
    let alpha = |out: &[Channel], i: usize| -> f64 {
        let lane = pieces.lane(i).unwrap_or(0);
        pieces.piece_lane_alpha(out, lane, o)
    };
    let mut premult = [0.0f64; 3];
    let mut alphas = [1.0f64; 3];
    let mut have = [false; 3];
    for &(i, k) in graded {
        premult[k] = value(out, i);
        alphas[k] = alpha(out, i);
        have[k] = true;
    }
    let un = |k: usize| {
        if alphas[k] > 0.0 {
            premult[k] / alphas[k]
        } else {
            premult[k]
        }
    };
    let corrected = grade.correct([un(0), un(1), un(2)]);
    for &(i, k) in graded {
        if !have[k] {
            continue;
        }
        let new = if alphas[k] > 0.0 {
            corrected[k] * alphas[k]
        } else {
            corrected[k]
        };
        let v = if w == 1.0 {
            new
        } else {
            premult[k] + w * (new - premult[k])
        };
        if let ChannelData::Float(data) = &mut out[i].data {
            data[o] = v as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_images::{varied, Channels};

    fn bits(img: &DeepImage) -> Vec<(String, Vec<u32>)> {
        img.channels()
            .iter()
            .map(|c| {
                let v = match &c.data {
                    ChannelData::Float(v) => v.iter().map(|x| x.to_bits()).collect(),
                    ChannelData::Uint(v) => v.clone(),
                };
                (c.name.clone(), v)
            })
            .collect()
    }

    fn flat_bits(f: &FlatImage) -> Vec<u32> {
        f.data().iter().map(|v| v.to_bits()).collect()
    }

    /// `img` with every infinite depth moved to ±1e30.
    fn finite(img: &DeepImage) -> DeepImage {
        let mut channels = img.channels().to_vec();
        for c in channels
            .iter_mut()
            .filter(|c| c.name == "Z" || c.name == "ZBack")
        {
            if let ChannelData::Float(v) = &mut c.data {
                v.iter_mut().for_each(|z| *z = z.clamp(-1e30, 1e30));
            }
        }
        let counts: Vec<u32> = img.counts().map(|n| n as u32).collect();
        DeepImage::new(img.window(), &counts, channels).unwrap()
    }

    fn window() -> Window {
        Window::new(-3, 2, 8, 9)
    }

    #[test]
    fn what_changes_nothing_changes_no_bit() {
        let o = Options::default();
        for volumes in [false, true] {
            let img = varied(7, window(), Channels::RGBA, volumes);
            let same = grade(&img, &Grade::default(), None, &o).unwrap();
            assert_eq!(bits(&same), bits(&img));
            // A strong grade, but a mask of 0 everywhere, or a mix of 0.
            let strong = Grade {
                gain: [2.0, 0.5, 1.5],
                gamma: [2.2; 3],
                saturation: 0.3,
                ..Grade::default()
            };
            let names = vec!["m".to_string()];
            let zero = FlatImage::new(window(), names, vec![0.0; window().pixel_count().unwrap()])
                .unwrap();
            let masked = Mask {
                image: &zero,
                channel: "m",
            };
            let g = grade(&img, &strong, Some(masked), &o).unwrap();
            assert_eq!(bits(&g), bits(&img));
            let none = Grade { mix: 0.0, ..strong };
            assert_eq!(bits(&grade(&img, &none, None, &o).unwrap()), bits(&img));
            // Outside the range: nothing there to grade.
            let far = Grade {
                near: 1e6,
                far: 1e7,
                ..strong
            };
            assert_eq!(bits(&grade(&img, &far, None, &o).unwrap()), bits(&img));
        }
    }

    #[test]
    fn a_grade_of_a_range_is_the_slices_with_the_middle_graded() {
        let o = Options::default();
        for (seed, volumes) in [(3, false), (4, true), (5, true)] {
            // A slice keeps what lies before its far end, so no slice holds a point at +inf:
            // depths are kept finite here for the slices to partition every sample.
            let img = finite(&varied(seed, window(), Channels::RGBA, volumes));
            let img = crate::ops::tidy(&img, &o).unwrap();
            let g = Grade {
                gain: [1.7, 0.4, 1.1],
                offset: [0.01, 0.0, -0.02],
                gamma: [1.8, 1.0, 0.7],
                saturation: 0.6,
                near: 0.3,
                far: 0.7,
                ..Grade::default()
            };
            let graded = grade(&img, &g, None, &o).unwrap();
            let all = Grade {
                near: f32::NEG_INFINITY,
                far: f32::INFINITY,
                ..g
            };
            let front = crate::ops::slice(&img, f32::NEG_INFINITY, g.near, &o).unwrap();
            let middle = crate::ops::slice(&img, g.near, g.far, &o).unwrap();
            let back = crate::ops::slice(&img, g.far, f32::INFINITY, &o).unwrap();
            let middle = grade(&middle, &all, None, &o).unwrap();
            let merged = crate::ops::merge(&[&front, &middle, &back], &o).unwrap();
            assert_eq!(
                flat_bits(&crate::ops::flatten(&graded, &o).unwrap()),
                flat_bits(&crate::ops::flatten(&merged, &o).unwrap()),
                "seed {seed}"
            );
        }
    }

    #[test]
    fn a_point_by_hand_and_in_a_ramp() {
        let w = Window::new(0, 0, 1, 0);
        let img = DeepImage::new(
            w,
            &[1, 1],
            vec![
                Channel::float("Z", vec![5.0, 0.5]),
                Channel::float("A", vec![0.5, 0.5]),
                Channel::float("R", vec![0.2, 0.2]),
                Channel::float("G", vec![0.1, 0.1]),
                Channel::float("B", vec![0.0, 0.0]),
            ],
        )
        .unwrap();
        let g = Grade {
            gain: [2.0; 3],
            near: 1.0,
            far: 10.0,
            near_ramp: 2.0,
            ..Grade::default()
        };
        let out = grade(&img, &g, None, &Options::default()).unwrap();
        let r = out.float("R").unwrap();
        // Inside: 0.2 / 0.5 = 0.4, gained 0.8, premultiplied 0.4.
        assert_eq!(r[0], 0.4);
        // At 0.5, three quarters up the ramp from -1 to 1: 0.2 + 0.75 * (0.4 - 0.2).
        assert!((f64::from(r[1]) - 0.35).abs() < 1e-7, "{}", r[1]);
        assert_eq!(out.float("A").unwrap(), img.float("A").unwrap());
    }

    #[test]
    fn volumes_across_an_edge_are_cut_there() {
        let w = Window::new(0, 0, 0, 0);
        let img = DeepImage::new(
            w,
            &[1],
            vec![
                Channel::float("Z", vec![0.0]),
                Channel::float("ZBack", vec![4.0]),
                Channel::float("A", vec![0.8]),
                Channel::float("R", vec![0.4]),
                Channel::float("G", vec![0.4]),
                Channel::float("B", vec![0.4]),
            ],
        )
        .unwrap();
        let g = Grade {
            gain: [0.0; 3],
            near: 1.0,
            far: 3.0,
            ..Grade::default()
        };
        let out = grade(&img, &g, None, &Options::default()).unwrap();
        assert_eq!(out.float("Z").unwrap(), &[0.0, 1.0, 3.0]);
        assert_eq!(out.float("ZBack").unwrap(), &[1.0, 3.0, 4.0]);
        let r = out.float("R").unwrap();
        assert!(r[0] > 0.0 && r[1] == 0.0 && r[2] > 0.0, "{r:?}");
    }

    #[test]
    fn bad_settings_and_masks_are_refused() {
        let img = varied(1, window(), Channels::RGBA, false);
        let o = Options::default();
        for g in [
            Grade {
                gamma: [0.0, 1.0, 1.0],
                ..Grade::default()
            },
            Grade {
                mix: 1.5,
                ..Grade::default()
            },
            Grade {
                gain: [f32::NAN, 1.0, 1.0],
                ..Grade::default()
            },
            Grade {
                near: 2.0,
                far: 1.0,
                ..Grade::default()
            },
            Grade {
                near_ramp: -1.0,
                ..Grade::default()
            },
        ] {
            assert!(grade(&img, &g, None, &o).is_err(), "{g:?}");
        }
        let small =
            FlatImage::new(Window::new(0, 2, 1, 3), vec!["m".into()], vec![1.0; 4]).unwrap();
        let m = Mask {
            image: &small,
            channel: "m",
        };
        let e = grade(&img, &Grade::default(), Some(m), &o).unwrap_err();
        assert!(e.message().contains("does not hold"), "{e}");
        let m = Mask {
            image: &small,
            channel: "x",
        };
        assert!(grade(&img, &Grade::default(), Some(m), &o).is_err());
        // A mask value that is NaN or outside 0 to 1 is refused, even for a grade that
        // would change nothing.
        for bad in [f32::NAN, -0.25, 1.5] {
            let mut values = vec![0.5; window().pixel_count().unwrap()];
            values[7] = bad;
            let f = FlatImage::new(window(), vec!["m".into()], values).unwrap();
            let m = Mask {
                image: &f,
                channel: "m",
            };
            let e = grade(&img, &Grade::default(), Some(m), &o).unwrap_err();
            assert!(e.message().contains("must lie within 0 to 1"), "{e}");
        }
    }
}
