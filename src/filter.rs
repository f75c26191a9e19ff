//! The resampling filters, one kernel each: what a deep resize weights input pixels with
//! (`ops::resize`) and what subpixels are weighted with when a pixel is composited per
//! subpixel (`ops::subpixel`).

/// A resampling filter, its radius in input pixels when not shrinking (widened by the ratio
/// when shrinking).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// The input pixels whose centres fall in the output pixel (radius 1/2).
    Box,
    /// Tent, radius 1.
    Triangle,
    /// Gaussian of standard deviation 1/2, cut at radius 3/2.
    Gaussian,
    /// Catmull-Rom cubic (Mitchell-Netravali B = 0, C = 1/2), radius 2: negative lobes.
    CatmullRom,
    /// Mitchell-Netravali cubic, B = C = 1/3, radius 2: negative lobes.
    Mitchell,
    /// Lanczos, `sinc(t) sinc(t/3)`, radius 3: negative lobes.
    Lanczos3,
}

impl Filter {
    /// The filter a name gives: `box`, `triangle` (or `tent`), `gaussian`, `catmull-rom`,
    /// `mitchell`, `lanczos3` (oiiotool's names).
    pub fn from_name(name: &str) -> Option<Filter> {
        match name {
            "box" => Some(Filter::Box),
            "triangle" | "tent" => Some(Filter::Triangle),
            "gaussian" => Some(Filter::Gaussian),
            "catmull-rom" | "catrom" => Some(Filter::CatmullRom),
            "mitchell" => Some(Filter::Mitchell),
            "lanczos3" => Some(Filter::Lanczos3),
            _ => None,
        }
    }

    /// True when some weights are negative: the deep resize clamps them (module docs).
    pub fn has_negative_lobes(self) -> bool {
        matches!(
            self,
            Filter::CatmullRom | Filter::Mitchell | Filter::Lanczos3
        )
    }

    /// The filter's weight at `t` pixels from its centre (before widening).
    pub(crate) fn weight(self, t: f64) -> f64 {
        match self {
            Filter::Box => f64::from(u8::from((-0.5..0.5).contains(&t))),
            Filter::Triangle => (1.0 - t.abs()).max(0.0),
            Filter::Gaussian if t.abs() <= 1.5 => (-2.0 * t * t).exp(),
            Filter::Gaussian => 0.0,
            Filter::CatmullRom => cubic(0.0, 0.5, t),
            Filter::Mitchell => cubic(1.0 / 3.0, 1.0 / 3.0, t),
            Filter::Lanczos3 if t.abs() < 3.0 => sinc(t) * sinc(t / 3.0),
            Filter::Lanczos3 => 0.0,
        }
    }

    /// How far from its centre the filter reaches, in pixels (before widening).
    pub(crate) fn radius(self) -> f64 {
        match self {
            Filter::Box => 0.5,
            Filter::Triangle => 1.0,
            Filter::Gaussian => 1.5,
            Filter::CatmullRom | Filter::Mitchell => 2.0,
            Filter::Lanczos3 => 3.0,
        }
    }
}

/// Mitchell and Netravali's cubic of parameters `b`, `c` at `t` ("Reconstruction Filters in
/// Computer Graphics", 1988, eq. 8), 0 from |t| = 2.
fn cubic(b: f64, c: f64, t: f64) -> f64 {
    let x = t.abs();
    let v = if x < 1.0 {
        (12.0 - 9.0 * b - 6.0 * c) * x * x * x + (-18.0 + 12.0 * b + 6.0 * c) * x * x + 6.0
            - 2.0 * b
    } else if x < 2.0 {
        (-b - 6.0 * c) * x * x * x
            + (6.0 * b + 30.0 * c) * x * x
            + (-12.0 * b - 48.0 * c) * x
            + 8.0 * b
            + 24.0 * c
    } else {
        0.0
    };
    v / 6.0
}

/// `sin(πt) / (πt)`, 1 at 0.
fn sinc(t: f64) -> f64 {
    if t == 0.0 {
        1.0
    } else {
        let x = std::f64::consts::PI * t;
        x.sin() / x
    }
}
