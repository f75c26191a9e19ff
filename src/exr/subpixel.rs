//! OpenDCX's mask and flags channels between files and images (see [`crate::subpixel`]):
//! files hold them as FLOAT channels, the mask's bits as the floats' bit patterns and the
//! flags as the float's value; images hold them as UINT channels of the 2.2.2 names. Reading
//! decodes the FLOAT masks as the 32-bit patterns they are (never through a float), renames
//! 2.2.1's channels and turns the flags' values into integers; writing stores UINT channels of
//! these names as FLOAT, the mask's bits as they are and the flags as their value (the header
//! and the encoder ask `crate::subpixel::file_type` and `writes_values`, which need no file
//! types, so that this module and the header's do not use each other).

use super::header::{ChannelInfo, PartHeader};
use crate::channel::{role_of, Channel, ChannelData, Role, SampleType};
use crate::error::{Error, Result};
use crate::subpixel::{canonical, Flags, FLAGS, SP1, SP2};

/// The largest integer every float below it represents exactly (2^24).
const EXACT: f32 = 16_777_216.0;

/// Checks a part's mask and flags channels (`channels` as the file lists them): a mask in
/// HALF (half of its bits lost), one half of a mask without the other, two spellings of one
/// channel, and masks or flags on a part without alpha are refused, naming the channel.
pub(crate) fn check(channels: &[ChannelInfo]) -> Result<()> {
    let mut seen: Vec<(&str, &str)> = Vec::new();
    for c in channels {
        let Some(to) = canonical(&c.name) else {
            continue;
        };
        if let Some((other, _)) = seen.iter().find(|(_, t)| *t == to) {
            return Err(Error::invalid_argument(format!(
                "channels {other} and {} are both the subpixel channel {to} (OpenDCX 2.2.1 and \
                 2.2.2 names); keep one",
                c.name
            )));
        }
        seen.push((&c.name, to));
        if c.sample_type == SampleType::Half && to != FLAGS {
            return Err(Error::invalid_argument(format!(
                "channel {} holds subpixel mask bits as HALF, which keeps 16 of each 32 bits: \
                 the masks are lost (OpenDCX writes them as FLOAT)",
                c.name
            )));
        }
    }
    let has = |n: &str| seen.iter().any(|(_, t)| *t == n);
    if has(SP1) != has(SP2) {
        let (there, missing) = if has(SP1) { (SP1, SP2) } else { (SP2, SP1) };
        return Err(Error::invalid_argument(format!(
            "subpixel mask channel {there} without {missing}: a mask needs both halves"
        )));
    }
    let alpha = channels.iter().any(|c| {
        matches!(
            role_of(&c.name, c.sample_type),
            Role::Alpha | Role::ColouredAlpha(_)
        )
    });
    if !seen.is_empty() && !alpha {
        let names: Vec<&str> = seen.iter().map(|(n, _)| *n).collect();
        return Err(Error::invalid_argument(format!(
            "subpixel channels {} on a part without alpha (A, or AR, AG, AB): masks and flags \
             qualify samples' alpha, and there is none",
            names.join(", ")
        )));
    }
    Ok(())
}

/// The types to decode `channels` (the file's list) with: FLOAT mask and flags channels as
/// UINT, so that their bit patterns arrive untouched (both are 4 bytes a sample).
pub(crate) fn decode_types(channels: &[ChannelInfo]) -> Vec<ChannelInfo> {
    channels
        .iter()
        .map(|c| ChannelInfo {
            name: c.name.clone(),
            sample_type: match (canonical(&c.name), c.sample_type) {
                (Some(_), SampleType::Float) => SampleType::Uint,
                (_, t) => t,
            },
        })
        .collect()
}

