//! The three deep compressions (NONE, RLE, ZIPS), as OpenEXR applies them to count tables and
//! sample data alike: packing and unpacking one block, the RLE codec. Flat ZIP blocks pack as
//! ZIPS blocks do (only the number of scanlines per block differs).

use super::bytes::format_error;
use super::transform::{predict_and_interleave, split_and_difference};
use super::zlib;
use crate::error::{Error, Result};
use crate::profile::Stage;
use std::cell::RefCell;

/// How a deep part's blocks are compressed; deep data allows only these three.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Compression {
    /// Stored as is.
    None,
    /// Run-length encoding of the transformed bytes.
    Rle,
    /// zlib of the transformed bytes, one scanline per block.
    Zips,
}

impl Compression {
    /// The compression with OpenEXR id `id`, or an `Unsupported` error for ids deep data
    /// cannot use (ZIP, PIZ, PXR24, B44, DWA, newer ids).
    pub fn from_id(id: u8) -> Result<Self> {
        const NAMES: [&str; 10] = [
            "NONE", "RLE", "ZIPS", "ZIP", "PIZ", "PXR24", "B44", "B44A", "DWAA", "DWAB",
        ];
        match id {
            0 => Ok(Compression::None),
            1 => Ok(Compression::Rle),
            2 => Ok(Compression::Zips),
            _ => Err(Error::unsupported(match NAMES.get(usize::from(id)) {
                Some(name) => format!("{name} compression is not allowed for deep data"),
                None => format!("unknown compression id {id}"),
            })),
        }
    }

    /// The OpenEXR id.
    pub fn id(self) -> u8 {
        match self {
            Compression::None => 0,
            Compression::Rle => 1,
            Compression::Zips => 2,
        }
    }

    /// The largest unpacked/packed ratio a block can have: bounds sizes claimed by a file.
    pub(crate) fn max_ratio(self) -> u64 {
        match self {
            Compression::None => 1,
            // One run of 128 bytes costs 2 bytes.
            Compression::Rle => 64,
            // deflate's best case is about 1032:1; keep a margin for the zlib wrapper.
            Compression::Zips => 1100,
        }
    }
}

/// Undoes a packed block into `out` (its exact unpacked size): raw when the sizes are equal,
/// else decompress, predictor, interleave. `scratch` is reused between calls.
pub(crate) fn unpack(
    compression: Compression,
    packed: &[u8],
    out: &mut [u8],
    scratch: &mut Vec<u8>,
    what: &str,
) -> Result<()> {
    if packed.len() == out.len() {
        out.copy_from_slice(packed);
        return Ok(());
    }
    let t = room(scratch, out.len());
    match compression {
        Compression::None => {
            return Err(format_error(format!(
                "uncompressed {what} holds {} bytes, expected {}",
                packed.len(),
                out.len()
            )))
        }
        Compression::Rle => rle_decode(packed, t, what)?,
        Compression::Zips => zlib::inflate(packed, t, what)?,
    }
    let n = out.len();
    crate::profile::timed(Stage::Unpack, n, || predict_and_interleave(t, out));
    Ok(())
}

thread_local! {
    /// The last block this thread packed and what it packed to: a block equal to it (rows of
    /// empty pixels, runs of equal values) is copied, not compressed again. The compressors
    /// are deterministic, so the bytes are those compressing would give.
    static LAST: RefCell<(Compression, Vec<u8>, Vec<u8>)> =
        const { RefCell::new((Compression::None, Vec::new(), Vec::new())) };
}

/// Packs `raw` into `out` (cleared first); stores it raw when compression does not shrink it,
/// which the reader recognises by equal packed and unpacked sizes.
pub(crate) fn pack(compression: Compression, raw: &[u8], out: &mut Vec<u8>, scratch: &mut Vec<u8>) {
    if compression == Compression::None || raw.is_empty() {
        out.clear();
        out.extend_from_slice(raw);
        return;
    }
    let again = LAST.with_borrow(|(c, last, packed)| {
        let same = *c == compression && last[..] == *raw;
        if same {
            out.clear();
            out.extend_from_slice(packed);
        }
        same
    });
    if again {
        return;
    }
    pack_anew(compression, raw, out, scratch);
    LAST.with_borrow_mut(|(c, last, packed)| {
        *c = compression;
        last.clear();
        last.extend_from_slice(raw);
        packed.clear();
        packed.extend_from_slice(out);
    });
}

/// [`pack`] without the memory of the last block.
fn pack_anew(compression: Compression, raw: &[u8], out: &mut Vec<u8>, scratch: &mut Vec<u8>) {
    out.clear();
    if compression != Compression::None && !raw.is_empty() {
        let t = room(scratch, raw.len());
        crate::profile::timed(Stage::Pack, raw.len(), || split_and_difference(raw, t));
        match compression {
            Compression::Rle => rle_encode(t, out),
            Compression::Zips => zlib::deflate(t, out),
            Compression::None => {}
        }
        if !out.is_empty() && out.len() < raw.len() {
            return;
        }
        out.clear();
    }
    out.extend_from_slice(raw);
}

