//! Deepen: a flat image made deep, one sample per pixel (Nuke's DeepFromImage, Gaffer's
//! FlatToDeep, `oiiotool --deepen`). The sample sits at the pixel's `Z` (or a constant depth),
//! as a point, or as a volume reaching to its `ZBack` or a given thickness behind; it carries
//! the pixel's alpha, colours and ids as they are. A single sample flattens to its own values,
//! so the flatten of a deepened point image is the flat image, bit for bit.

use crate::channel::{Channel, ChannelData, SampleType};
use crate::error::{Error, Result};
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::Model;
use crate::validate::ValuePolicy;

/// Where each pixel's sample lies in depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DepthFrom {
    /// The flat image's `Z` channel (and `ZBack`, when it has one and no thickness is given).
    Channels,
    /// This depth for every pixel (the image's `Z` and `ZBack`, if any, are not samples then).
    Constant(f32),
}

/// How to deepen a flat image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deepen {
    /// The sample's front depth.
    pub depth: DepthFrom,
    /// A volume of this extent behind the front (0: points, or the `ZBack` channel's).
    pub thickness: f32,
    /// The model volumes are read with, recorded on the result.
    pub model: Model,
    /// Pixels whose alpha and colours are all 0 get a sample too (default: none).
    pub keep_empty: bool,
}

impl Default for Deepen {
    fn default() -> Self {
        Deepen {
            depth: DepthFrom::Channels,
            thickness: 0.0,
            model: Model::default(),
            keep_empty: false,
        }
    }
}

