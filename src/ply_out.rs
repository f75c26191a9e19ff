//! Points as binary little-endian PLY (the Stanford polygon format, which Houdini, Blender,
//! MeshLab and CloudCompare open): one `vertex` element per point with `float x y z` (the
//! position), `float r g b` (the colour, unpremultiplied, linear), `float alpha`, `uchar red
//! green blue` (the colour clamped to 0 to 1 and sRGB-encoded to 8 bits, the colour viewers
//! show) and one `uint` property per id channel. The points come a block at a time; the
//! header, whose vertex count is known only at the end, is written last over a header of the
//! same length (a comment line takes up the difference).

use crate::error::Result;
use crate::ops::Points;
use crate::output_file::{self, PendingFile, StagedFile};
use crate::png_out::srgb;
use std::path::Path;

/// The widest vertex count the header makes room for (`u64::MAX` has 20 digits).
const COUNT_DIGITS: usize = 20;

/// A PLY file of points being written block by block.
#[derive(Debug)]
pub struct PlyWriter {
    out: StagedFile,
    ids: Vec<String>,
    count: u64,
    header_len: usize,
}

/// The property names of the id channels `ids`: white space made `_`, a name PLY or the
/// colour already uses prefixed with `id_`.
fn property_names(ids: &[String]) -> Vec<String> {
    const TAKEN: [&str; 10] = [
        "x", "y", "z", "r", "g", "b", "alpha", "red", "green", "blue",
    ];
    ids.iter()
        .map(|n| {
            let n: String = n
                .chars()
                .map(|c| if c.is_whitespace() { '_' } else { c })
                .collect();
            match TAKEN.contains(&n.as_str()) || n.is_empty() {
                true => format!("id_{n}"),
                false => n,
            }
        })
        .collect()
}

/// The header for `count` points with id properties `ids`, its comment padded by `pad`
/// spaces.
fn header(count: u64, ids: &[String], pad: usize) -> String {
    let mut h = String::from("ply\nformat binary_little_endian 1.0\n");
    h += "comment deepcut points: position, colour (linear, unpremultiplied), alpha, colour \
          (8-bit sRGB), ids";
    h.extend(std::iter::repeat_n(' ', pad));
    h += &format!("\nelement vertex {count}\n");
    for p in ["x", "y", "z", "r", "g", "b", "alpha"] {
        h += &format!("property float {p}\n");
    }
    for p in ["red", "green", "blue"] {
        h += &format!("property uchar {p}\n");
    }
    for id in ids {
        h += &format!("property uint {id}\n");
    }
    h + "end_header\n"
}

/// The 8-bit sRGB code of a linear colour value, clamped to 0 to 1 (NaN: 0).
fn srgb8(v: f32) -> u8 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    (srgb(f64::from(v)) * 255.0).round() as u8
}

impl PlyWriter {
    /// Starts the PLY file at `path` (a temporary file until [`PendingFile::commit`]) for
    /// points with the id channels `ids`.
    pub fn create(path: impl AsRef<Path>, ids: &[String]) -> Result<PlyWriter> {
        let ids = property_names(ids);
        let mut out = output_file::create(path)?;
        let room = header(0, &ids, COUNT_DIGITS - 1);
        out.write_all(room.as_bytes())?;
        Ok(PlyWriter {
            out,
            ids,
            count: 0,
            header_len: room.len(),
        })
    }

    /// Appends `points` (with the id channels the writer was made for, in that order).
    pub fn write(&mut self, points: &Points) -> Result<()> {
        let n = points.positions.len();
        let size = 7 * 4 + 3 + 4 * self.ids.len();
        let mut bytes = crate::alloc::with_capacity(n * size)?;
        for i in 0..n {
            for v in points.positions[i].iter().chain(&points.colours[i]) {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
            bytes.extend_from_slice(&points.alphas[i].to_le_bytes());
            bytes.extend(points.colours[i].map(srgb8));
            for (_, ids) in points.ids.iter().take(self.ids.len()) {
                bytes.extend_from_slice(&ids[i].to_le_bytes());
            }
        }
        self.out.write_all(&bytes)?;
        self.count += n as u64;
        Ok(())
    }

    /// Writes the header with the number of points, and completes the file.
    pub fn finish(mut self) -> Result<PendingFile> {
        let digits = self.count.to_string().len();
        let h = header(self.count, &self.ids, COUNT_DIGITS - digits);
        debug_assert_eq!(h.len(), self.header_len);
        self.out.write_at(0, h.as_bytes())?;
        self.out.finish()
    }
}

/// Writes `points` to `path` as a PLY file, whole (through a temporary file and a rename).
pub fn write_ply(path: impl AsRef<Path>, points: &Points) -> Result<()> {
    let names: Vec<String> = points.ids.iter().map(|(n, _)| n.clone()).collect();
    let mut w = PlyWriter::create(path, &names)?;
    w.write(points)?;
    w.finish()?.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_keeps_its_length_and_the_body_its_layout() {
        let ids = property_names(&["id".into(), "red".into(), "object id".into()]);
        assert_eq!(ids, ["id", "id_red", "object_id"]);
        let long = header(u64::MAX, &ids, 0);
        for n in [0u64, 7, 12_345, u64::MAX] {
            let digits = n.to_string().len();
            assert_eq!(header(n, &ids, COUNT_DIGITS - digits).len(), long.len());
        }
        let points = Points {
            positions: vec![[1.0, 2.0, 3.0], [-1.0, 0.5, 8.0]],
            colours: vec![[0.5, 1.5, -0.25], [0.0, 1.0, f32::NAN]],
            alphas: vec![0.25, 1.0],
            ids: vec![("id".into(), vec![7, 9])],
        };
        let dir = std::env::temp_dir().join(format!("deepcut-ply-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.ply");
        write_ply(&path, &points).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let end = b"end_header\n";
        let at = bytes.windows(end.len()).position(|w| w == end).unwrap() + end.len();
        let text = String::from_utf8(bytes[..at].to_vec()).unwrap();
        assert!(text.contains("\nelement vertex 2\n"), "{text}");
        assert!(text.contains("property uint id\n"));
        let body = &bytes[at..];
        assert_eq!(body.len(), 2 * (28 + 3 + 4));
        let f = |k: usize| f32::from_le_bytes(body[k * 4..k * 4 + 4].try_into().unwrap());
        assert_eq!([f(0), f(1), f(2), f(3), f(6)], [1.0, 2.0, 3.0, 0.5, 0.25]);
        // 0.5 linear is sRGB 188; 1.5 clamps to 255, -0.25 to 0.
        assert_eq!(&body[28..31], &[188, 255, 0]);
        assert_eq!(u32::from_le_bytes(body[31..35].try_into().unwrap()), 7);
        assert_eq!(&body[35 + 28..35 + 31], &[0, 255, 0]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