/// The first `n` bytes of `v`, grown when shorter (never shrunk, so not zeroed again on every
/// block); the caller overwrites them.
pub(crate) fn room(v: &mut Vec<u8>, n: usize) -> &mut [u8] {
    if v.len() < n {
        v.resize(n, 0);
    }
    &mut v[..n]
}

/// OpenEXR RLE: a signed count byte; `-n` is followed by `n` literal bytes, `n >= 0` by one
/// byte repeated `n + 1` times. `out` must be filled exactly.
fn rle_decode(packed: &[u8], out: &mut [u8], what: &str) -> Result<()> {
    let bad = || format_error(format!("RLE data of {what} is corrupt"));
    let (mut i, mut o) = (0usize, 0usize);
    while i < packed.len() {
        let c = packed[i] as i8;
        i += 1;
        if c < 0 {
            let n = usize::from(c.unsigned_abs());
            let src = packed.get(i..i + n).ok_or_else(bad)?;
            out.get_mut(o..o + n).ok_or_else(bad)?.copy_from_slice(src);
            i += n;
            o += n;
        } else {
            let n = c as usize + 1;
            let v = *packed.get(i).ok_or_else(bad)?;
            out.get_mut(o..o + n).ok_or_else(bad)?.fill(v);
            i += 1;
            o += n;
        }
    }
    if o != out.len() {
        return Err(format_error(format!(
            "RLE data of {what} unpacks to {o} bytes, expected {}",
            out.len()
        )));
    }
    Ok(())
}

/// OpenEXR's `rleCompress`: runs of at least 3 equal bytes (up to 128) become 2 bytes,
/// everything else is copied in literal groups of up to 127.
fn rle_encode(data: &[u8], out: &mut Vec<u8>) {
    const MIN_RUN: usize = 3;
    const MAX_RUN: usize = 127;
    let end = data.len();
    let mut start = 0;
    let mut run_end = 1;
    while start < end {
        while run_end < end && data[start] == data[run_end] && run_end - start - 1 < MAX_RUN {
            run_end += 1;
        }
        if run_end - start >= MIN_RUN {
            out.push((run_end - start - 1) as u8);
            out.push(data[start]);
            start = run_end;
        } else {
            while run_end < end
                && (run_end + 1 >= end
                    || data[run_end] != data[run_end + 1]
                    || run_end + 2 >= end
                    || data[run_end + 1] != data[run_end + 2])
                && run_end - start < MAX_RUN
            {
                run_end += 1;
            }
            out.push((-((run_end - start) as i32)) as i8 as u8);
            out.extend_from_slice(&data[start..run_end]);
            start = run_end;
        }
        run_end += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip(c: Compression, raw: &[u8]) {
        let (mut packed, mut scratch) = (Vec::new(), Vec::new());
        pack(c, raw, &mut packed, &mut scratch);
        assert!(packed.len() <= raw.len());
        let mut back = vec![0u8; raw.len()];
        unpack(c, &packed, &mut back, &mut scratch, "test").unwrap();
        assert_eq!(back, raw, "{c:?} {}", raw.len());
    }

    #[test]
    fn every_compression_round_trips() {
        let mut state = 12345u32;
        let mut noise = |n: usize| -> Vec<u8> {
            (0..n)
                .map(|_| {
                    state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                    (state >> 24) as u8
                })
                .collect()
        };
        let mut cases: Vec<Vec<u8>> = vec![vec![], vec![7], vec![1, 2, 3], vec![0; 1000]];
        cases.push(noise(999));
        cases.push((0..5000u32).map(|i| (i / 300) as u8).collect());
        let mut mixed = noise(300);
        mixed.extend([9u8; 400]);
        mixed.extend(noise(3));
        cases.push(mixed);
        for c in [Compression::None, Compression::Rle, Compression::Zips] {
            for raw in &cases {
                round_trip(c, raw);
            }
        }
    }

    #[test]
    fn corrupt_blocks_are_errors() {
        let mut s = Vec::new();
        let mut out = [0u8; 8];
        assert!(unpack(Compression::Rle, &[5, 1], &mut out, &mut s, "t").is_err());
        assert!(unpack(Compression::Rle, &[0x80], &mut out, &mut s, "t").is_err());
        assert!(unpack(Compression::Zips, &[1, 2, 3], &mut out, &mut s, "t").is_err());
        assert!(unpack(Compression::None, &[1, 2, 3], &mut out, &mut s, "t").is_err());
        assert_eq!(
            Compression::from_id(3).unwrap_err().kind(),
            crate::ErrorKind::Unsupported
        );
        assert!(Compression::from_id(200)
            .unwrap_err()
            .message()
            .contains("unknown"));
    }
}