/// `flat` as a deep image over its window: one sample per pixel that holds anything (see
/// [`Deepen`]); `Z`/`ZBack` become the sample's depths, every other float channel keeps its
/// name (alpha as alpha, the rest as colours premultiplied as they are), id channels are
/// carried. Refused: no depth (no `Z` channel and no constant), a thickness that is negative
/// or not finite, a pixel with something to show at a depth that is NaN or infinite. An
/// empty pixel kept by [`Deepen::keep_empty`] at a depth that is not finite (a flatten's
/// +inf where nothing is seen) gets no sample.
pub fn deepen(flat: &FlatImage, how: &Deepen) -> Result<DeepImage> {
    if !(how.thickness.is_finite() && how.thickness >= 0.0) {
        return Err(Error::invalid_argument(format!(
            "deepen: a thickness of {} (it must be finite and at least 0)",
            how.thickness
        )));
    }
    if let DepthFrom::Constant(z) = how.depth {
        if !z.is_finite() {
            return Err(Error::invalid_argument(format!(
                "deepen: a constant depth of {z}"
            )));
        }
    }
    let names = flat.channel_names();
    let find = |n: &str| names.iter().position(|c| c == n);
    let (z_at, zback_at) = (find("Z"), find("ZBack"));
    if how.depth == DepthFrom::Channels && z_at.is_none() {
        return Err(Error::invalid_argument(
            "deepen: the flat image has no Z channel; give a constant depth",
        ));
    }
    let depth_channel = |i: usize| Some(i) == z_at || Some(i) == zback_at;
    let values: Vec<usize> = (0..names.len()).filter(|&i| !depth_channel(i)).collect();
    let n = names.len();
    let nid = flat.id_names().len();
    let pixels = flat.window().pixel_count()?;
    let back_channel =
        how.thickness == 0.0 && how.depth == DepthFrom::Channels && zback_at.is_some();
    let volumes = how.thickness > 0.0 || back_channel;
    let mut counts = crate::alloc::filled(pixels, 0u32)?;
    let mut z = Vec::new();
    let mut zb = Vec::new();
    let mut cols: Vec<Vec<f32>> = vec![Vec::new(); values.len()];
    let mut ids: Vec<Vec<u32>> = vec![Vec::new(); nid];
    for (p, count) in counts.iter_mut().enumerate() {
        let px = &flat.data()[p * n..(p + 1) * n];
        let shows = values.iter().any(|&i| px[i] != 0.0);
        if !shows && !how.keep_empty {
            continue;
        }
        let front = match how.depth {
            DepthFrom::Constant(c) => c,
            DepthFrom::Channels => px[z_at.unwrap_or(0)],
        };
        let back = match (back_channel, zback_at) {
            (true, Some(b)) => px[b].max(front),
            _ => front + how.thickness,
        };
        if !front.is_finite() || !back.is_finite() {
            if !shows {
                // An empty pixel kept at no finite depth: there is nowhere to put it.
                continue;
            }
            let (w, x, y) = (
                flat.window(),
                p % flat.window().width(),
                p / flat.window().width(),
            );
            return Err(Error::invalid_value(format!(
                "deepen: pixel ({}, {}) has alpha or colour at depth {front} (to {back}); give a \
                 constant depth or drop the pixel",
                w.x_min + x as i32,
                w.y_min + y as i32
            )));
        }
        *count = 1;
        z.push(front);
        zb.push(back);
        for (c, &i) in cols.iter_mut().zip(&values) {
            c.push(px[i]);
        }
        for (k, id) in ids.iter_mut().enumerate() {
            id.push(flat.ids()[p * nid + k]);
        }
    }
    let mut channels = vec![Channel::float("Z", z)];
    if volumes {
        channels.push(Channel::float("ZBack", zb));
    }
    for (c, &i) in cols.into_iter().zip(&values) {
        channels.push(Channel {
            name: names[i].clone(),
            sample_type: SampleType::Float,
            data: ChannelData::Float(c),
        });
    }
    for (k, id) in ids.into_iter().enumerate() {
        channels.push(Channel::uint(flat.id_names()[k].clone(), id));
    }
    let (image, _) = DeepImage::with_policy(flat.window(), &counts, channels, ValuePolicy::Reject)?;
    Ok(image.with_volume_model(volumes.then_some(how.model)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::{DepthMode, Options};
    use crate::window::Window;

    /// The values of channel `name`, pixel by pixel.
    fn values(f: &FlatImage, name: &str) -> Vec<f32> {
        let (c, n) = (f.channel_index(name).unwrap(), f.channel_names().len());
        f.data().iter().skip(c).step_by(n).copied().collect()
    }

    fn flat(values: &[[f32; 5]]) -> FlatImage {
        let names = ["R", "G", "B", "A", "Z"].map(String::from).to_vec();
        let w = Window::new(3, -1, 3 + values.len() as i32 - 1, -1);
        FlatImage::new(w, names, values.iter().flatten().copied().collect()).unwrap()
    }

    #[test]
    fn a_deepened_point_image_flattens_to_itself_bit_for_bit() {
        let f = flat(&[
            [0.1, 0.2, 0.3, 0.4, 5.0],
            [0.0, 0.0, 0.0, 0.0, f32::INFINITY],
            [0.7, 0.0, 0.25, 1.0, 2.5],
            [0.3, 0.1, 0.0, 0.0, 8.0], // additive: colour without alpha
        ]);
        let deep = deepen(&f, &Deepen::default()).unwrap();
        assert_eq!(deep.counts().collect::<Vec<_>>(), [1, 0, 1, 1]);
        for depth in [DepthMode::Front, DepthMode::Opaque, DepthMode::Weighted] {
            let o = Options {
                depth,
                ..Options::default()
            };
            let back = crate::ops::flatten(&deep, &o).unwrap();
            for name in ["R", "G", "B", "A"] {
                let (a, b) = (values(&back, name), values(&f, name));
                assert_eq!(
                    a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    b.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    "{name}, {depth:?}"
                );
            }
        }
        let front = crate::ops::flatten(&deep, &Options::default()).unwrap();
        // Front depth: the sample's, where alpha is seen; nothing seen, +inf.
        assert_eq!(
            values(&front, "Z"),
            vec![5.0, f32::INFINITY, 2.5, f32::INFINITY]
        );
    }

    #[test]
    fn volumes_of_a_thickness_and_constant_depths() {
        let f = flat(&[[0.1, 0.2, 0.3, 0.4, 5.0], [0.0; 5]]);
        let how = Deepen {
            depth: DepthFrom::Constant(10.0),
            thickness: 2.0,
            model: Model::Linear,
            keep_empty: true,
        };
        let d = deepen(&f, &how).unwrap();
        assert_eq!(d.counts().collect::<Vec<_>>(), [1, 1]);
        assert_eq!(d.float("Z").unwrap(), &[10.0, 10.0]);
        assert_eq!(d.float("ZBack").unwrap(), &[12.0, 12.0]);
        assert_eq!(d.volume_model(), Some(Model::Linear));
        // A volume alone flattens to its own alpha and colour under either model.
        for model in [Model::Linear, Model::Exponential] {
            let o = Options {
                model,
                ..Options::default()
            };
            let back = crate::ops::flatten(&d.clone().with_volume_model(None), &o).unwrap();
            assert_eq!(values(&back, "A"), vec![0.4, 0.0]);
            assert_eq!(values(&back, "G"), vec![0.2, 0.0]);
        }
    }

    #[test]
    fn bad_settings_and_depths_are_refused() {
        let f = flat(&[[0.1, 0.2, 0.3, 0.4, f32::NAN]]);
        assert!(deepen(&f, &Deepen::default()).is_err(), "NaN depth");
        let bad = Deepen {
            thickness: -1.0,
            ..Deepen::default()
        };
        assert!(deepen(&flat(&[[0.0; 5]]), &bad).is_err());
        let names = ["R", "A"].map(String::from).to_vec();
        let no_z = FlatImage::new(Window::new(0, 0, 0, 0), names, vec![0.5, 0.5]).unwrap();
        let e = deepen(&no_z, &Deepen::default()).unwrap_err();
        assert!(e.message().contains("no Z channel"), "{e}");
        let constant = Deepen {
            depth: DepthFrom::Constant(1.0),
            ..Deepen::default()
        };
        assert_eq!(deepen(&no_z, &constant).unwrap().total_samples(), 1);
        // Kept empty pixels at a flatten's +inf get no sample; finite ones do.
        let keep = Deepen {
            keep_empty: true,
            ..Deepen::default()
        };
        let f = flat(&[
            [0.0, 0.0, 0.0, 0.0, f32::INFINITY],
            [0.0, 0.0, 0.0, 0.0, 3.0],
        ]);
        assert_eq!(
            deepen(&f, &keep).unwrap().counts().collect::<Vec<_>>(),
            [0, 1]
        );
    }
}
