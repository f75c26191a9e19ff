//! How subpixels are weighted into their pixel: the filter's weights at the 64 subpixel
//! centres (separable, as the resize filters are, in pixels from the pixel's centre),
//! normalised to sum to 1. The box filter gives every subpixel 1/64, the mean OpenDCX takes.

use crate::filter::Filter;
use crate::subpixel::{centre, COUNT};

/// One weight per subpixel bit, summing to 1.
pub(super) fn weights(filter: Filter) -> [f64; COUNT] {
    let mut w = [0.0; COUNT];
    for (s, w) in w.iter_mut().enumerate() {
        let (dx, dy) = centre(s);
        *w = filter.weight(dx) * filter.weight(dy);
    }
    let total: f64 = w.iter().sum();
    for v in &mut w {
        *v /= total;
    }
    w
}

/// The weight of the subpixels of `class` (bits).
pub(super) fn weight_of(weights: &[f64; COUNT], class: u64) -> f64 {
    if class == u64::MAX {
        return 1.0;
    }
    let mut bits = class;
    let mut sum = 0.0;
    while bits != 0 {
        sum += weights[bits.trailing_zeros() as usize];
        bits &= bits - 1;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_averages_and_the_others_favour_the_centre() {
        let b = weights(Filter::Box);
        assert!(b.iter().all(|&w| w == 1.0 / 64.0));
        for f in [
            Filter::Triangle,
            Filter::Gaussian,
            Filter::CatmullRom,
            Filter::Mitchell,
            Filter::Lanczos3,
        ] {
            let w = weights(f);
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            // Every centre lies within half a pixel: inside every filter's positive lobe.
            assert!(w.iter().all(|&v| v > 0.0), "{f:?}");
            let (corner, middle) = (w[0], w[3 * 8 + 3]);
            assert!(corner < middle, "{f:?}");
        }
        assert_eq!(weight_of(&b, 0xff), 8.0 / 64.0);
        assert_eq!(weight_of(&b, u64::MAX), 1.0);
    }
}
