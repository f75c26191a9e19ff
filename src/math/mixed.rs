//! Weights of layers that follow different volume models across the same span: pieces of
//! volumes from inputs recorded linear and exponential, or coincident points of such inputs
//! taken as thin volumes of their own input's model.
//!
//! Across the span (`t` from 0 to 1) a linear member of alpha `α` has transmittance
//! `1 - α t` and emits evenly; an exponential one has `e^{-u t}` with `u = -ln(1 - α)` and
//! emits `(u/α) e^{-u t}`. Member i's weight is
//! `w_i = ∫₀¹ ρ_i(t) Π_{j≠i} T_j(t) dt`: a polynomial times an exponential, whose closed form
//! (incomplete gamma functions of the summed rate) cancels badly when the rate is small and
//! the polynomial long. It is evaluated instead by 8-node Gauss–Legendre rules on `⌈S⌉` equal
//! pieces, `S` the sum of every member's rate (`α` or `u`): every factor `f` has
//! `|f^{(m)}| ≤ r^m` (a linear factor stays in [0, 1] with slope `α`; an exponential one has
//! derivatives `u^m e^{-ut}`), so by Leibniz `|w_i^{(2k)}| ≤ c_i S^{2k}`, with `c_i` the
//! emission constant (`u_i/α_i` ≤ 37 for any f64 `α < 1`, or 1). With `h S ≤ 1` the Gauss
//! error bound `h^{2k+1}(k!)⁴/((2k+1)((2k)!)³)·c_i S^{2k}` is below `1.7e-23·c_i·h` per
//! piece at k = 8: the whole integral is within `6.3e-22` of exact, far under f64 rounding.

use super::coincident::combine;
use super::gauss;

/// Nodes of the rule on each piece.
const NODES: usize = 8;

/// Scratch for [`weights`], reused between spans so no call allocates once warm.
#[derive(Default, Debug)]
pub struct Scratch {
    rule: Vec<(f64, f64)>,
    rates: Vec<f64>,
    factors: Vec<f64>,
    prefix: Vec<f64>,
}

