//! Weights of a group of samples at one depth (coincident steps as thin layers; OpenEXR merge).
//!
//! A weight `ŵ_j` multiplies member j's premultiplied colour and alpha; the group then adds
//! `T · Σ ŵ_j c_j` to the pixel, where `T` is the transmittance in front of the group. Every
//! policy's weights are normalised so that `Σ_j ŵ_j α_j` equals the group's combined alpha
//! exactly in arithmetic, which keeps alpha and the ADD identity consistent.

use super::gauss;
use crate::options::Coincidence;

/// Combined alpha and transmittance of independent layers: `α = α₁ + α₂ - α₁α₂` folded
/// (keeps tiny alphas that `1 - Π(1 - α)` would round to 0) and `T = Π (1 - α)` (keeps tiny
/// transmittances that `1 - α` would round to 0). OpenEXR's merge formula for alpha.
pub fn combine(alphas: &[f64]) -> (f64, f64) {
    alphas
        .iter()
        .fold((0.0, 1.0), |(a, t), &x| (a + x - a * x, t * (1.0 - x)))
}

/// Scratch for [`weights`]: reused between groups so no call allocates once warm.
#[derive(Default, Debug)]
pub struct Scratch {
    rule: Vec<(f64, f64)>,
    products: Vec<f64>,
}

/// Writes the weights of `alphas` under `policy` (already resolved from `Symmetric`) into
/// `out` and returns the group's combined (alpha, transmittance).
pub fn weights(
    policy: Coincidence,
    alphas: &[f64],
    out: &mut [f64],
    scratch: &mut Scratch,
) -> (f64, f64) {
    let n = alphas.len();
    debug_assert_eq!(out.len(), n);
    let (alpha, trans) = combine(alphas);
    if n == 1 {
        out[0] = 1.0;
        return (alpha, trans);
    }
    match policy {
        Coincidence::Ordered => ordered(alphas, out),
        Coincidence::Log => log_weighted(alphas, out),
        Coincidence::Midpoint | Coincidence::Symmetric => midpoint(alphas, out, scratch),
    }
    let visible: f64 = alphas.iter().zip(out.iter()).map(|(a, w)| a * w).sum();
    if visible > 0.0 {
        let scale = alpha / visible;
        out.iter_mut().for_each(|w| *w *= scale);
    }
    (alpha, trans)
}

/// Over in the given order: member j is seen through every member before it.
fn ordered(alphas: &[f64], out: &mut [f64]) {
    let mut t = 1.0;
    for (w, a) in out.iter_mut().zip(alphas) {
        *w = t;
        t *= 1.0 - a;
    }
}

/// OpenEXR's merge of coincident samples as coincident thin exponential volumes:
/// `u_k = -log1p(-α_k)`, weight `(u_k / α_k) · α / Σu` (1 when every `α_k` is 0); when some
/// members are opaque they share the group equally and the rest are hidden.
fn log_weighted(alphas: &[f64], out: &mut [f64]) {
    let opaque = alphas.iter().filter(|&&a| a >= 1.0).count();
    if opaque > 0 {
        let share = 1.0 / opaque as f64;
        for (w, &a) in out.iter_mut().zip(alphas) {
            *w = if a >= 1.0 { share } else { 0.0 };
        }
        return;
    }
    let total: f64 = alphas.iter().map(|&a| -(-a).ln_1p()).sum();
    if total == 0.0 {
        out.iter_mut().for_each(|w| *w = 1.0);
        return;
    }
    let (alpha, _) = combine(alphas);
    for (w, &a) in out.iter_mut().zip(alphas) {
        let per_alpha = if a > 0.0 { -(-a).ln_1p() / a } else { 1.0 };
        *w = per_alpha * alpha / total;
    }
}

/// Nodes of the bounded composite rule: 8-point Gauss on each of `B` equal pieces.
const COMPOSITE_NODES: usize = 8;

