//! Deep shadow maps (seed §5): deep images of visibility only, mono (`A`) or coloured
//! (`AR, AG, AB`). Built from deep images (colour dropped, samples tidied), merged like any
//! deep image (eq. 1 applied to v: transmittances multiply), and looked up at (x, y, z) with
//! the model's depth interpolation, alone or filtered over pixels (bilinear, percentage-closer
//! style: the lookups of the four nearest pixels, weighted).

use crate::channel::{Channel, LANES};
use crate::error::Result;
use crate::image::DeepImage;
use crate::ops;
use crate::options::Options;
use crate::plan::Part;
use crate::sweep::{Scratch, Sweep};
use crate::window::Window;

/// A deep shadow map: a visibility-only deep image and the options it is read with.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowMap {
    image: DeepImage,
    options: Options,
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
    pub fn from_image(image: &DeepImage, options: &Options) -> Result<ShadowMap> {
        let vis = visibility_only(image)?;
        Ok(ShadowMap {
            image: ops::tidy(&vis, options)?,
            options: *options,
        })
    }

    /// The merge of shadow maps (and of the occluders they came from): transmittances
    /// multiply at every depth.
    pub fn merge(maps: &[&ShadowMap], options: &Options) -> Result<ShadowMap> {
        let images: Vec<&DeepImage> = maps.iter().map(|m| &m.image).collect();
        Ok(ShadowMap {
            image: ops::merge(&images, options)?,
            options: *options,
        })
    }

    /// The map as a deep image (alpha channels only), e.g. to write as a deep EXR.
    pub fn image(&self) -> &DeepImage {
        &self.image
    }

    /// A map from a deep image that already holds visibility (read back from a file).
    pub fn from_visibility(image: DeepImage, options: &Options) -> Result<ShadowMap> {
        Ok(ShadowMap {
            image: visibility_only(&image)?,
            options: *options,
        })
    }

    /// The pixel window.
    pub fn window(&self) -> Window {
        self.image.window()
    }

    /// Transmittance (R, G, B; equal for a mono map) at `depth` through pixel (`x`, `y`);
    /// 1 outside the window.
    pub fn transmittance(&self, x: i32, y: i32, depth: f32) -> Result<[f64; 3]> {
        let inputs = [(&self.image, Part::Element)];
        let sweep = Sweep::new(&inputs, &self.options)?;
        let t = sweep.transmittance_at(x, y, depth, &mut Scratch::default());
        Ok([t[1], t[2], t[3]])
    }

    /// Bilinear (percentage-closer) lookup at continuous image coordinates (`u`, `v`)
    /// (pixel (x, y) covers [x, x+1) × [y, y+1)): the lookups of the four nearest pixel
    /// centres, weighted by distance.
    pub fn filtered(&self, u: f64, v: f64, depth: f32) -> Result<[f64; 3]> {
        let inputs = [(&self.image, Part::Element)];
        let sweep = Sweep::new(&inputs, &self.options)?;
        let mut scratch = Scratch::default();
        let (fx, fy) = (u - 0.5, v - 0.5);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (wx, wy) = (fx - x0, fy - y0);
        let mut out = [0.0f64; 3];
        for (dx, dy, w) in [
            (0, 0, (1.0 - wx) * (1.0 - wy)),
            (1, 0, wx * (1.0 - wy)),
            (0, 1, (1.0 - wx) * wy),
            (1, 1, wx * wy),
        ] {
            if w == 0.0 {
                continue;
            }
            let t = sweep.transmittance_at(x0 as i32 + dx, y0 as i32 + dy, depth, &mut scratch);
            for (o, l) in out.iter_mut().zip(&t[1..LANES]) {
                *o += w * l;
            }
        }
        Ok(out)
    }
}
