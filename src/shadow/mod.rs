//! Deep shadow maps (seed §5): deep images of visibility only, mono (`A`) or coloured
//! (`AR, AG, AB`). Built from deep images (colour dropped, samples tidied), merged like any
//! deep image (eq. 1 applied to v: transmittances multiply), and looked up at (x, y, z) with
//! the model's depth interpolation, alone or filtered over pixels (bilinear, percentage-closer
//! style: the lookups of the four nearest pixels, weighted).
//!
//! The volume model a map is read with is part of its options. A deep EXR file does not
//! record it: whoever reads a map back with [`ShadowMap::from_visibility`] passes the model
//! it was made with (exponential unless said otherwise, as every deep EXR reader assumes).

mod builder;
mod lookup;

pub use builder::Builder;

use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::ops;
use crate::options::{Model, Options};
use crate::reduction::Reduction;
use crate::render::Compositor;
use crate::window::Window;
use lookup::Lookup;

/// A deep shadow map: a visibility-only deep image, the options it is read with, and the
/// index its lookups use.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowMap {
    image: DeepImage,
    options: Options,
    lookup: Lookup,
}

/// Keeps the depth and alpha channels of `image`.
fn visibility_only(image: &DeepImage) -> Result<DeepImage> {
    let l = image.layout();
    let keep: Vec<usize> = std::iter::once(l.z)
        .chain(l.zback)
        .chain(l.alpha)
        .chain(l.coloured_alpha.into_iter().flatten())
        .collect();
    let channels: Vec<Channel> = keep.iter().map(|&i| image.channels()[i].clone()).collect();
    let counts: Vec<u32> = image
        .counts()
        .map(|n| u32::try_from(n).unwrap_or(u32::MAX))
        .collect();
    DeepImage::new(image.window(), &counts, channels)
}

impl ShadowMap {
    /// The shadow map of a deep image (what a light sees): its visibility, tidied.
    /// Refused for samples with partial subpixel masks or flags (a map's lookups take every
    /// sample to cover its pixel), unless subpixel compositing is off.
    pub fn from_image(image: &DeepImage, options: &Options) -> Result<ShadowMap> {
        crate::subpixel::refuse_masks(image, options, "a shadow map")?;
        let vis = visibility_only(image)?.with_volume_model(image.volume_model());
        ShadowMap::indexed(ops::tidy(&vis, options)?, options)
    }

    /// The merge of shadow maps (and of the occluders they came from): transmittances
    /// multiply at every depth.
    pub fn merge(maps: &[&ShadowMap], options: &Options) -> Result<ShadowMap> {
        let images: Vec<&DeepImage> = maps.iter().map(|m| &m.image).collect();
        ShadowMap::indexed(ops::merge(&images, options)?, options)
    }

    /// The map as a deep image (alpha channels only), e.g. to write as a deep EXR.
    pub fn image(&self) -> &DeepImage {
        &self.image
    }

    /// A map from a deep image that already holds visibility (read back from a file).
    pub fn from_visibility(image: DeepImage, options: &Options) -> Result<ShadowMap> {
        crate::subpixel::refuse_masks(&image, options, "a shadow map")?;
        ShadowMap::indexed(visibility_only(&image)?, options)
    }

    /// The shadow map of what a recording compositor was fed, at subpixel resolution (the
    /// window of [`Compositor::finish_deep`]): every fragment, element or holdout, occludes
    /// the light. The map is mono when every fragment's alpha was.
    pub fn from_compositor(compositor: &Compositor, options: &Options) -> Result<ShadowMap> {
        let (elements, holdouts) = compositor.finish_deep()?;
        ShadowMap::from_image(&occluders(&elements, &holdouts)?, options)
    }

    fn indexed(image: DeepImage, options: &Options) -> Result<ShadowMap> {
        Ok(ShadowMap {
            lookup: Lookup::new(&image, image.model_under(options))?,
            image,
            options: *options,
        })
    }

    /// The map with fewer samples, its transmittance within `tolerance` (finite, > 0) of
    /// this one's at every f32 depth of every pixel and lane ([`crate::compress()`] on the
    /// visibility: a piecewise-linear fit written as linear-model samples). The result is
    /// read with [`Model::Linear`] whatever this map's model; the report's `max_error` is the
    /// verified bound on the transmittance.
    pub fn compress(&self, tolerance: f64) -> Result<(ShadowMap, Reduction)> {
        let (image, report) = crate::compress(&self.image, tolerance, &self.options)?;
        let options = Options {
            model: Model::Linear,
            ..self.options
        };
        Ok((
            ShadowMap::indexed(visibility_only(&image)?, &options)?,
            report,
        ))
    }

    /// The options the map is read with (its volume model above all).
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// The pixel window.
    pub fn window(&self) -> Window {
        self.image.window()
    }

    /// Transmittance (R, G, B; equal for a mono map) at `depth` through pixel (`x`, `y`);
    /// 1 outside the window. A NaN depth is an error.
    pub fn transmittance(&self, x: i32, y: i32, depth: f32) -> Result<[f64; 3]> {
        check_depth(depth)?;
        Ok(self.lookup.at(x, y, depth))
    }

