//! Objects by id: the samples whose id (a UINT channel such as `id` or `objectid`) is one of
//! the chosen, cut out by every other sample of the image and by further holdouts, flat or
//! deep. Each object's matte is the cutout of its samples by the rest, so the mattes of a
//! partition of the ids add up to the flattened image: the ADD identity, object by object.

use super::{cutout, cutout_deep};
use crate::channel::{Channel, ChannelData};
use crate::error::{Error, Result};
use crate::flat::FlatImage;
use crate::glob::glob;
use crate::image::DeepImage;
use crate::options::Options;
use crate::validate::ValuePolicy;
use std::ops::RangeInclusive;

/// A set of ids: single values and inclusive ranges.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct IdSet {
    ranges: Vec<RangeInclusive<u32>>,
}

impl IdSet {
    /// No id.
    pub fn new() -> IdSet {
        IdSet::default()
    }

    /// Adds the ids `first..=last`.
    pub fn add(&mut self, ids: RangeInclusive<u32>) {
        self.ranges.push(ids);
    }

    /// True when `id` is in the set.
    pub fn contains(&self, id: u32) -> bool {
        self.ranges.iter().any(|r| r.contains(&id))
    }

    /// True when no id is in the set.
    pub fn is_empty(&self) -> bool {
        self.ranges.iter().all(|r| r.is_empty())
    }
}

/// `image` split into the samples whose `channel` is in `ids` and the others: two images
/// over the same window with the same channels.
pub fn split_by_id(
    image: &DeepImage,
    channel: &str,
    ids: &IdSet,
) -> Result<(DeepImage, DeepImage)> {
    let Some(c) = image.channel(channel) else {
        return Err(Error::invalid_argument(format!(
            "the image has no channel {channel}"
        )));
    };
    let ChannelData::Uint(values) = &c.data else {
        return Err(Error::invalid_argument(format!(
            "channel {channel} is not an id (UINT) channel"
        )));
    };
    let chosen: Vec<bool> = values.iter().map(|&v| ids.contains(v)).collect();
    let part = |want: bool| -> Result<DeepImage> {
        let mut offsets = crate::alloc::with_capacity(image.offsets().len())?;
        offsets.push(0usize);
        let mut n = 0;
        for w in image.offsets().windows(2) {
            n += chosen[w[0]..w[1]].iter().filter(|&&c| c == want).count();
            offsets.push(n);
        }
        let channels = image
            .channels()
            .iter()
            .map(|c| Channel {
                name: c.name.clone(),
                sample_type: c.sample_type,
                data: match &c.data {
                    ChannelData::Float(v) => ChannelData::Float(keep(v, &chosen, want)),
                    ChannelData::Uint(v) => ChannelData::Uint(keep(v, &chosen, want)),
                },
            })
            .collect();
        let (img, _) =
            DeepImage::from_offsets(image.window(), offsets, channels, ValuePolicy::Reject)?;
        Ok(img.with_volume_model(image.volume_model()))
    };
    Ok((part(true)?, part(false)?))
}

fn keep<T: Copy>(v: &[T], chosen: &[bool], want: bool) -> Vec<T> {
    v.iter()
        .zip(chosen)
        .filter(|(_, &c)| c == want)
        .map(|(&x, _)| x)
        .collect()
}

/// The flat matte of the objects `ids` (by `channel`): their samples cut out by every other
/// sample of `image` and by `holdouts`.
pub fn select(
    image: &DeepImage,
    channel: &str,
    ids: &IdSet,
    holdouts: &[&DeepImage],
    options: &Options,
) -> Result<FlatImage> {
    let (chosen, rest) = split_by_id(image, channel, ids)?;
    cutout(&chosen, &behind(&rest, holdouts), options)
}

/// What cuts a selection out: the image's other samples, then the holdouts.
fn behind<'a>(rest: &'a DeepImage, holdouts: &[&'a DeepImage]) -> Vec<&'a DeepImage> {
    std::iter::once(rest)
        .chain(holdouts.iter().copied())
        .collect()
}

/// [`select`] as a deep image (it flattens to the flat matte).
pub fn select_deep(
    image: &DeepImage,
    channel: &str,
    ids: &IdSet,
    holdouts: &[&DeepImage],
    options: &Options,
) -> Result<DeepImage> {
    let (chosen, rest) = split_by_id(image, channel, ids)?;
    cutout_deep(&chosen, &behind(&rest, holdouts), options)
}

/// The objects a string-vector manifest names (OpenEXR's `objectID` convention: entries
/// `NAME,ID`, the id after the last comma) whose name matches `pattern` (`*` matches any
/// run of characters); entries without a numeric id are skipped.
pub fn manifest_ids(entries: &[String], pattern: &str) -> Vec<(String, u32)> {
    entries
        .iter()
        .filter_map(|e| {
            let (name, id) = e.rsplit_once(',')?;
            let id = id.trim().parse().ok()?;
            glob(pattern, name).then(|| (name.to_string(), id))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifest_entries_give_names_and_ids() {
        let m: Vec<String> = [
            "circle/small,green,31",
            "blob/big,yellow,7",
            "no id",
            "x,notanumber",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        assert_eq!(
            manifest_ids(&m, "circle/*"),
            vec![("circle/small,green".to_string(), 31)]
        );
        assert_eq!(manifest_ids(&m, "*").len(), 2);
        let mut set = IdSet::new();
        assert!(set.is_empty());
        set.add(3..=5);
        set.add(9..=9);
        assert!(set.contains(3) && set.contains(5) && set.contains(9));
        assert!(!set.contains(6) && !set.contains(2));
    }
}