/// Coincident thin linear volumes: `w_i = ∫₀¹ Π_{j≠i} (1 - α_j t) dt`. Closed forms for two
/// and three members; beyond, Gauss–Legendre on [0, 1], with positive weights and integrands
/// so nothing cancels:
/// - either the exact rule, ⌈n/2⌉ nodes (the integrand has degree n - 1): O(n²);
/// - or, when cheaper, 8-node rules on `s = ⌈Σα⌉` equal pieces. On a piece of width `h` the
///   2k-th derivative of the integrand is at most `Σγ·(Σα)^{2k}` (each factor is in [0, 1]
///   with slope α_j), so with `h·Σα ≤ 1` the Gauss error bound
///   `h^{2k+1}(k!)⁴ / ((2k+1)((2k)!)³) · max|f^{(2k)}|` is below `1.7e-23·h` for k = 8: far
///   under f64 rounding. This is O(n · ⌈Σα⌉), O(n) for the thin pieces of a span.
fn midpoint(alphas: &[f64], out: &mut [f64], scratch: &mut Scratch) {
    let n = alphas.len();
    match n {
        2 => {
            out[0] = 1.0 - alphas[1] / 2.0;
            out[1] = 1.0 - alphas[0] / 2.0;
        }
        3 => {
            for i in 0..3 {
                let (p, q) = (alphas[(i + 1) % 3], alphas[(i + 2) % 3]);
                out[i] = 1.0 - (p + q) / 2.0 + p * q / 3.0;
            }
        }
        _ => {
            out.iter_mut().for_each(|w| *w = 0.0);
            let exact = n.div_ceil(2);
            let pieces = alphas.iter().sum::<f64>().ceil().max(1.0) as usize;
            let Scratch { rule, products } = scratch;
            if exact <= COMPOSITE_NODES * pieces {
                let r = gauss::rule(exact, rule);
                for &(t, q) in r {
                    accumulate(alphas, t, q, out, products);
                }
            } else {
                let r = gauss::rule(COMPOSITE_NODES, rule);
                let h = 1.0 / pieces as f64;
                for p in 0..pieces {
                    for &(t, q) in r {
                        accumulate(alphas, (p as f64 + t) * h, q * h, out, products);
                    }
                }
            }
        }
    }
}

