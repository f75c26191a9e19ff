//! Sample-count maps: where a deep image's cost lives, as a flat image of UINT channels
//! `samples` (samples per pixel) and `volumes` (volume samples, `ZBack > Z`, per pixel).

use crate::flat::FlatImage;
use crate::image::DeepImage;

/// Samples and volume samples per pixel of `image`, over its window.
pub fn sample_counts(image: &DeepImage) -> FlatImage {
    let floats = |i: usize| match &image.channels()[i].data {
        crate::channel::ChannelData::Float(v) => Some(v.as_slice()),
        crate::channel::ChannelData::Uint(_) => None,
    };
    let z = floats(image.layout().z);
    let zb = image.layout().zback.and_then(floats);
    let mut ids = Vec::with_capacity(2 * image.offsets().len().saturating_sub(1));
    for w in image.offsets().windows(2) {
        let volumes = match (z, zb) {
            (Some(z), Some(zb)) => (w[0]..w[1]).filter(|&i| zb[i] > z[i]).count(),
            _ => 0,
        };
        ids.push(u32::try_from(w[1] - w[0]).unwrap_or(u32::MAX));
        ids.push(u32::try_from(volumes).unwrap_or(u32::MAX));
    }
    FlatImage::from_parts(image.window(), Vec::new(), Vec::new())
        .with_ids(vec!["samples".into(), "volumes".into()], ids)
}
