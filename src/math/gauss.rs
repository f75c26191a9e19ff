//! Gauss–Legendre nodes and weights on [0, 1]. An m-node rule integrates polynomials of degree
//! up to 2m - 1 exactly, with positive weights, so it evaluates the midpoint-policy integrals
//! (polynomials with positive integrands) in closed form without cancellation.

use std::sync::OnceLock;

/// Largest rule kept in the shared table; larger rules are computed into caller scratch.
const TABLE_MAX: usize = 512;

/// The m-node rule as (node, weight) pairs on [0, 1]: from a table filled once per size on
/// first use, or (past the table) computed into `scratch`, which keeps the last size asked.
pub(crate) fn rule(m: usize, scratch: &mut Vec<(f64, f64)>) -> &[(f64, f64)] {
    static TABLE: [OnceLock<Vec<(f64, f64)>>; TABLE_MAX] = [const { OnceLock::new() }; TABLE_MAX];
    if (1..=TABLE_MAX).contains(&m) {
        return TABLE[m - 1].get_or_init(|| {
            let mut v = Vec::with_capacity(m);
            compute(m, &mut v);
            v
        });
    }
    if scratch.len() != m {
        compute(m, scratch);
    }
    scratch
}

/// Newton's method on the Legendre polynomial P_m from the Chebyshev-like first guess.
fn compute(m: usize, out: &mut Vec<(f64, f64)>) {
    out.clear();
    let mf = m as f64;
    for i in 0..m {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (mf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(m, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            if dx.abs() <= 1e-16 * x.abs().max(1e-300) {
                break;
            }
        }
        let (_, d) = legendre(m, x);
        if d.is_finite() {
            dp = d;
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push(((1.0 - x) * 0.5, w * 0.5));
    }
}

/// P_m(x) and P_m'(x) by the three-term recurrence.
fn legendre(m: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=m {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    if m == 0 {
        return (1.0, 0.0);
    }
    let d = m as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_integrate_monomials_exactly() {
        let mut scratch = Vec::new();
        for m in [1usize, 2, 5, 17, 32, 40, 500] {
            let r = rule(m, &mut scratch).to_vec();
            assert_eq!(r.len(), m);
            for deg in [0usize, 1, 2 * m - 1] {
                let got: f64 = r.iter().map(|(t, w)| w * t.powi(deg as i32)).sum();
                let exact = 1.0 / (deg as f64 + 1.0);
                // m terms each rounded once: the sum is within ~m ulps of the exact value.
                assert!(
                    (got - exact).abs() <= 4.0 * m as f64 * f64::EPSILON * exact.max(1e-3),
                    "m={m} deg={deg}: {got} vs {exact}"
                );
            }
        }
    }
}
