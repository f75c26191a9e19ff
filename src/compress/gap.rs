//! The exact distance between two polylines of accumulated functions: two piecewise-linear
//! functions differ most at a vertex of one of them, so both one-sided limits at every vertex
//! of either are enough. One walk over the two vertex lists in depth order, each depth's
//! interpolation factor found once for all channels.

/// Where a polyline stands at one depth `d`, for every channel at once.
enum At {
    /// Vertices `first..=last` lie at `d`: the left limit is `first`'s value, the right
    /// `last`'s.
    Vertices(usize, usize),
    /// Before the first vertex: every channel is 0.
    Before,
    /// After the last vertex `n - 1`: every channel keeps its last value.
    After(usize),
    /// Strictly between vertices `i - 1` and `i`, at fraction `x` of the way.
    Between(usize, f64),
}

impl At {
    /// The polyline `(depth, values)` at `d`, given `lo`, its first vertex at or after `d`, and
    /// `hi`, its first vertex after `d`.
    fn of(depth: &[f64], d: f64, lo: usize, hi: usize) -> At {
        if lo < hi {
            At::Vertices(lo, hi - 1)
        } else if lo == 0 {
            At::Before
        } else if lo == depth.len() {
            At::After(lo - 1)
        } else {
            let (z0, z1) = (depth[lo - 1], depth[lo]);
            At::Between(lo, (d - z0) / (z1 - z0))
        }
    }

    /// Channel `c` (of `m`) from below (`right` false) or at and beyond.
    #[inline]
    fn value(&self, values: &[f64], m: usize, c: usize, right: bool) -> f64 {
        let v = |k: usize| values[k * m + c];
        match *self {
            At::Vertices(first, last) => v(if right { last } else { first }),
            At::Before => 0.0,
            At::After(last) => v(last),
            At::Between(i, x) => v(i - 1) + (v(i) - v(i - 1)) * x,
        }
    }
}

/// `max |p - q| / scale[c]` over every channel, at both one-sided limits of every vertex of
/// either polyline (`(depths in order, values of every channel per vertex)`).
pub(crate) fn max_gap(p: (&[f64], &[f64]), q: (&[f64], &[f64]), scale: &[f64]) -> f64 {
    let m = scale.len();
    let mut worst = 0.0f64;
    let (mut pi, mut qi) = (0, 0);
    loop {
        let d = match (p.0.get(pi), q.0.get(qi)) {
            (Some(&a), Some(&b)) => a.min(b),
            (Some(&a), None) => a,
            (None, Some(&b)) => b,
            (None, None) => return worst,
        };
        let ph = pi + p.0[pi..].iter().take_while(|&&z| z == d).count();
        let qh = qi + q.0[qi..].iter().take_while(|&&z| z == d).count();
        let (a, b) = (At::of(p.0, d, pi, ph), At::of(q.0, d, qi, qh));
        for right in [false, true] {
            for (c, s) in scale.iter().enumerate() {
                let gap = a.value(p.1, m, c, right) - b.value(q.1, m, c, right);
                worst = worst.max(gap.abs() / s);
            }
        }
        (pi, qi) = (ph, qh);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The value of channel `c` of a polyline at depth `d`, from below or at and beyond, by
    /// binary search: the reference the walk is held to.
    fn value_at(depth: &[f64], values: &[f64], m: usize, c: usize, d: f64, right: bool) -> f64 {
        let n = depth.len();
        let i = if right {
            depth.partition_point(|&z| z <= d)
        } else {
            depth.partition_point(|&z| z < d)
        };
        let v = |k: usize| values[k * m + c];
        if right && i > 0 && depth[i - 1] == d {
            return v(i - 1);
        }
        if !right && i < n && depth[i] == d {
            return v(i);
        }
        if i == 0 {
            return 0.0;
        }
        if i == n {
            return v(n - 1);
        }
        let (z0, z1) = (depth[i - 1], depth[i]);
        v(i - 1) + (v(i) - v(i - 1)) * ((d - z0) / (z1 - z0))
    }

    /// Both one-sided limits at every vertex of either, each found by binary search.
    fn max_gap_by_search(p: (&[f64], &[f64]), q: (&[f64], &[f64]), scale: &[f64]) -> f64 {
        let m = scale.len();
        let mut worst = 0.0f64;
        for &d in p.0.iter().chain(q.0) {
            for right in [false, true] {
                for (c, s) in scale.iter().enumerate() {
                    let a = value_at(p.0, p.1, m, c, d, right);
                    let b = value_at(q.0, q.1, m, c, d, right);
                    worst = worst.max((a - b).abs() / s);
                }
            }
        }
        worst
    }

    #[test]
    fn one_sided_limits_of_a_step() {
        let depth = [1.0, 1.0, 3.0];
        let values = [0.0, 0.5, 0.7];
        assert_eq!(value_at(&depth, &values, 1, 0, 1.0, false), 0.0);
        assert_eq!(value_at(&depth, &values, 1, 0, 1.0, true), 0.5);
        assert!((value_at(&depth, &values, 1, 0, 2.0, true) - 0.6).abs() < 1e-15);
        assert_eq!(value_at(&depth, &values, 1, 0, 0.5, true), 0.0);
        assert_eq!(value_at(&depth, &values, 1, 0, 9.0, false), 0.7);
    }

    #[test]
    fn the_gap_peaks_at_a_vertex() {
        let p = ([0.0, 2.0].as_slice(), [0.0, 1.0].as_slice());
        let q = ([0.0, 1.0, 2.0].as_slice(), [0.0, 0.6, 1.0].as_slice());
        assert!((max_gap(p, q, &[1.0]) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn the_walk_is_the_search_bit_for_bit() {
        // Random polylines of 3 channels on a coarse depth grid (shared depths, steps of
        // several vertices at one depth, one side empty or far from the other).
        let mut next = crate::test_rng::uniform(7);
        let mut line = |n: usize, offset: f64| {
            let mut depth: Vec<f64> = (0..n)
                .map(|_| offset + f64::from((next() * 12.0).floor()) * 0.5)
                .collect();
            depth.sort_by(f64::total_cmp);
            let values: Vec<f64> = (0..n * 3).map(|_| f64::from(next()) * 2.0 - 0.5).collect();
            (depth, values)
        };
        let scale = [1.0, 0.5, 3.0];
        for case in 0..2000 {
            let (np, nq) = (case % 9, (case / 9) % 11);
            let offset = if case % 13 == 0 { 7.0 } else { 0.0 };
            let (p, q) = (line(np, 0.0), line(nq, offset));
            let p = (p.0.as_slice(), p.1.as_slice());
            let q = (q.0.as_slice(), q.1.as_slice());
            let (walk, search) = (max_gap(p, q, &scale), max_gap_by_search(p, q, &scale));
            assert_eq!(walk.to_bits(), search.to_bits(), "case {case}: {p:?} {q:?}");
        }
    }
}
