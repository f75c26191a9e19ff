//! The interior-error bound of a span whose pieces follow different models, stored as one
//! exponential deep sample (the store of a mixed composite).
//!
//! Inside the span (`t` from 0 to 1) element k adds `p_k W_k(t)`, with
//! `W_k' = ρ_k Π_{j≠k} T_j` a product of non-negative non-increasing factors: `W_k` is
//! concave, so it lies above its chord by at most `(W_k'(0) - W_k'(1))/4` (the largest gap
//! a concave function with those end slopes leaves). The stored sample reads back as an
//! exponential rise of optical depth at most `U = Σ -ln(1 - a_j)` through the same end value
//! `G`, within `G·min(1, U²/(8(1 - e^-U)))` of the chord (the `h²/8·max|f''|` bound). Their
//! difference is at most the sum of the two gaps, and in the result at most that times the
//! transmittance in front of the span, which the walk keeps: the bound is absolute, so the
//! last piece of an opaque linear volume (a ramp to 0, read back as a step) shrinks with the
//! transmittance left in front of it as the span is halved.

use super::{Event, Scratch, Sweep};

/// How far an exponential rise of optical depth `u`, scaled to end at 1, leaves its chord.
fn exponential_gap(u: f64) -> f64 {
    if u <= 0.0 {
        0.0
    } else {
        (u * u / (8.0 * -(-u).exp_m1())).min(1.0)
    }
}

impl Sweep<'_> {
    /// The bound of the module docs for [`from`, `to`], `s.event.members` holding its pieces.
    pub(super) fn mixed_span_bound(&self, s: &mut Scratch, from: f32, to: f32) -> f64 {
        let mut stored_colour = std::mem::take(&mut s.bound.colour);
        let g = self.evaluate(s, Event::Span(from, to));
        let visible = g.visible;
        let trans = g.trans;
        stored_colour.clear();
        stored_colour.extend_from_slice(g.colour);
        s.bound.span_trans = trans;
        // Exponential pieces alone, without holdouts, compose to an exponential rise: exact.
        if !self.plan.holdouts && !s.event.linear.contains(&true) {
            s.bound.colour = stored_colour;
            return 0.0;
        }
        let mut gap = std::mem::take(&mut s.bound.gap);
        let mut before = std::mem::take(&mut s.bound.prefix);
        let n = s.event.members.len();
        let mut worst = 0.0f64;
        #[allow(clippy::needless_range_loop)] // l indexes lanes of several arrays and slices
        for l in 0..self.plan.lanes {
            let alphas = &s.event.alphas[l * n..(l + 1) * n];
            let scales = &s.event.scales[l * n..(l + 1) * n];
            // An opaque exponential piece makes both the composite and the store a step at
            // the span's front: exact.
            if alphas
                .iter()
                .zip(&s.event.linear)
                .any(|(&a, &lin)| !lin && a >= 1.0)
            {
                continue;
            }
            let depth: f64 = alphas.iter().map(|&a| -(-a).ln_1p()).sum();
            let stored = exponential_gap(depth);
            before.clear();
            let mut t = 1.0;
            for &a in alphas {
                before.push(t);
                t *= 1.0 - a;
            }
            gap.clear();
            gap.resize(stored_colour.len(), 0.0);
            let mut alpha_gap = 0.0;
            let mut after = 1.0;
            for m in (0..n).rev() {
                let key = s.order.keys[s.event.members[m]];
                let src = &self.sources[key.input as usize];
                let (a, lin) = (alphas[m], s.event.linear[m]);
                let others = before[m] * after;
                after *= 1.0 - a;
                if src.holdout {
                    continue;
                }
                // W_k'(0) = c_k; W_k'(1) = c_k · τ_k · Π_{j≠k}(1 - a_j), τ_k = 1 - a_k when
                // exponential (its emission decays with it), 1 when linear.
                let (c, tail) = match (lin, a > 0.0) {
                    (false, true) => (-(-a).ln_1p() / a, 1.0 - a),
                    _ => (1.0, 1.0),
                };
                let d = c * (1.0 - tail * others) / 4.0;
                alpha_gap += a * d;
                for (ch, colour) in src.colours.iter().enumerate() {
                    if let (Some(colour), true) = (colour, self.plan.colour_lanes[ch] == l) {
                        gap[ch] += (scales[m] * f64::from(colour[key.sample])).abs() * d;
                    }
                }
            }
            let front = s.bound.front[l];
            worst = worst.max(front * (alpha_gap + visible[l] * stored));
            for (ch, (g, c)) in gap.iter().zip(&stored_colour).enumerate() {
                if self.plan.colour_lanes[ch] == l {
                    worst = worst.max(front * (g + c.abs() * stored));
                }
            }
        }
        s.bound.colour = stored_colour;
        s.bound.gap = gap;
        s.bound.prefix = before;
        worst
    }
}
