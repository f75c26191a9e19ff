//! Compositing per subpixel, for samples that carry OpenDCX's subpixel masks and surface
//! flags ([`crate::subpixel`]). A pixel none of whose samples has a partial mask or flags is
//! the engine's result, bit for bit. Any other pixel is composited subpixel by subpixel: the
//! 64 subpixels fall into classes covered by the same samples (`gather`), each class is
//! composited once by the engine from one-pixel images of those samples (a sample flagged a
//! hard surface read under the linear model, the others under their input's; a matte a
//! holdout; additive samples summed into runs), and the classes are filtered into the pixel
//! (`weights`): flat results in `flat`, deep ones in `deep`.

mod deep;
mod flat;
mod gather;
mod weights;

pub(crate) use deep::refine as refine_deep;
pub(crate) use flat::{refine as refine_flat, refine_into, refine_pixel};

#[cfg(test)]
mod tests;
