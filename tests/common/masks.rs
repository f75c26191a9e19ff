//! Images with OpenDCX subpixel masks and flags for the tests: masks added to an image,
//! taken off, and an image split by subpixel.

use deepcut::subpixel::{Meta, FLAGS, SP1, SP2};
use deepcut::{Channel, ChannelData, DeepImage};

/// `img` with mask channels holding `mask(sample)` and a flags channel holding
/// `flags(sample)` for every sample (in stored order).
pub fn with_masks(
    img: &DeepImage,
    mask: impl Fn(usize) -> u64,
    flags: impl Fn(usize) -> u32,
) -> DeepImage {
    let n = img.total_samples();
    let mut channels: Vec<Channel> = img
        .channels()
        .iter()
        .filter(|c| !deepcut::subpixel::is_meta_channel(&c.name))
        .cloned()
        .collect();
    channels.push(Channel::uint(SP1, (0..n).map(|i| mask(i) as u32).collect()));
    channels.push(Channel::uint(
        SP2,
        (0..n).map(|i| (mask(i) >> 32) as u32).collect(),
    ));
    channels.push(Channel::uint(FLAGS, (0..n).map(&flags).collect()));
    let counts: Vec<u32> = img.counts().map(|c| c as u32).collect();
    DeepImage::new(img.window(), &counts, channels)
        .unwrap()
        .with_volume_model(img.volume_model())
}

/// `img` without its mask and flags channels.
pub fn without_masks(img: &DeepImage) -> DeepImage {
    keep(img, |_| true, false)
}

/// The samples of `img` that cover subpixel bit `s`, without mask and flags channels: what
/// that subpixel of every pixel sees.
pub fn subpixel_image(img: &DeepImage, s: usize) -> DeepImage {
    let meta = Meta::of(img);
    keep(img, |i| meta.mask(i).covers(s), false)
}

/// The samples of `img` for which `want` holds (all channels when `meta`, else without the
/// mask and flags channels).
pub fn keep(img: &DeepImage, want: impl Fn(usize) -> bool, meta: bool) -> DeepImage {
    let chosen: Vec<bool> = (0..img.total_samples()).map(want).collect();
    let counts: Vec<u32> = img
        .offsets()
        .windows(2)
        .map(|w| chosen[w[0]..w[1]].iter().filter(|&&c| c).count() as u32)
        .collect();
    let channels = img
        .channels()
        .iter()
        .filter(|c| meta || !deepcut::subpixel::is_meta_channel(&c.name))
        .map(|c| Channel {
            name: c.name.clone(),
            sample_type: c.sample_type,
            data: match &c.data {
                ChannelData::Float(v) => ChannelData::Float(
                    v.iter()
                        .zip(&chosen)
                        .filter(|(_, &k)| k)
                        .map(|(x, _)| *x)
                        .collect(),
                ),
                ChannelData::Uint(v) => ChannelData::Uint(
                    v.iter()
                        .zip(&chosen)
                        .filter(|(_, &k)| k)
                        .map(|(x, _)| *x)
                        .collect(),
                ),
            },
        })
        .collect();
    DeepImage::new(img.window(), &counts, channels)
        .unwrap()
        .with_volume_model(img.volume_model())
}

/// A mask from a hash of `i`: partial, full (all bits or none) now and then.
pub fn some_mask(i: usize, seed: u64) -> u64 {
    let mut x = (i as u64)
        .wrapping_add(seed)
        .wrapping_mul(0x9e37_79b9_7f4a_7c15);
    x ^= x >> 29;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 32;
    match x % 7 {
        0 => 0,
        1 => u64::MAX,
        // A half-plane of the pixel, so that neighbouring samples share subpixel classes.
        2 => 0x0f0f_0f0f_0f0f_0f0f,
        3 => 0xffff_ffff_0000_0000,
        _ => x | 1,
    }
}
