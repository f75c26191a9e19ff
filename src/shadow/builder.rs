//! Shadow maps from the fragments a renderer emits looking from a light: points or volume
//! spans with mono or coloured alpha, per pixel, in any order. They are sorted per pixel
//! (stably, so coincident fragments keep their order) into a deep image of visibility, which
//! is then made a map exactly as [`ShadowMap::from_image`] makes one.

use super::ShadowMap;
use crate::channel::Channel;
use crate::error::{Error, ErrorKind, Result};
use crate::image::DeepImage;
use crate::options::Options;
use crate::render::Alpha;
use crate::window::Window;

/// One fragment: pixel index, depth range (`zback == z` for a point) and alpha per lane.
#[derive(Clone, Copy, Debug)]
struct Fragment {
    pixel: usize,
    z: f32,
    zback: f32,
    alpha: [f32; 3],
}

/// Collects fragments for a `width`×`height` map (pixel (0, 0) at the window's origin).
#[derive(Clone, Debug)]
pub struct Builder {
    window: Window,
    coloured: bool,
    volumes: bool,
    fragments: Vec<Fragment>,
}

impl Builder {
    /// A builder for a mono (`A`) or `coloured` (`AR, AG, AB`) map.
    pub fn new(width: u32, height: u32, coloured: bool) -> Result<Builder> {
        Ok(Builder {
            window: Window::from_origin(0, 0, width, height)?,
            coloured,
            volumes: false,
            fragments: Vec::new(),
        })
    }

    /// Adds a point fragment at depth `z`.
    pub fn add(&mut self, x: u32, y: u32, z: f32, alpha: Alpha) -> Result<()> {
        self.add_volume(x, y, z, z, alpha)
    }

    /// Adds a volume fragment over `[z, zback]` (a point when `zback == z`).
    pub fn add_volume(&mut self, x: u32, y: u32, z: f32, zback: f32, alpha: Alpha) -> Result<()> {
        let (xi, yi) = (i32::try_from(x), i32::try_from(y));
        let pixel = match (xi, yi) {
            (Ok(x), Ok(y)) => self.window.index(x, y),
            _ => None,
        }
        .ok_or_else(|| {
            Error::invalid_argument(format!("fragment at pixel ({x}, {y}) is outside the map"))
        })?;
        if z.is_nan() || zback.is_nan() || zback < z {
            return Err(Error::invalid_value(format!(
                "fragment depth [{z}, {zback}]: depths must be numbers with zback >= z"
            )));
        }
        let alpha = match (alpha, self.coloured) {
            (Alpha::Mono(a), _) => [a; 3],
            (Alpha::Rgb(rgb), true) => rgb,
            (Alpha::Rgb(_), false) => {
                return Err(Error::invalid_argument(
                    "coloured alpha added to a mono shadow map builder",
                ))
            }
        };
        if alpha.iter().any(|a| !(0.0..=1.0).contains(a)) {
            return Err(Error::invalid_value(format!(
                "fragment alpha {alpha:?} is not in [0, 1]"
            )));
        }
        let bytes = (self.fragments.len() as u64 + 1) * std::mem::size_of::<Fragment>() as u64;
        if bytes > crate::memory_limit() {
            return Err(Error::new(
                ErrorKind::OutOfMemory,
                "the fragments exceed the memory limit",
            ));
        }
        self.fragments
            .try_reserve(1)
            .map_err(|_| Error::new(ErrorKind::OutOfMemory, "cannot store another fragment"))?;
        self.volumes |= zback > z;
        self.fragments.push(Fragment {
            pixel,
            z,
            zback,
            alpha,
        });
        Ok(())
    }

    /// The fragments as a deep image of visibility, sorted per pixel by depth (stable): `Z`,
    /// `ZBack` when some fragment is a volume, and `A` or `AR, AG, AB`.
    pub fn image(&self) -> Result<DeepImage> {
        let pixels = self.window.pixel_count()?;
        // Count, prefix-sum, place: each pixel's fragments in arrival order.
        let mut counts = crate::alloc::filled(pixels, 0u32)?;
        for f in &self.fragments {
            counts[f.pixel] = counts[f.pixel]
                .checked_add(1)
                .ok_or_else(|| Error::overflow("fragments in one pixel"))?;
        }
        let mut next = crate::alloc::with_capacity(pixels + 1)?;
        next.push(0usize);
        for &c in &counts {
            next.push(next[next.len() - 1] + c as usize);
        }
        let mut placed = crate::alloc::filled(self.fragments.len(), 0usize)?;
        for (i, f) in self.fragments.iter().enumerate() {
            placed[next[f.pixel]] = i;
            next[f.pixel] += 1;
        }
        let mut start = 0;
        for &c in &counts {
            let end = start + c as usize;
            let frags = &self.fragments;
            placed[start..end].sort_by(|&a, &b| {
                frags[a]
                    .z
                    .total_cmp(&frags[b].z)
                    .then(frags[a].zback.total_cmp(&frags[b].zback))
            });
            start = end;
        }
        let column = |f: &dyn Fn(&Fragment) -> f32| -> Result<Vec<f32>> {
            let mut v = crate::alloc::with_capacity(placed.len())?;
            v.extend(placed.iter().map(|&i| f(&self.fragments[i])));
            Ok(v)
        };
        let mut channels = vec![Channel::float("Z", column(&|f| f.z)?)];
        if self.volumes {
            channels.push(Channel::float("ZBack", column(&|f| f.zback)?));
        }
        if self.coloured {
            for (l, name) in ["AR", "AG", "AB"].into_iter().enumerate() {
                channels.push(Channel::float(name, column(&|f| f.alpha[l])?));
            }
        } else {
            channels.push(Channel::float("A", column(&|f| f.alpha[0])?));
        }
        DeepImage::new(self.window, &counts, channels)
    }

    /// The shadow map of the fragments: [`Builder::image`] made a map by
    /// [`ShadowMap::from_image`].
    pub fn finish(&self, options: &Options) -> Result<ShadowMap> {
        ShadowMap::from_image(&self.image()?, options)
    }
}
