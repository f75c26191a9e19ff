//! The one-pass slope-interval ("shrinking cone") fit of a polyline in accumulated space, after
//! Lokovic and Veach's deep shadow maps: from an anchor, every later vertex narrows, per
//! channel, the interval of slopes that stay within that channel's tolerance of it; a segment
//! ends when some channel's interval empties, and all channels share its breakpoints.
//! Between two vertices the input and the fit are both straight, so a fit within tolerance
//! at every vertex is within tolerance everywhere.

/// The fitted polyline: node `k` sits at input vertex `at[k]` with values
/// `values[k * channels..(k + 1) * channels]`. Two nodes at the same depth are a step.
#[derive(Default, Debug)]
pub(crate) struct Fit {
    pub at: Vec<usize>,
    pub values: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    anchor: Vec<f64>,
}

impl Fit {
    fn push(&mut self, at: usize, values: &[f64]) {
        self.at.push(at);
        self.values.extend_from_slice(values);
    }

    /// Every vertex kept as it is: the fit of last resort.
    pub fn exact(&mut self, depth: &[f64], values: &[f64]) {
        self.at.clear();
        self.values.clear();
        self.at.extend(0..depth.len());
        self.values.extend_from_slice(values);
    }

    /// Fits `values` (`channels` per vertex, vertices in depth order, equal depths for steps)
    /// so that channel `c` stays within `tol[c]` at every vertex. The first `alphas` channels
    /// are accumulated alphas: their fit never falls and never exceeds 1 (the true values are
    /// monotone in [0, 1], so these limits only cut infeasible slopes away).
    pub fn fit(
        &mut self,
        depth: &[f64],
        values: &[f64],
        channels: usize,
        alphas: usize,
        tol: &[f64],
    ) {
        self.at.clear();
        self.values.clear();
        let n = depth.len();
        if n == 0 {
            return;
        }
        let m = channels;
        let f = |k: usize| &values[k * m..(k + 1) * m];
        self.anchor.clear();
        self.anchor.extend_from_slice(f(0));
        let anchor_values = std::mem::take(&mut self.anchor);
        self.push(0, &anchor_values);
        self.anchor = anchor_values;
        let mut from = 0usize; // the anchor's vertex
        let mut last = 0usize; // the last vertex the open segment covers
        self.reset(m, alphas);
        let mut k = 1;
        while k < n {
            let dz = depth[k] - depth[from];
            let fk = f(k);
            if dz <= 0.0 {
                // Same depth as the anchor: either the anchor already serves, or a step.
                let within = (0..m).all(|c| (self.anchor[c] - fk[c]).abs() <= tol[c]);
                if !within {
                    self.anchor.copy_from_slice(fk);
                    let a = std::mem::take(&mut self.anchor);
                    self.push(k, &a);
                    self.anchor = a;
                }
                last = k;
                k += 1;
                continue;
            }
            let mut feasible = true;
            for c in 0..m {
                let top = if c < alphas {
                    (fk[c] + tol[c]).min(1.0)
                } else {
                    fk[c] + tol[c]
                };
                let lo = self.lo[c].max((fk[c] - tol[c] - self.anchor[c]) / dz);
                let hi = self.hi[c].min((top - self.anchor[c]) / dz);
                if lo > hi {
                    feasible = false;
                    break;
                }
            }
            if feasible {
                for c in 0..m {
                    let top = if c < alphas {
                        (fk[c] + tol[c]).min(1.0)
                    } else {
                        fk[c] + tol[c]
                    };
                    self.lo[c] = self.lo[c].max((fk[c] - tol[c] - self.anchor[c]) / dz);
                    self.hi[c] = self.hi[c].min((top - self.anchor[c]) / dz);
                }
                last = k;
                k += 1;
                continue;
            }
            // Vertex k does not fit: close the segment at `last` and retry k from there. A
            // fresh interval always admits one vertex, so this makes progress.
            self.close(depth, f(last), from, last, m, alphas);
            from = last;
            self.reset(m, alphas);
        }
        if depth[last] > depth[from] {
            self.close(depth, f(last), from, last, m, alphas);
        }
    }