/// Turns decoded mask and flags channels (decoded with [`decode_types`]) into the UINT
/// channels of images: 2.2.2 names, flags as integers (refusing values that are not whole
/// numbers, or that set bits OpenDCX leaves undefined, with the pixel and sample), and
/// records them in `header` as such. `offsets` are the part's, for the pixel of a bad value.
pub(crate) fn as_read(
    header: &mut PartHeader,
    channels: &mut [Channel],
    offsets: &[usize],
    file_types: &[ChannelInfo],
) -> Result<()> {
    let mut renamed = false;
    for (c, stored) in channels.iter_mut().zip(file_types) {
        let Some(to) = canonical(&c.name) else {
            continue;
        };
        if to == FLAGS {
            let values = match (&c.data, stored.sample_type) {
                // FLOAT, decoded as its bits.
                (ChannelData::Uint(bits), SampleType::Float) => Some(flags_of(
                    bits.iter().map(|b| f32::from_bits(*b)),
                    stored,
                    header,
                    offsets,
                )?),
                // UINT already.
                (ChannelData::Uint(v), _) => {
                    check_bits(v, stored, header, offsets)?;
                    None
                }
                // HALF (OpenDCX 2.2.1's flags fit one).
                (ChannelData::Float(v), _) => {
                    Some(flags_of(v.iter().copied(), stored, header, offsets)?)
                }
            };
            if let Some(v) = values {
                c.data = ChannelData::Uint(v);
            }
        }
        c.sample_type = SampleType::Uint;
        if c.name != to {
            c.name = to.to_string();
            renamed = true;
        }
    }
    if renamed {
        channels.sort_by(|a, b| a.name.as_bytes().cmp(b.name.as_bytes()));
    }
    header.channels = channels
        .iter()
        .map(|c| ChannelInfo {
            name: c.name.clone(),
            sample_type: c.sample_type,
        })
        .collect();
    Ok(())
}

/// The flags a channel's values give, each a whole number below 2^24 with defined bits only.
fn flags_of(
    values: impl Iterator<Item = f32>,
    stored: &ChannelInfo,
    header: &PartHeader,
    offsets: &[usize],
) -> Result<Vec<u32>> {
    let mut out = Vec::new();
    for (i, v) in values.enumerate() {
        if !((0.0..EXACT).contains(&v) && v.fract() == 0.0) {
            return Err(bad(
                stored,
                header,
                offsets,
                i,
                &format!("holds {v}, not a whole number of flags"),
            ));
        }
        out.push(v as u32);
    }
    check_bits(&out, stored, header, offsets)?;
    Ok(out)
}

/// Refuses flags that set bits OpenDCX leaves undefined.
fn check_bits(
    flags: &[u32],
    stored: &ChannelInfo,
    header: &PartHeader,
    offsets: &[usize],
) -> Result<()> {
    if let Some(i) = flags.iter().position(|&f| Flags(f).undefined() != 0) {
        let f = Flags(flags[i]);
        return Err(bad(
            stored,
            header,
            offsets,
            i,
            &format!(
                "holds flags {:#x} with undefined bits {:#x} (defined: {:#x})",
                f.0,
                f.undefined(),
                Flags::DEFINED
            ),
        ));
    }
    Ok(())
}

/// The error for sample `i` of the part, naming the channel, pixel and sample.
fn bad(
    stored: &ChannelInfo,
    header: &PartHeader,
    offsets: &[usize],
    i: usize,
    what: &str,
) -> Error {
    let w = header.data_window;
    let p = offsets.partition_point(|&o| o <= i).saturating_sub(1);
    let width = w.width().max(1);
    let (x, y) = (w.x_min + (p % width) as i32, w.y_min + (p / width) as i32);
    Error::invalid_value(format!(
        "channel {} at pixel ({x}, {y}) sample {}: {what}",
        stored.name,
        i - offsets.get(p).copied().unwrap_or(0)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(name: &str, t: SampleType) -> ChannelInfo {
        ChannelInfo {
            name: name.into(),
            sample_type: t,
        }
    }

    #[test]
    fn bad_layouts_are_refused_by_name() {
        let a = info("A", SampleType::Half);
        let sp1 = info("deepabuf.sp1", SampleType::Float);
        let sp2 = info("deepabuf.sp2", SampleType::Float);
        assert!(check(&[a.clone(), sp1.clone(), sp2.clone()]).is_ok());
        let half = check(&[
            a.clone(),
            sp1.clone(),
            info("deepabuf.sp2", SampleType::Half),
        ]);
        assert!(half.unwrap_err().message().contains("deepabuf.sp2 holds"));
        let one = check(&[a.clone(), sp1.clone()]).unwrap_err();
        assert!(one.message().contains("without deepabuf.sp2"), "{one}");
        let both = check(&[a.clone(), sp1.clone(), info("spmask.1", SampleType::Float)]);
        assert!(both.unwrap_err().message().contains("spmask.1"));
        let no_alpha = check(&[info("Z", SampleType::Float), sp1, sp2]).unwrap_err();
        assert!(no_alpha.message().contains("without alpha"), "{no_alpha}");
        assert!(check(&[a, info("spmask.3", SampleType::Half)]).is_ok());
    }
}
