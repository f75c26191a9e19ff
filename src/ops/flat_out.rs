//! Flat output of a composite: colour, alpha lanes and one depth per pixel.

use super::check_inputs;
use crate::channel::LANES;
use crate::error::Result;
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::options::{DepthMode, Options};
use crate::parallel;
use crate::plan::{Part, Plan};
use crate::sweep::{Scratch, Sweep};

/// Output channel names: colours, `A`, coloured alphas when present, then `Z`.
fn flat_channels(plan: &Plan) -> Vec<String> {
    let mut names = plan.colour_names.clone();
    names.push("A".into());
    if plan.lanes > 1 {
        names.extend(plan.coloured_names.iter().cloned());
    }
    names.push("Z".into());
    names
}

/// Per-pixel depth tracking for [`DepthMode`].
struct Depth {
    mode: DepthMode,
    z: f64,
    weight: f64,
    done: bool,
}

impl Depth {
    fn new(mode: DepthMode) -> Self {
        Depth {
            mode,
            z: 0.0,
            weight: 0.0,
            done: false,
        }
    }

    /// Records an event over [`z`, `zback`] (equal for points) that added `seen` to lane 0,
    /// leaving it at `accumulated`. A volume piece counts at its middle for the weighted mean
    /// and at its back for the opaque depth (where it has finished covering).
    fn add(&mut self, z: f32, zback: f32, seen: f64, accumulated: f64) {
        if self.done || seen <= 0.0 {
            return;
        }
        match self.mode {
            DepthMode::Front => {
                self.z = f64::from(z);
                self.done = true;
            }
            DepthMode::Opaque => {
                if accumulated as f32 >= 1.0 {
                    self.z = f64::from(zback);
                    self.done = true;
                }
            }
            DepthMode::Weighted => {
                self.z += seen * (f64::from(z) + f64::from(zback)) / 2.0;
                self.weight += seen;
            }
        }
    }

    fn value(&self) -> f32 {
        match self.mode {
            DepthMode::Weighted if self.weight > 0.0 => (self.z / self.weight) as f32,
            _ if self.done => self.z as f32,
            _ => f32::INFINITY,
        }
    }
}

/// Composites `inputs` to a flat image over the union of their windows.
pub fn composite_flat(inputs: &[(&DeepImage, Part)], options: &Options) -> Result<FlatImage> {
    check_inputs(inputs)?;
    let sweep = Sweep::new(inputs, options)?;
    let plan = &sweep.plan;
    let window = plan.window;
    let names = flat_channels(plan);
    let nch = names.len();
    let ncol = plan.colour_names.len();
    let lanes = plan.lanes;
    let mut data = crate::alloc::filled(window.pixel_count()? * nch, 0.0f32)?;
    let width = window.width();
    parallel::for_each_row(
        options.threads,
        &mut data,
        width * nch,
        Scratch::default,
        |scratch, row, out| {
            let y = window.y_min + row as i32;
            let mut colour = vec![0.0f64; ncol];
            for (px, pixel) in out.chunks_exact_mut(nch).enumerate() {
                let x = window.x_min + px as i32;
                colour.iter_mut().for_each(|c| *c = 0.0);
                let mut alpha = [0.0f64; LANES];
                let mut depth = Depth::new(options.depth);
                sweep.pixel(x, y, scratch, |g, front| {
                    if !g.elements {
                        return;
                    }
                    for l in 0..lanes {
                        alpha[l] += front[l] * g.visible[l];
                    }
                    for (ch, c) in colour.iter_mut().enumerate() {
                        *c += front[plan.colour_lanes[ch]] * g.colour[ch];
                    }
                    depth.add(g.z, g.zback, front[0] * g.visible[0], alpha[0]);
                });
                for (o, c) in pixel.iter_mut().zip(&colour) {
                    *o = *c as f32;
                }
                for l in 0..lanes {
                    pixel[ncol + l] = alpha[l] as f32;
                }
                pixel[nch - 1] = depth.value();
            }
        },
    );
    Ok(FlatImage::from_parts(window, names, data))
}
