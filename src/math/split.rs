//! Pieces of a volume sample (OpenEXR's exponential model, the seed's linear one): the alpha
//! of the part of a volume between two depths, relative to what of the same sample lies in
//! front of it, and the scale of its colour.
//! Everything is in span-local coordinates (offsets and widths in depth units), never in
//! absolute depth, so thin spans far from the camera keep their digits.

use crate::options::Model;

/// Alpha of the piece `[Z + offset, Z + offset + width]` of a volume of alpha `alpha` and
/// length `len` (so `offset + width <= len`).
///
/// - Exponential (OpenEXR): `-expm1(width/len · log1p(-α))`, independent of `offset`.
/// - Linear (seed): the sample's own accumulated alpha is `α·x`, so the piece's relative alpha
///   is `α·width / (len - α·offset)`.
#[inline]
pub fn piece_alpha(model: Model, alpha: f64, len: f64, offset: f64, width: f64) -> f64 {
    match model {
        Model::Exponential => {
            if alpha >= 1.0 {
                return if width > 0.0 { 1.0 } else { 0.0 };
            }
            -(width / len * (-alpha).ln_1p()).exp_m1()
        }
        Model::Linear => {
            let rest = len - alpha * offset;
            if rest <= 0.0 {
                // Only reached past the end of an opaque linear volume: nothing is left.
                return 1.0;
            }
            (alpha * width / rest).min(1.0)
        }
    }
}

/// Transmittance through the front `width` of a volume of alpha `alpha` and length `len`
/// (`0 < width < len`): `(1 - α)^(width/len)` (OpenEXR, as `exp(x·log1p(-α))`), or
/// `1 - α·width/len` (seed, linear). A deep shadow map's lookup inside a volume.
#[inline]
pub fn front_transmittance(model: Model, alpha: f64, len: f64, width: f64) -> f64 {
    let x = width / len;
    match model {
        Model::Exponential if alpha >= 1.0 => 0.0,
        Model::Exponential => (x * (-alpha).ln_1p()).exp(),
        Model::Linear => (1.0 - alpha * x).max(0.0),
    }
}

/// The factor on a sample's premultiplied colour for one of its pieces: colour follows alpha
/// (`c · α_piece / α`), and an alpha-0 sample emits evenly (`c · width / len`).
#[inline]
pub fn colour_scale(alpha: f64, piece_alpha: f64, len: f64, width: f64) -> f64 {
    if alpha > 0.0 {
        piece_alpha / alpha
    } else {
        width / len
    }
}

/// Optical density of an exponential volume (per unit depth): `-log1p(-α) / len`;
/// infinite for `α = 1`.
#[inline]
pub fn density(alpha: f64, len: f64) -> f64 {
    -(-alpha).ln_1p() / len
}

/// Colour emitted per unit depth per unit of premultiplied colour, at the front of an
/// exponential volume: `density / α` (so that the whole volume emits `c`), `1 / len` at α = 0.
#[inline]
pub fn emission(alpha: f64, len: f64) -> f64 {
    emission_of_density(alpha, density(alpha, len), len)
}

/// [`emission`] from the volume's [`density`] when it is already known (one logarithm less).
#[inline]
pub fn emission_of_density(alpha: f64, density: f64, len: f64) -> f64 {
    if alpha > 0.0 {
        density / alpha
    } else {
        1.0 / len
    }
}

/// A span of width `width` through exponential media of total density `total`:
/// (alpha `-expm1(-total·width)`, transmittance, and the factor `alpha / total` — `width` when
/// `total` is 0 — that turns summed emission into colour). This is OpenEXR's log-weighted
/// merge of the overlapping pieces in closed form, O(1) however many are open.
#[inline]
pub fn media_span(total: f64, width: f64) -> (f64, f64, f64) {
    if total <= 0.0 {
        return (0.0, 1.0, width);
    }
    let u = total * width;
    media_span_of(total, u, span_exp(u))
}

/// The one exponential of a [`media_span`] of optical depth `u > 0`. Thin spans (α < 1/2)
/// need `expm1` for α's digits, and then `1 - α` is the transmittance to within an ulp; dense
/// ones need `e^-u` for tiny transmittances, and then `1 - T` is α to within an ulp (T ≤ 1/2,
/// no cancellation).
#[inline]
pub fn span_exp(u: f64) -> f64 {
    if u < std::f64::consts::LN_2 {
        (-u).exp_m1()
    } else {
        (-u).exp()
    }
}

/// [`media_span`] from its total density, optical depth `u` and [`span_exp`]`(u)`, for
/// callers that take many spans' exponentials in one loop.
#[inline]
pub fn media_span_of(total: f64, u: f64, exp: f64) -> (f64, f64, f64) {
    let (alpha, trans) = if u < std::f64::consts::LN_2 {
        let alpha = -exp;
        (alpha, 1.0 - alpha)
    } else {
        (1.0 - exp, exp)
    };
    (alpha, trans, alpha / total)
}

#[cfg(test)]
mod tests {
    use super::*;

    const E: Model = Model::Exponential;
    const L: Model = Model::Linear;

    #[test]
    fn exponential_halves_compose_to_the_whole() {
        // (1 - a_half)² = 1 - α: each half of α = .75 has alpha 1 - √.25 = .5.
        assert!((piece_alpha(E, 0.75, 2.0, 0.0, 1.0) - 0.5).abs() < 1e-15);
        assert!((piece_alpha(E, 0.75, 2.0, 1.0, 1.0) - 0.5).abs() < 1e-15);
        assert_eq!(piece_alpha(E, 1.0, 2.0, 1.0, 1.0), 1.0);
        assert_eq!(piece_alpha(E, 0.0, 2.0, 1.0, 1.0), 0.0);
        // Tiny alphas split in proportion: α·width/len to first order.
        let a = piece_alpha(E, 1e-30, 4.0, 0.0, 1.0);
        assert!((a - 0.25e-30).abs() < 1e-45);
    }

    #[test]
    fn linear_pieces_follow_the_straight_line() {
        // α = .5 over [0, 2]: v(1) = .25. The first half's alpha is .25; the second half
        // takes v from .25 to .5: relative alpha (.5 - .25)/(1 - .25) = 1/3.
        assert_eq!(piece_alpha(L, 0.5, 2.0, 0.0, 1.0), 0.25);
        assert!((piece_alpha(L, 0.5, 2.0, 1.0, 1.0) - 1.0 / 3.0).abs() < 1e-16);
        // An opaque linear volume's last piece is opaque.
        assert_eq!(piece_alpha(L, 1.0, 2.0, 1.0, 1.0), 1.0);
    }

    #[test]
    fn media_spans_agree_with_pieces() {
        // One medium: the span's alpha is the piece's alpha; emission·factor is the colour
        // scale of the piece.
        let (alpha, len, width) = (0.6, 3.0, 1.25);
        let (a, t, k) = media_span(density(alpha, len), width);
        let piece = piece_alpha(E, alpha, len, 0.5, width);
        assert!((a - piece).abs() < 1e-15);
        assert!((t - (1.0 - piece)).abs() < 1e-15);
        let scale = colour_scale(alpha, piece, len, width);
        assert!((emission(alpha, len) * k - scale).abs() < 1e-15);
        assert_eq!(media_span(0.0, 2.0), (0.0, 1.0, 2.0));
    }

    #[test]
    fn colour_follows_alpha_or_spreads_evenly() {
        assert_eq!(colour_scale(0.5, 0.25, 2.0, 1.0), 0.5);
        assert_eq!(colour_scale(0.0, 0.0, 4.0, 1.0), 0.25);
    }
}
