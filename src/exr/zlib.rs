//! The zlib streams of ZIPS and ZIP blocks: deflate through libdeflate at OpenEXR's level, one
//! compressor per thread; inflate through fdeflate, straight into the block's known size.
//!
//! Measured on the real deep files (every ZIPS blob of LowResLeftView and the deep test images,
//! one thread): libdeflate deflates at level 4 about 1.9× faster than miniz_oxide and 2.3–2.7×
//! faster than zlib 1.2.13 at level 4 (1.8–2.2× on flat HALF blocks), to slightly smaller
//! streams; fdeflate (pure Rust, already a dependency of `png`) inflates 5–8% faster than
//! libdeflate over all blobs (not on every file), 1.6× faster than miniz_oxide and 1.7× faster
//! than zlib.

use super::bytes::format_error;
use crate::error::Result;
use libdeflater::{CompressionLvl, Compressor};
use std::cell::RefCell;

/// OpenEXR's default zlib level. OpenEXR 3.1 passes `s_DefaultZipCompressionLevel = 4`
/// (src/lib/OpenEXR/ImfHeader.cpp) to zlib's `compress2` (ImfZip.cpp); 3.2, which moved to
/// libdeflate, keeps 4 (`EXR_DEFAULT_ZLIB_COMPRESS_LEVEL`, src/lib/OpenEXRCore/compression.c).
const LEVEL: i32 = 4;

thread_local! {
    /// libdeflate's compressor allocates its match-finder tables: one per thread, kept.
    static COMPRESSOR: RefCell<Option<Compressor>> = const { RefCell::new(None) };
}

/// Replaces the contents of `out` by the zlib stream of `raw`; leaves `out` empty if the
/// compressor fails (the caller then stores the block raw).
pub(crate) fn deflate(raw: &[u8], out: &mut Vec<u8>) {
    out.clear();
    COMPRESSOR.with_borrow_mut(|slot| {
        let compressor = slot
            .get_or_insert_with(|| Compressor::new(CompressionLvl::new(LEVEL).unwrap_or_default()));
        out.resize(compressor.zlib_compress_bound(raw.len()), 0);
        let n = compressor.zlib_compress(raw, out).unwrap_or(0);
        out.truncate(n);
    });
}

/// Inflates the zlib stream `packed` into `out`, which it must fill exactly: a stream that
/// is corrupt, fails its checksum, or holds fewer or more bytes is an error naming `what`.
pub(crate) fn inflate(packed: &[u8], out: &mut [u8], what: &str) -> Result<()> {
    let mut d = fdeflate::Decompressor::new();
    let (mut read, mut written) = (0, 0);
    while !d.is_done() {
        let (r, w) = d
            .read(&packed[read..], out, written, true)
            .map_err(|e| format_error(format!("zlib data of {what} is corrupt ({e:?})")))?;
        if r == 0 && w == 0 {
            // The output is full and the stream goes on.
            return Err(format_error(format!(
                "zlib data of {what} inflates to more than the expected {} bytes",
                out.len()
            )));
        }
        read += r;
        written += w;
    }
    if written != out.len() {
        return Err(format_error(format!(
            "zlib data of {what} inflates to {written} bytes, expected {}",
            out.len()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_round_trip_and_wrong_sizes_are_errors() {
        let raw: Vec<u8> = (0..5000u32).map(|i| (i * i / 97) as u8).collect();
        let mut z = Vec::new();
        deflate(&raw, &mut z);
        assert!(!z.is_empty() && z.len() < raw.len());
        let mut back = vec![0u8; raw.len()];
        inflate(&z, &mut back, "t").unwrap();
        assert_eq!(back, raw);
        let mut short = vec![0u8; raw.len() - 1];
        let e = inflate(&z, &mut short, "t").unwrap_err();
        assert!(e.message().contains("more than"), "{e}");
        let mut long = vec![0u8; raw.len() + 1];
        let e = inflate(&z, &mut long, "t").unwrap_err();
        assert!(e.message().contains("inflates to 5000 bytes"), "{e}");
        let mut bad = z.clone();
        let at = bad.len() / 2;
        bad[at] ^= 0x5a;
        assert!(inflate(&bad, &mut back, "t").is_err());
        let mut tail = z.clone();
        let last = tail.len() - 1;
        tail[last] ^= 1;
        let e = inflate(&tail, &mut back, "t").unwrap_err();
        assert!(e.message().contains("corrupt"), "{e}");
        assert!(inflate(&z[..z.len() - 5], &mut back, "t").is_err());
        assert!(inflate(&[], &mut back, "t").is_err());
    }

    #[test]
    fn every_length_round_trips() {
        let mut z = Vec::new();
        for n in 0..300usize {
            let raw: Vec<u8> = (0..n).map(|i| (i % 13 * 19) as u8).collect();
            deflate(&raw, &mut z);
            let mut back = vec![0u8; n];
            inflate(&z, &mut back, "t").unwrap();
            assert_eq!(back, raw, "{n} bytes");
        }
    }
}