    fn reset(&mut self, m: usize, alphas: usize) {
        self.lo.clear();
        self.hi.clear();
        self.lo
            .extend((0..m).map(|c| if c < alphas { 0.0 } else { f64::NEG_INFINITY }));
        self.hi.resize(m, f64::INFINITY);
    }

    /// Ends the open segment at vertex `last` (true values `f_last`): flat where every channel
    /// allows it (the segment then costs no sample), else aimed at the true end values,
    /// clamped into each channel's interval.
    // One channel indexes the anchor, the interval and the true values at once.
    #[allow(clippy::needless_range_loop)]
    fn close(
        &mut self,
        depth: &[f64],
        f_last: &[f64],
        from: usize,
        last: usize,
        m: usize,
        alphas: usize,
    ) {
        let dz = depth[last] - depth[from];
        let flat = (0..m).all(|c| self.lo[c] <= 0.0 && 0.0 <= self.hi[c]);
        if !flat {
            for c in 0..m {
                let aim = ((f_last[c] - self.anchor[c]) / dz).clamp(self.lo[c], self.hi[c]);
                let mut v = self.anchor[c] + aim * dz;
                if c < alphas {
                    v = v.clamp(self.anchor[c], 1.0);
                }
                self.anchor[c] = v;
            }
        }
        let a = std::mem::take(&mut self.anchor);
        self.push(last, &a);
        self.anchor = a;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(depth: &[f64], values: &[f64], m: usize, alphas: usize, tol: f64) -> Fit {
        let mut fit = Fit::default();
        fit.fit(depth, values, m, alphas, &vec![tol; m]);
        fit
    }

    #[test]
    fn collinear_vertices_collapse_to_one_segment() {
        let depth = [0.0, 1.0, 2.0, 3.0];
        let values = [0.0, 0.1, 0.2, 0.3];
        let fit = run(&depth, &values, 1, 1, 1e-6);
        assert_eq!(fit.at, vec![0, 3]);
        assert!((fit.values[1] - 0.3).abs() < 1e-15);
    }

    #[test]
    fn a_large_step_is_kept_and_a_small_one_absorbed() {
        // A point of alpha .5 at z = 1, then a rise of 1e-3 at z = 2.
        let depth = [1.0, 1.0, 2.0, 2.0];
        let values = [0.0, 0.5, 0.5, 0.501];
        let fit = run(&depth, &values, 1, 1, 1e-2);
        assert_eq!(&fit.at[..2], &[0, 1]);
        assert_eq!(fit.values[1], 0.5);
        for (k, &i) in fit.at.iter().enumerate() {
            assert!((fit.values[k] - values[i]).abs() <= 1e-2);
        }
        assert!(fit.at.len() <= 3);
    }

    #[test]
    fn alpha_never_falls_nor_exceeds_one() {
        let depth = [0.0, 1.0, 2.0, 3.0];
        let values = [0.0, 0.999, 1.0, 1.0];
        let fit = run(&depth, &values, 1, 1, 0.1);
        for w in fit.values.windows(2) {
            assert!(w[1] >= w[0]);
        }
        assert!(fit.values.iter().all(|&v| (0.0..=1.0).contains(&v)));
    }

    #[test]
    fn every_vertex_is_within_tolerance_of_the_fit() {
        // A sampled curve: the fit, read at each input vertex, stays within tolerance.
        let n = 200;
        let depth: Vec<f64> = (0..n).map(|i| i as f64 * 0.05).collect();
        let values: Vec<f64> = depth
            .iter()
            .flat_map(|&z| [1.0 - (-z).exp(), 3.0 * z.sin()])
            .collect();
        let tol = 1e-2;
        let fit = run(&depth, &values, 2, 1, tol);
        assert!(fit.at.len() < n / 2);
        for w in fit.at.windows(2).enumerate() {
            let (k, &[a, b]) = (w.0, w.1) else {
                unreachable!()
            };
            for i in a..=b {
                let x = (depth[i] - depth[a]) / (depth[b] - depth[a]);
                for c in 0..2 {
                    let g = fit.values[k * 2 + c]
                        + x * (fit.values[(k + 1) * 2 + c] - fit.values[k * 2 + c]);
                    assert!(
                        (g - values[i * 2 + c]).abs() <= tol * (1.0 + 1e-12),
                        "{i} {c}"
                    );
                }
            }
        }
    }
}