    /// Many lookups at once, in parallel on `options.threads` workers: `out[i]` is the
    /// transmittance at `queries[i] = (x, y, depth)`. Nothing is written when a depth is NaN.
    pub fn transmittance_many(
        &self,
        queries: &[(i32, i32, f32)],
        out: &mut [[f64; 3]],
    ) -> Result<()> {
        if queries.len() != out.len() {
            return Err(Error::invalid_argument(format!(
                "{} queries for {} results",
                queries.len(),
                out.len()
            )));
        }
        for q in queries {
            check_depth(q.2)?;
        }
        const CHUNK: usize = 4096;
        crate::parallel::for_each_row(
            self.options.threads,
            out,
            CHUNK,
            || (),
            |_, row, chunk| {
                for (o, &(x, y, z)) in chunk.iter_mut().zip(&queries[row * CHUNK..]) {
                    *o = self.lookup.at(x, y, z);
                }
            },
        );
        Ok(())
    }

    /// Bilinear (percentage-closer) lookup at continuous image coordinates (`u`, `v`)
    /// (pixel (x, y) covers [x, x+1) × [y, y+1)): the lookups of the four nearest pixel
    /// centres, weighted by distance. Coordinates must be finite and the depth a number.
    pub fn filtered(&self, u: f64, v: f64, depth: f32) -> Result<[f64; 3]> {
        check_depth(depth)?;
        if !u.is_finite() || !v.is_finite() {
            return Err(Error::invalid_value(format!(
                "lookup at ({u}, {v}): coordinates must be finite"
            )));
        }
        let (fx, fy) = (u - 0.5, v - 0.5);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (wx, wy) = (fx - x0, fy - y0);
        let mut out = [0.0f64; 3];
        for (dx, dy, w) in [
            (0.0, 0.0, (1.0 - wx) * (1.0 - wy)),
            (1.0, 0.0, wx * (1.0 - wy)),
            (0.0, 1.0, (1.0 - wx) * wy),
            (1.0, 1.0, wx * wy),
        ] {
            if w == 0.0 {
                continue;
            }
            let t = match (pixel(x0 + dx), pixel(y0 + dy)) {
                (Some(x), Some(y)) => self.lookup.at(x, y, depth),
                _ => [1.0; 3],
            };
            for (o, l) in out.iter_mut().zip(t) {
                *o += w * l;
            }
        }
        Ok(out)
    }
}

/// A pixel coordinate, or `None` past the 32-bit range (outside every window).
fn pixel(c: f64) -> Option<i32> {
    (c >= f64::from(i32::MIN) && c <= f64::from(i32::MAX)).then_some(c as i32)
}

fn check_depth(depth: f32) -> Result<()> {
    if depth.is_nan() {
        return Err(Error::invalid_value("shadow lookup at a NaN depth"));
    }
    Ok(())
}

/// The samples of two images with equal windows and Z, A, AR, AG, AB channels (a
/// compositor's elements and holdouts), pixel by pixel, as one visibility image; mono when
/// every sample's AR, AG and AB equal its A.
fn occluders(a: &DeepImage, b: &DeepImage) -> Result<DeepImage> {
    let col = |img: &DeepImage, name: &str| -> Result<Vec<f32>> {
        img.float(name)
            .map(<[f32]>::to_vec)
            .ok_or_else(|| Error::invalid_argument(format!("recorded fragments lack {name}")))
    };
    let names = ["Z", "A", "AR", "AG", "AB"];
    let (ca, cb): (Vec<Vec<f32>>, Vec<Vec<f32>>) = (
        names.iter().map(|n| col(a, n)).collect::<Result<_>>()?,
        names.iter().map(|n| col(b, n)).collect::<Result<_>>()?,
    );
    let mono = [&ca, &cb].iter().all(|c| {
        (0..c[0].len()).all(|i| c[2][i] == c[1][i] && c[3][i] == c[1][i] && c[4][i] == c[1][i])
    });
    let keep: &[usize] = if mono { &[0, 1] } else { &[0, 2, 3, 4] };
    let total = a.total_samples() + b.total_samples();
    let mut data: Vec<Vec<f32>> = keep
        .iter()
        .map(|_| crate::alloc::with_capacity(total))
        .collect::<Result<_>>()?;
    let mut counts = crate::alloc::with_capacity(a.offsets().len().saturating_sub(1))?;
    for p in 0..a.offsets().len().saturating_sub(1) {
        let (ra, rb) = (
            a.offsets()[p]..a.offsets()[p + 1],
            b.offsets()[p]..b.offsets()[p + 1],
        );
        for (out, &k) in data.iter_mut().zip(keep) {
            out.extend_from_slice(&ca[k][ra.clone()]);
            out.extend_from_slice(&cb[k][rb.clone()]);
        }
        let n = ra.len() + rb.len();
        counts.push(u32::try_from(n).map_err(|_| Error::overflow("fragments in one subpixel"))?);
    }
    let channels = keep
        .iter()
        .zip(data)
        .map(|(&k, d)| Channel::float(names[k], d))
        .collect();
    DeepImage::new(a.window(), &counts, channels)
}