/// Writes the weights of members with `alphas`, each linear where `linear` says so and
/// exponential elsewhere, into `out`, normalised as every policy is (`Σ ŵ α` equals the
/// combined alpha); returns the combined (alpha, transmittance). Opaque exponential members
/// hold all their opacity at the front of the span: they share it, and the rest are hidden.
pub fn weights(alphas: &[f64], linear: &[bool], out: &mut [f64], s: &mut Scratch) -> (f64, f64) {
    let n = alphas.len();
    debug_assert_eq!(linear.len(), n);
    debug_assert_eq!(out.len(), n);
    let (alpha, trans) = combine(alphas);
    if n == 1 {
        out[0] = 1.0;
        return (alpha, trans);
    }
    let opaque_front = |a: f64, lin: bool| !lin && a >= 1.0;
    let opaque = alphas
        .iter()
        .zip(linear)
        .filter(|(&a, &lin)| opaque_front(a, lin))
        .count();
    if opaque > 0 {
        let share = 1.0 / opaque as f64;
        for ((w, &a), &lin) in out.iter_mut().zip(alphas).zip(linear) {
            *w = if opaque_front(a, lin) { share } else { 0.0 };
        }
        return (alpha, trans);
    }
    let Scratch {
        rule,
        rates,
        factors,
        prefix,
    } = s;
    rates.clear();
    rates.extend(
        alphas
            .iter()
            .zip(linear)
            .map(|(&a, &lin)| if lin { a } else { -(-a).ln_1p() }),
    );
    let total: f64 = rates.iter().sum();
    let pieces = total.ceil().max(1.0) as usize;
    let h = 1.0 / pieces as f64;
    out.iter_mut().for_each(|w| *w = 0.0);
    let rule = gauss::rule(NODES, rule);
    for p in 0..pieces {
        for &(node, q) in rule {
            let t = (p as f64 + node) * h;
            factors.clear();
            factors.extend(
                alphas
                    .iter()
                    .zip(linear)
                    .zip(rates.iter())
                    .map(
                        |((&a, &lin), &r)| {
                            if lin {
                                1.0 - a * t
                            } else {
                                (-r * t).exp()
                            }
                        },
                    ),
            );
            prefix.clear();
            let mut before = 1.0;
            for &f in factors.iter() {
                prefix.push(before);
                before *= f;
            }
            // Suffix products by the backward pass: no division, so a factor near 0 costs
            // no accuracy.
            let mut after = 1.0;
            for i in (0..n).rev() {
                let density = if linear[i] {
                    1.0
                } else if alphas[i] > 0.0 {
                    rates[i] / alphas[i] * factors[i]
                } else {
                    1.0
                };
                out[i] += q * h * density * prefix[i] * after;
                after *= factors[i];
            }
        }
    }
    let visible: f64 = alphas.iter().zip(out.iter()).map(|(a, w)| a * w).sum();
    if visible > 0.0 {
        let scale = alpha / visible;
        out.iter_mut().for_each(|w| *w *= scale);
    }
    (alpha, trans)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::coincident;
    use crate::options::Coincidence;

    fn w(alphas: &[f64], linear: &[bool]) -> Vec<f64> {
        let mut out = vec![0.0; alphas.len()];
        weights(alphas, linear, &mut out, &mut Scratch::default());
        out
    }

    /// Within `k` f64 roundings of 1 (relative where the values are large).
    fn near(a: f64, b: f64, k: f64) -> bool {
        (a - b).abs() <= k * f64::EPSILON * a.abs().max(b.abs()).max(1.0)
    }

    #[test]
    fn one_linear_and_one_exponential_member_match_their_integrals() {
        // Linear α = a, exponential α = b with u = -ln(1 - b), by hand:
        //   w_L = ∫ e^{-ut} dt = (1 - e^{-u})/u = b/u,
        //   w_E = (u/b) ∫ (1 - a t) e^{-ut} dt = (u/b)[b/u - a(1 - (1 + u)(1 - b))/u²].
        // The cases keep u ≥ 0.28, where 1 - (1 + u)(1 - b) loses at most 5 bits: 64
        // roundings cover the hand forms.
        for (a, b) in [
            (0.5, 0.25),
            (0.9, 0.99),
            (1.0, 0.5),
            (1e-6, 0.999),
            (0.3, 0.75),
        ] {
            let u = -f64::ln_1p(-b);
            let wl = b / u;
            let we = u / b * (b / u - a * (1.0 - (1.0 + u) * (1.0 - b)) / (u * u));
            let got = w(&[a, b], &[true, false]);
            assert!(near(got[0], wl, 64.0), "{a} {b}: {got:?} vs {wl}");
            assert!(near(got[1], we, 64.0), "{a} {b}: {got:?} vs {we}");
        }
    }

    #[test]
    fn uniform_members_agree_with_the_uniform_policies() {
        let alphas = [0.3, 0.9, 1e-7, 0.0, 0.6, 0.2];
        let mut cs = coincident::Scratch::default();
        for (lin, policy) in [(true, Coincidence::Midpoint), (false, Coincidence::Log)] {
            let mut want = vec![0.0; alphas.len()];
            coincident::weights(policy, &alphas, &mut want, &mut cs);
            let got = w(&alphas, &[lin; 6]);
            for (g, e) in got.iter().zip(&want) {
                // Two f64 evaluations of the same integral (the Gauss rule's error is below
                // 1e-21, see the module docs), each a few dozen roundings.
                assert!(near(*g, *e, 64.0), "{lin}: {got:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn an_opaque_exponential_member_hides_the_linear_ones() {
        assert_eq!(w(&[0.5, 1.0, 1.0], &[true, false, false]), [0.0, 0.5, 0.5]);
        // An opaque linear member is continuous: it shares the span.
        let got = w(&[1.0, 0.5], &[true, false]);
        assert!(got.iter().all(|&x| x > 0.0));
    }

    #[test]
    fn weights_conserve_alpha_under_any_mix() {
        let alphas = [0.3, 0.9, 1e-7, 0.0, 0.6, 1.0, 0.2, 1.0 - 2f64.powi(-40)];
        let linear = [true, false, true, false, false, true, true, false];
        let (a, _) = combine(&alphas);
        let ws = w(&alphas, &linear);
        let visible: f64 = ws.iter().zip(&alphas).map(|(w, a)| w * a).sum();
        assert!((visible - a).abs() <= 8.0 * f64::EPSILON);
        assert!(ws.iter().all(|&x| x > 0.0 && x.is_finite()));
    }
}
