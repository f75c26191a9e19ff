//! An exact rational reference for point-sample compositing, independent of the library: it
//! works on the samples as exact rationals (every f32 is one), sorts them, and integrates the
//! coincident groups' polynomials symbolically. It knows the ordered and midpoint policies.

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, ToPrimitive, Zero};

pub type Q = BigRational;

pub fn q(x: f32) -> Q {
    Q::from_float(f64::from(x)).expect("finite")
}

/// One sample of one input: depth, alpha, colours, and whether it holds out.
#[derive(Clone, Debug)]
pub struct Sample {
    pub z: f32,
    pub a: f32,
    pub c: Vec<f32>,
    pub input: usize,
    pub index: usize,
    pub holdout: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Policy {
    Ordered,
    Midpoint,
}

/// Exact flat result of one pixel: (colours, alpha), and the sum of |terms| for error bounds.
pub struct Exact {
    pub colour: Vec<f64>,
    pub alpha: f64,
    pub magnitude: f64,
}

/// `∫₀¹ Π_{j≠i} (1 - α_j t) dt` exactly.
fn midpoint_weight(alphas: &[Q], i: usize) -> Q {
    // Coefficients of the product polynomial in t.
    let mut poly: Vec<Q> = vec![Q::one()];
    for (j, a) in alphas.iter().enumerate() {
        if j == i {
            continue;
        }
        let mut next = vec![Q::zero(); poly.len() + 1];
        for (k, c) in poly.iter().enumerate() {
            next[k] += c.clone();
            next[k + 1] -= c * a;
        }
        poly = next;
    }
    poly.iter()
        .enumerate()
        .map(|(k, c)| c / Q::from_integer(BigInt::from(k as u64 + 1)))
        .fold(Q::zero(), |s, x| s + x)
}

/// Composites the samples of one pixel exactly.
pub fn flat(mut samples: Vec<Sample>, policy: Policy, channels: usize) -> Exact {
    samples.sort_by(|a, b| {
        a.z.total_cmp(&b.z)
            .then(a.input.cmp(&b.input))
            .then(a.index.cmp(&b.index))
    });
    let mut t = Q::one();
    let mut colour = vec![Q::zero(); channels];
    let mut alpha = Q::zero();
    let mut magnitude = 0.0;
    let mut i = 0;
    while i < samples.len() {
        let mut j = i;
        while j < samples.len() && samples[j].z == samples[i].z {
            j += 1;
        }
        let group = &samples[i..j];
        let alphas: Vec<Q> = group.iter().map(|s| q(s.a)).collect();
        let weights: Vec<Q> = match policy {
            Policy::Ordered => {
                let mut w = Vec::new();
                let mut p = Q::one();
                for a in &alphas {
                    w.push(p.clone());
                    p *= Q::one() - a;
                }
                w
            }
            Policy::Midpoint => (0..group.len())
                .map(|k| midpoint_weight(&alphas, k))
                .collect(),
        };
        for (k, s) in group.iter().enumerate() {
            magnitude += s.c.iter().map(|c| c.abs() as f64).sum::<f64>() + s.a as f64;
            if s.holdout {
                continue;
            }
            let w = &t * &weights[k];
            alpha += &w * &alphas[k];
            for (o, c) in colour.iter_mut().zip(&s.c) {
                *o += &w * q(*c);
            }
        }
        for a in &alphas {
            t *= Q::one() - a;
        }
        i = j;
    }
    Exact {
        colour: colour.iter().map(|c| c.to_f64().unwrap()).collect(),
        alpha: alpha.to_f64().unwrap(),
        magnitude,
    }
}

/// The bound on |deepcut − exact| for an f32 output: the final rounding to f32 (2⁻²⁴ relative)
/// plus f64 accumulation, whose error is at most a few units of 2⁻⁵³ per operation on terms no
/// larger than `magnitude` (64 operations is far more than a test pixel has).
pub fn tolerance(exact: f64, magnitude: f64) -> f64 {
    exact.abs() * 2f64.powi(-24) + magnitude * 64.0 * 2f64.powi(-53) + f64::from(f32::MIN_POSITIVE)
}

/// The bound when the result went through a deep image first: each stored sample value was
/// rounded to f32 once more (2⁻²⁴ of a term no larger than `magnitude`).
pub fn tolerance_stored(exact: f64, magnitude: f64) -> f64 {
    tolerance(exact, magnitude) + magnitude * 2f64.powi(-24)
}