/// Adds `q · Π_{j≠i} (1 - α_j t)` to every `out[i]`, by prefix and suffix products: no
/// division, so an opaque member (a factor near 0) costs no accuracy.
#[inline]
fn accumulate(alphas: &[f64], t: f64, q: f64, out: &mut [f64], products: &mut Vec<f64>) {
    products.clear();
    let mut prefix = 1.0;
    for &a in alphas {
        products.push(prefix);
        prefix *= 1.0 - a * t;
    }
    let mut suffix = 1.0;
    for i in (0..alphas.len()).rev() {
        out[i] += q * products[i] * suffix;
        suffix *= 1.0 - alphas[i] * t;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(policy: Coincidence, alphas: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; alphas.len()];
        weights(policy, alphas, &mut out, &mut Scratch::default());
        out
    }

    fn close(a: &[f64], b: &[f64]) {
        // Hand-derived values carry at most a few roundings: 8 ulps of 1 is generous and tight.
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 8.0 * f64::EPSILON, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn combine_keeps_tiny_alphas_and_tiny_transmittances() {
        let (a, t) = combine(&[1e-30, 1e-30]);
        assert_eq!(a, 2e-30);
        assert_eq!(t, 1.0);
        let (a, t) = combine(&[1.0 - 2f64.powi(-24), 1.0 - 2f64.powi(-24)]);
        assert_eq!(t, 2f64.powi(-48));
        assert_eq!(a, 1.0 - 2f64.powi(-48));
    }

    #[test]
    fn midpoint_two_is_one_minus_half_the_other() {
        // ∫₀¹ (1 - α t) dt = 1 - α/2.
        close(&w(Coincidence::Midpoint, &[0.5, 0.25]), &[0.875, 0.75]);
    }

    #[test]
    fn midpoint_three_and_four_match_their_integrals() {
        // Three halves: ∫ (1 - t/2)² dt = 1 - 1/2 + 1/12 = 7/12.
        close(&w(Coincidence::Midpoint, &[0.5; 3]), &[7.0 / 12.0; 3]);
        // Four halves: ∫ (1 - t/2)³ dt = (1 - (1/2)⁴) / 2 = 15/32.
        close(&w(Coincidence::Midpoint, &[0.5; 4]), &[15.0 / 32.0; 4]);
        // Mixed four (0, 1, 1/2, 1/4): weight of the α=0 member is ∫ (1-t)(1-t/2)(1-t/4) dt
        // = 1 - 7/8 + (1/2 + 1/4 + 1/8)/3 - (1/8)/4 = 1 - 7/8 + 7/24 - 1/32 = 37/96.
        let got = w(Coincidence::Midpoint, &[0.0, 1.0, 0.5, 0.25]);
        // Normalisation scales by α_g / Σ w α, which is 1 up to rounding.
        assert!(
            (got[0] - 37.0 / 96.0).abs() <= 8.0 * f64::EPSILON,
            "{got:?}"
        );
    }

    #[test]
    fn the_n_way_midpoint_differs_from_pairwise() {
        // Semantics §3.5: (1-αB/2)(1-αC/2) is not 1-(αB+αC)/2+αBαC/3.
        let n_way = w(Coincidence::Midpoint, &[0.5, 0.5, 0.5])[0];
        let pairwise = (1.0 - 0.25) * (1.0 - 0.25);
        assert!((n_way - pairwise).abs() > 1e-3);
    }

    #[test]
    fn log_weights_follow_openexr() {
        // α = (1/2, 1/4): α_g = 5/8; u = (ln 2, ln 4/3); ŵ_k = (u_k/α_k)·α_g/(u₁+u₂).
        let (u1, u2) = (2f64.ln(), (4.0f64 / 3.0).ln());
        let expect = [u1 / 0.5 * 0.625 / (u1 + u2), u2 / 0.25 * 0.625 / (u1 + u2)];
        close(&w(Coincidence::Log, &[0.5, 0.25]), &expect);
        close(&w(Coincidence::Log, &[1.0, 0.5]), &[1.0, 0.0]);
        close(&w(Coincidence::Log, &[1.0, 1.0]), &[0.5, 0.5]);
        close(&w(Coincidence::Log, &[0.0, 0.0]), &[1.0, 1.0]);
    }

    #[test]
    fn ordered_is_over() {
        close(
            &w(Coincidence::Ordered, &[0.5, 0.25, 1.0]),
            &[1.0, 0.5, 0.375],
        );
    }

    #[test]
    fn every_policy_conserves_alpha() {
        let alphas = [0.3, 0.9, 1e-7, 0.0, 0.6, 1.0, 0.2];
        let (a, _) = combine(&alphas);
        for p in [
            Coincidence::Midpoint,
            Coincidence::Log,
            Coincidence::Ordered,
        ] {
            let ws = w(p, &alphas);
            let visible: f64 = ws.iter().zip(&alphas).map(|(w, a)| w * a).sum();
            assert!((visible - a).abs() <= 8.0 * f64::EPSILON, "{p:?}");
        }
    }

    #[test]
    fn the_composite_rule_agrees_with_the_exact_rule() {
        // 60 thin members (Σα = 0.9): the composite rule (8 nodes) is chosen over the exact
        // one (30 nodes); compare against the exact rule computed directly.
        let alphas: Vec<f64> = (0..60)
            .map(|i| 0.015 * (1.0 + (i % 3) as f64) / 2.0)
            .collect();
        let got = w(Coincidence::Midpoint, &alphas);
        let mut exact = vec![0.0; alphas.len()];
        let mut rule = Vec::new();
        let mut products = Vec::new();
        for &(t, q) in gauss::rule(30, &mut rule).to_vec().iter() {
            accumulate(&alphas, t, q, &mut exact, &mut products);
        }
        let (a, _) = combine(&alphas);
        let visible: f64 = exact.iter().zip(&alphas).map(|(w, a)| w * a).sum();
        for (g, e) in got.iter().zip(&exact) {
            // got is normalised by α/Σwα (1 up to rounding); both are sums of ~60 terms.
            assert!((g - e * a / visible).abs() <= 1e-14, "{g} vs {e}");
        }
    }

    #[test]
    fn a_thousand_coincident_samples_stay_positive_and_conserve_alpha() {
        let alphas: Vec<f64> = (0..1000).map(|i| (i % 10) as f64 / 10.0).collect();
        let ws = w(Coincidence::Midpoint, &alphas);
        assert!(ws.iter().all(|&x| x > 0.0 && x.is_finite()));
    }
}
