//! The value policy for sample data: what counts as bad, and whether it is refused or repaired.
//!
//! Bad values are NaN anywhere, infinite colour, alpha outside [0, 1], and `ZBack < Z`. Under
//! [`ValuePolicy::Reject`] (the default) the first one found is an error naming the channel,
//! pixel and sample. Under [`ValuePolicy::Sanitise`] alpha is clamped into [0, 1] (NaN → 0),
//! NaN colour becomes 0, infinite colour becomes ±`f32::MAX`, `ZBack < Z` becomes a point at `Z`,
//! and the [`Report`] counts each repair. NaN depth, and volumes (`ZBack > Z`) with an
//! infinite end, are refused under both: they have no place.

use crate::channel::{Channel, ChannelData, Role};
use crate::error::{Error, Result};
use crate::parallel;
use crate::window::Window;

/// What to do with bad sample values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ValuePolicy {
    /// Refuse the image with an error naming the first bad value.
    #[default]
    Reject,
    /// Repair bad values and count the repairs.
    Sanitise,
}

/// What sanitising changed (all zero under [`ValuePolicy::Reject`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Report {
    /// Alpha values clamped into [0, 1] (NaN counted here, set to 0).
    pub alpha_clamped: u64,
    /// NaN colour values set to 0.
    pub colour_nan_zeroed: u64,
    /// Infinite colour values set to ±`f32::MAX`.
    pub colour_inf_clamped: u64,
    /// Samples with `ZBack < Z` turned into points at `Z`.
    pub zback_raised: u64,
}

impl Report {
    /// True when nothing was changed.
    pub fn is_clean(&self) -> bool {
        *self == Report::default()
    }
}

/// Locates flat sample index `s` as (x, y, sample-in-pixel) for error messages.
fn locate(window: &Window, offsets: &[usize], s: usize) -> (i64, i64, usize) {
    let p = offsets.partition_point(|&o| o <= s).saturating_sub(1);
    let w = window.width().max(1);
    (
        i64::from(window.x_min) + (p % w) as i64,
        i64::from(window.y_min) + (p / w) as i64,
        s - offsets[p],
    )
}

/// Whether no float channel holds a value bad for its role, in one parallel pass over the
/// samples (each range of samples checked in every channel while it is at hand).
fn all_clean(channels: &[Channel], roles: &[Role]) -> bool {
    let checked: Vec<(&[f32], Role)> = channels
        .iter()
        .zip(roles)
        .filter(|(_, role)| **role != Role::Id)
        .filter_map(|(c, role)| Some((c.data.as_float()?, *role)))
        .collect();
    let len = checked.first().map_or(0, |(d, _)| d.len());
    // No short cut inside a range: a fold over it is a vectorised loop.
    let bad_in = |d: &[f32], role: Role| match role {
        Role::Z | Role::ZBack => d.iter().fold(false, |b, v| b | v.is_nan()),
        Role::Alpha | Role::ColouredAlpha(_) => {
            d.iter().fold(false, |b, v| b | !(0.0..=1.0).contains(v))
        }
        Role::Colour => d.iter().fold(false, |b, v| b | !v.is_finite()),
        Role::Id => false,
    };
    let bad = parallel::first_index(len, |r| {
        let bad = checked
            .iter()
            .any(|(d, role)| d.get(r.clone()).is_none_or(|d| bad_in(d, *role)));
        bad.then_some(r.start)
    });
    bad.is_none()
}

