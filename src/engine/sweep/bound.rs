//! Deep outputs' spans: each one's interior error as one stored deep sample, bounded, and the
//! span halved until within a tolerance; the largest bound is kept for the output. Spans whose
//! pieces follow different models are bounded in `mixed_bound`.

use super::{Event, Scratch, Sweep};
use crate::channel::LANES;
use crate::options::Model;

/// How many times a span may be halved for a deep output's tolerance (at most 4096 pieces).
const MAX_HALVINGS: u32 = 12;

/// The most pieces a pixel's spans are cut into in all: a pixel of n samples has fewer than 2n
/// spans, each halved at most [`halvings`]`(n)` times, so its work and its output stay within
/// this many pieces however small the tolerance (an unreachable one, 1e-300, would otherwise
/// cut each of the 399 spans of 400 overlapping volumes into 4096 pieces, each piece bounded over every open volume).
const PIXEL_PIECES: usize = 1 << 16;

/// How many times each span of a pixel of `samples` samples may be halved: every span of a
/// pixel of up to 8 samples [`MAX_HALVINGS`] times, fewer as the pixel's spans grow, none past
/// [`PIXEL_PIECES`] / 2 samples. The bound achieved is still the one reported.
fn halvings(samples: usize) -> u32 {
    let spans = samples.saturating_mul(2).max(1);
    (PIXEL_PIECES / spans)
        .checked_ilog2()
        .map_or(0, |h| h.min(MAX_HALVINGS))
}

/// Deep outputs' bounds on their spans, and room to find them.
#[derive(Default)]
pub(super) struct Bound {
    /// The largest interior-error bound of the spans walked so far.
    pub worst: f64,
    /// Room for the mixed spans' bound: stored colours, per-channel gaps, prefix products.
    pub colour: Vec<f64>,
    pub gap: Vec<f64>,
    pub prefix: Vec<f64>,
    /// Mixed deep outputs: the transmittance in front of the walk's position per lane, and
    /// through the span last bounded (mixed bounds are absolute, see `mixed_bound`).
    pub front: [f64; LANES],
    pub span_trans: [f64; LANES],
}

impl Sweep<'_> {
    /// Emits the span [`from`, `to`], cut into pieces when a deep output needs its interior
    /// error below the tolerance; records the largest bound achieved in `scratch.bound.worst`.
    pub(super) fn span_events(
        &self,
        s: &mut Scratch,
        from: f32,
        to: f32,
        event: &mut impl FnMut(&mut Scratch, Event),
    ) {
        let Some(tolerance) = self.subdivide else {
            event(s, Event::Span(from, to));
            return;
        };
        let most = halvings(s.order.keys.len());
        self.bounded_span(s, from, to, tolerance, most, event);
    }

    /// Emits [`from`, `to`] whole when its bound is within `tolerance` (or it cannot be cut
    /// finer in f32, or it may be halved no more: `left` times more at most), else its two
    /// halves, recursively.
    fn bounded_span(
        &self,
        s: &mut Scratch,
        from: f32,
        to: f32,
        tolerance: f64,
        left: u32,
        event: &mut impl FnMut(&mut Scratch, Event),
    ) {
        let bound = self.span_bound(s, from, to);
        let mid = ((f64::from(from) + f64::from(to)) / 2.0) as f32;
        if tolerance <= 0.0 || bound <= tolerance || left == 0 || mid <= from || mid >= to {
            s.bound.worst = s.bound.worst.max(bound);
            event(s, Event::Span(from, to));
            if self.mixed {
                for l in 0..self.plan.lanes {
                    s.bound.front[l] *= s.bound.span_trans[l];
                }
            }
            return;
        }
        self.bounded_span(s, from, mid, tolerance, left - 1, event);
        self.bounded_span(s, mid, to, tolerance, left - 1, event);
    }

    /// A bound on the interior error of [`from`, `to`] stored as one deep sample.
    fn span_bound(&self, s: &mut Scratch, from: f32, to: f32) -> f64 {
        let width = f64::from(to) - f64::from(from);
        let lanes = self.plan.lanes;
        if self.mixed {
            return self.mixed_span_bound(s, from, to);
        }
        match self.model {
            Model::Exponential if !self.plan.holdouts => 0.0,
            Model::Exponential => s
                .open
                .media
                .cut_bound(lanes, width, &self.plan.colour_lanes),
            Model::Linear => {
                // The composite inside is ∫ Σ_j γ_j Π_{k≠j} r_k: its slope changes by at most
                // Σ_j p_j (A - a_j) over the span (each r_k falls by a_k), so it is within
                // Σ_j p_j (A - a_j) / 8 of the straight line the stored sample reads back as.
                let mut worst = 0.0f64;
                for l in 0..lanes {
                    let mut total = 0.0;
                    for &k in &s.open.list {
                        let key = &s.order.keys[k];
                        total += self.piece(key, l, from, to).0;
                    }
                    let mut alpha_bound = 0.0;
                    for &k in &s.open.list {
                        let key = &s.order.keys[k];
                        if !self.is_element(key) {
                            continue;
                        }
                        let (a, scale) = self.piece(key, l, from, to);
                        alpha_bound += a * (total - a);
                        let src = &self.sources[key.input as usize];
                        for (ch, c) in src.colours.iter().enumerate() {
                            if let (Some(c), true) = (c, self.plan.colour_lanes[ch] == l) {
                                let p = (scale * f64::from(c[key.sample])).abs();
                                worst = worst.max(p * (total - a) / 8.0);
                            }
                        }
                    }
                    worst = worst.max(alpha_bound / 8.0);
                }
                worst
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{halvings, MAX_HALVINGS, PIXEL_PIECES};

    #[test]
    fn a_pixels_spans_share_its_pieces() {
        // Fewer than 2n spans, each in at most 2^halvings(n) pieces.
        for n in (1..=70_000)
            .step_by(7)
            .chain([1, 8, 9, 32_768, 32_769, usize::MAX / 2])
        {
            let h = halvings(n);
            assert!(h <= MAX_HALVINGS);
            let pieces = n.saturating_mul(2).saturating_mul(1 << h);
            assert!(
                pieces <= PIXEL_PIECES.max(2 * n),
                "{n} samples: {h} halvings"
            );
        }
        assert_eq!(halvings(8), MAX_HALVINGS, "small pixels keep every halving");
    }
}