/// Checks (and under `Sanitise` repairs) every value; returns the repairs and whether any
/// sample is a volume (`Z < ZBack`).
pub(crate) fn check_values(
    window: &Window,
    offsets: &[usize],
    channels: &mut [Channel],
    roles: &[Role],
    z: usize,
    zback: Option<usize>,
    policy: ValuePolicy,
) -> Result<(Report, bool)> {
    let mut report = Report::default();
    let fail = |name: &str, s: usize, what: &str, v: f32| -> Error {
        let (x, y, i) = locate(window, offsets, s);
        Error::invalid_value(format!(
            "channel {name}: pixel ({x}, {y}) sample {i}: {what} ({v})"
        ))
    };
    // Clean data, the usual case, is found clean by one parallel pass over every channel; the
    // searches and repairs below run only when some value is bad.
    let clean = all_clean(channels, roles);
    for (c, role) in channels.iter_mut().zip(roles).filter(|_| !clean) {
        let name = c.name.clone();
        let ChannelData::Float(data) = &mut c.data else {
            continue;
        };
        // The first bad value found by a parallel search; the serial loops below start there.
        let found = {
            let data = &data[..];
            let first = |bad: fn(&f32) -> bool| {
                parallel::first_index(data.len(), move |r| {
                    let start = r.start;
                    data[r].iter().position(bad).map(|i| start + i)
                })
            };
            match role {
                Role::Z | Role::ZBack => first(|v| v.is_nan()),
                Role::Alpha | Role::ColouredAlpha(_) => first(|v| !(0.0..=1.0).contains(v)),
                Role::Colour => first(|v| !v.is_finite()),
                Role::Id => None,
            }
        };
        let Some(first) = found else {
            continue;
        };
        let data = &mut data[first..];
        let at = |s: usize| first + s;
        match role {
            Role::Z | Role::ZBack => {
                return Err(fail(&name, at(0), "depth is NaN", data[0]));
            }
            Role::Alpha | Role::ColouredAlpha(_) => {
                for (s, v) in data.iter_mut().enumerate() {
                    if (0.0..=1.0).contains(v) {
                        continue;
                    }
                    if policy == ValuePolicy::Reject {
                        return Err(fail(&name, at(s), "alpha outside [0, 1]", *v));
                    }
                    *v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
                    report.alpha_clamped += 1;
                }
            }
            Role::Colour => {
                for (s, v) in data.iter_mut().enumerate() {
                    if v.is_finite() {
                        continue;
                    }
                    if policy == ValuePolicy::Reject {
                        let what = if v.is_nan() {
                            "colour is NaN"
                        } else {
                            "colour is infinite"
                        };
                        return Err(fail(&name, at(s), what, *v));
                    }
                    if v.is_nan() {
                        *v = 0.0;
                        report.colour_nan_zeroed += 1;
                    } else {
                        *v = v.signum() * f32::MAX;
                        report.colour_inf_clamped += 1;
                    }
                }
            }
            Role::Id => {}
        }
    }
    let mut volumes = false;
    if let Some(zb) = zback {
        let (lo, hi) = if z < zb {
            let (a, b) = channels.split_at_mut(zb);
            (&a[z], &mut b[0])
        } else {
            let (a, b) = channels.split_at_mut(z);
            (&b[0], &mut a[zb])
        };
        let (Some(zs), ChannelData::Float(zbs)) = (lo.data.as_float(), &mut hi.data) else {
            return Err(Error::invalid_argument(
                "Z and ZBack must be float channels",
            ));
        };
        let zb_name = hi.name.clone();
        let pairs = |r: std::ops::Range<usize>| zs[r.clone()].iter().zip(&zbs[r]);
        let odd = |r: std::ops::Range<usize>| {
            let start = r.start;
            pairs(r)
                .position(|(&f, &b)| b < f || (b > f && !(f.is_finite() && b.is_finite())))
                .map(|i| start + i)
        };
        if parallel::first_index(zs.len(), odd).is_none() {
            let volume = |r: std::ops::Range<usize>| pairs(r).position(|(f, b)| b > f);
            let volumes = parallel::first_index(zs.len(), volume).is_some();
            return Ok((report, volumes));
        }
        for (s, (front, back)) in zs.iter().zip(zbs.iter_mut()).enumerate() {
            if *back < *front {
                if policy == ValuePolicy::Reject {
                    let (x, y, i) = locate(window, offsets, s);
                    return Err(Error::invalid_value(format!(
                        "channel {zb_name}: pixel ({x}, {y}) sample {i}: ZBack {back} is in front of Z {front}"
                    )));
                }
                *back = *front;
                report.zback_raised += 1;
            } else if *back > *front {
                if !front.is_finite() || !back.is_finite() {
                    let (x, y, i) = locate(window, offsets, s);
                    return Err(Error::invalid_value(format!(
                        "pixel ({x}, {y}) sample {i}: a volume needs finite Z and ZBack (Z {front}, ZBack {back})"
                    )));
                }
                volumes = true;
            }
        }
    }
    Ok((report, volumes))
}
