//! OpenEXR's ID manifest (attribute `idManifest`, type `idmanifest`, OpenEXR 3.0 on): which
//! objects the ids of some channels stand for, read from the bytes a header carries.
//!
//! The attribute (OpenEXR `ImfIDManifestAttribute.cpp`): a little-endian u64 byte count of
//! the serialized manifest, then its zlib stream. The manifest (`ImfIDManifest.cpp`,
//! `IDManifest::init`), integers little-endian, "varint" 7 bits a byte, low bits first, the
//! top bit set while more follow:
//! - u32 version, 0;
//! - the string table: i32 count, a varint length per string, then the strings; each string
//!   after the first starts with how many bytes it shares with the one before (1 byte, 2
//!   big-endian bytes when that one is longer than 255);
//! - the index map: i32 count of inclusive i32 ranges `first..=last` of table indices, which
//!   listed in order (an index only the first time) give table index `k` the `k`-th place;
//! - i32 count of channel groups, each: its channels and its components (string lists as
//!   above, without the prefix compression), a lifetime byte, the hash and encoding schemes
//!   (u32 length and bytes), a storage byte (0: u64 ids, 1: u32 ids, else varints), i32
//!   entries, each an id (added to the one before) and a varint string index per component.

use super::bytes::format_error;
use crate::error::Result;

/// The attribute's name.
pub const ID_MANIFEST_ATTRIBUTE: &str = "idManifest";
/// The attribute's type name.
pub const ID_MANIFEST_TYPE: &str = "idmanifest";

/// The most a zlib stream inflates to: 1032 bytes per byte (deflate's limit, 258-byte
/// matches in under two bits each, rounded up as OpenEXR bounds it), so a declared size
/// above that is refused before anything is allocated.
const MAX_EXPANSION: u64 = 1032;

/// A decoded ID manifest: its channel groups, in file order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct IdManifest {
    /// One group per set of id channels.
    pub groups: Vec<IdGroup>,
}

/// The ids of one group of channels and the names of their objects.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct IdGroup {
    /// The channels holding these ids (one for the `id` encoding, two for `id2`).
    pub channels: Vec<String>,
    /// What each entry's names are (such as `model`, `material`).
    pub components: Vec<String>,
    /// 0 frame, 1 shot, 2 stable: how long an id keeps its meaning.
    pub lifetime: u8,
    /// How ids were made from names (`MurmurHash3_32`, `MurmurHash3_64`, `unknown`, ...);
    /// ids are kept as stored, never recomputed.
    pub hash_scheme: String,
    /// `id` (one 32-bit channel), `id2` (64 bits over two channels), ...
    pub encoding_scheme: String,
    /// Each id with one name per component.
    pub entries: Vec<IdEntry>,
}

/// One object of a group: its id and one name per component.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct IdEntry {
    /// The object's id as stored, the value its group's channels hold for it.
    pub id: u64,
    /// One name per component of the group, in the group's order.
    pub names: Vec<String>,
}

impl IdEntry {
    /// The entry as one text, its names joined by `,` (the `objectID` convention's spelling).
    pub fn text(&self) -> String {
        self.names.join(",")
    }
}

impl IdManifest {
    /// Decodes the value of an `idmanifest` attribute (see the module docs); a truncated or
    /// corrupt value, or one that declares more bytes than its stream can hold, is an error.
    pub fn from_attribute(value: &[u8]) -> Result<IdManifest> {
        let bad = |m: &str| format_error(format!("idManifest attribute: {m}"));
        let (size, stream) = match value.split_first_chunk::<8>() {
            Some((size, rest)) => (u64::from_le_bytes(*size), rest),
            None => return Err(bad("shorter than its 8-byte size")),
        };
        if size == 0 || size > (stream.len() as u64).saturating_mul(MAX_EXPANSION) {
            return Err(bad(&format!(
                "declares {size} bytes from a {}-byte zlib stream",
                stream.len()
            )));
        }
        let size = usize::try_from(size).map_err(|_| bad("too large"))?;
        let mut raw = crate::alloc::filled(size, 0u8)?;
        super::zlib::inflate(stream, &mut raw, "the idManifest attribute")?;
        Self::from_serialized(&raw)
    }

    /// Decodes the serialized (inflated) manifest.
    pub fn from_serialized(raw: &[u8]) -> Result<IdManifest> {
        let mut r = Reader { bytes: raw, at: 0 };
        if r.u32()? != 0 {
            return Err(r.bad("unknown version"));
        }
        let mut table = r.strings()?;
        for i in 1..table.len() {
            let long = table[i - 1].len() > 255;
            let (common, skip) = match (&table[i][..], long) {
                ([a, b, ..], true) => (usize::from(*a) << 8 | usize::from(*b), 2),
                ([a, ..], false) => (usize::from(*a), 1),
                _ => return Err(r.bad("a string shorter than its shared-prefix length")),
            };
            if common > table[i - 1].len() {
                return Err(r.bad("a shared prefix longer than the string before"));
            }
            let mut s = table[i - 1][..common].to_vec();
            s.extend_from_slice(&table[i][skip..]);
            table[i] = s;
        }
        let ranges = r.count(8)?;
        let mut place = vec![0usize; table.len()];
        let mut seen = vec![false; table.len()];
        let mut next = 0;
        for _ in 0..ranges {
            let (first, last) = (r.i32()?, r.i32()?);
            let fits = |v: i32| usize::try_from(v).ok().filter(|&v| v < table.len());
            let (Some(first), Some(last)) = (fits(first), fits(last)) else {
                return Err(r.bad("an index range outside the string table"));
            };
            if first > last {
                return Err(r.bad("an index range that ends before it starts"));
            }
            for (k, seen) in seen.iter_mut().enumerate().take(last + 1).skip(first) {
                if !std::mem::replace(seen, true) {
                    place[next] = k;
                    next += 1;
                }
            }
        }
        let text = |k: usize| String::from_utf8_lossy(&table[place[k]]).into_owned();
        let mut groups = Vec::new();
        for _ in 0..r.count(10)? {
            let channels = r.strings()?.into_iter().map(lossy).collect();
            let components: Vec<String> = r.strings()?.into_iter().map(lossy).collect();
            let lifetime = r.u8()?;
            let hash_scheme = lossy(r.pascal()?);
            let encoding_scheme = lossy(r.pascal()?);
            let storage = r.u8()?;
            let n = r.count(1)?;
            let mut entries = Vec::with_capacity(n);
            let mut id = 0u64;
            for _ in 0..n {
                let delta = match storage {
                    0 => u64::from_le_bytes(r.take(8)?.try_into().expect("8 bytes")),
                    1 => u64::from(r.u32()?),
                    _ => r.varint()?,
                };
                if delta == 0 && !entries.is_empty() {
                    // Each id is stored as its step from the one before: 0 repeats it.
                    return Err(r.bad("two entries with one id"));
                }
                id = id.wrapping_add(delta);
                let mut names = Vec::with_capacity(components.len());
                for _ in 0..components.len() {
                    let k = usize::try_from(r.varint()?)
                        .ok()
                        .filter(|&k| k < table.len())
                        .ok_or_else(|| r.bad("a string index outside the string table"))?;
                    names.push(text(k));
                }
                entries.push(IdEntry { id, names });
            }
            groups.push(IdGroup {
                channels,
                components,
                lifetime,
                hash_scheme,
                encoding_scheme,
                entries,
            });
        }
        Ok(IdManifest { groups })
    }

    /// The entries whose text ([`IdEntry::text`]) or one of whose names matches `pattern`
    /// (`*` matches any run of characters), over the groups that list `channel`: each with
    /// its text and its id.
    pub fn ids(&self, channel: &str, pattern: &str) -> Vec<(String, u64)> {
        self.matching(Some(channel), pattern)
            .map(|e| (e.text(), e.id))
            .collect()
    }

    /// The entries matching `pattern` as [`IdManifest::ids`] finds them, over the groups that
    /// list `channel` (`None`: every group).
    pub fn matching<'a>(
        &'a self,
        channel: Option<&'a str>,
        pattern: &'a str,
    ) -> impl Iterator<Item = &'a IdEntry> + 'a {
        let glob = crate::glob::glob;
        self.groups
            .iter()
            .filter(move |g| channel.is_none_or(|c| g.channels.iter().any(|x| x == c)))
            .flat_map(|g| &g.entries)
            .filter(move |e| glob(pattern, &e.text()) || e.names.iter().any(|n| glob(pattern, n)))
    }
}

fn lossy(bytes: Vec<u8>) -> String {
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Reads the serialized manifest, every read checked against what is left.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn bad(&self, what: &str) -> crate::Error {
        format_error(format!("idManifest attribute: {what} at byte {}", self.at))
    }

    fn take(&mut self, n: usize) -> Result<&[u8]> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let Some(end) = end else {
            return Err(self.bad(&format!("truncated (needs {n} more bytes)")));
        };
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u8(&mut self) -> Result<u8> {
        Ok(self.take(1)?[0])
    }

    fn u32(&mut self) -> Result<u32> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }

    fn i32(&mut self) -> Result<i32> {
        Ok(self.u32()? as i32)
    }

    /// A non-negative i32 count of items of at least `each` bytes, refused when what is left
    /// cannot hold them (so no count allocates more than the attribute's size).
    fn count(&mut self, each: usize) -> Result<usize> {
        let n = self.i32()?;
        let left = self.bytes.len() - self.at;
        match usize::try_from(n) {
            Ok(n) if n.saturating_mul(each) <= left => Ok(n),
            _ => Err(self.bad(&format!("a count of {n} that {left} bytes cannot hold"))),
        }
    }

    fn varint(&mut self) -> Result<u64> {
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.u8()?;
            value |= u64::from(b & 127) << shift;
            if b & 128 == 0 {
                return Ok(value);
            }
        }
        Err(self.bad("a variable-length integer of more than 64 bits"))
    }

    fn pascal(&mut self) -> Result<Vec<u8>> {
        let n = self.u32()? as usize;
        Ok(self.take(n)?.to_vec())
    }

    /// A string list: i32 count, a varint length each, then the strings.
    fn strings(&mut self) -> Result<Vec<Vec<u8>>> {
        let n = self.count(1)?;
        let mut lengths = Vec::with_capacity(n);
        for _ in 0..n {
            lengths.push(self.varint()?);
        }
        lengths
            .into_iter()
            .map(|len| {
                let len = usize::try_from(len).map_err(|_| self.bad("a string too long"))?;
                Ok(self.take(len)?.to_vec())
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An encoder written from the format's description (module docs), independent of the
    /// reader: no prefix sharing beyond what `shared` says, one index range, varint ids.
    fn varint(mut v: u64, out: &mut Vec<u8>) {
        loop {
            let b = (v & 127) as u8;
            v >>= 7;
            out.push(if v > 0 { b | 128 } else { b });
            if v == 0 {
                return;
            }
        }
    }

    fn list(strings: &[&[u8]], out: &mut Vec<u8>) {
        out.extend((strings.len() as i32).to_le_bytes());
        for s in strings {
            varint(s.len() as u64, out);
        }
        for s in strings {
            out.extend_from_slice(s);
        }
    }

    /// Table "chair" then "chairs" stored as (5 shared, "s"), then "wood" (0 shared); one group
    /// of channel `id`, components `model`, `material`, storage `storage`, ids 10 and 300.
    fn serialized(storage: u8) -> Vec<u8> {
        let mut v = 0u32.to_le_bytes().to_vec();
        list(&[b"chair", b"\x05s", b"\x00wood"], &mut v);
        v.extend(1i32.to_le_bytes());
        v.extend(0i32.to_le_bytes());
        v.extend(2i32.to_le_bytes());
        v.extend(1i32.to_le_bytes());
        list(&[b"id"], &mut v);
        list(&[b"model", b"material"], &mut v);
        v.push(2);
        for s in ["MurmurHash3_32", "id"] {
            v.extend((s.len() as u32).to_le_bytes());
            v.extend(s.as_bytes());
        }
        v.push(storage);
        v.extend(2i32.to_le_bytes());
        for (delta, names) in [(10u64, [0u64, 2]), (290, [1, 2])] {
            match storage {
                0 => v.extend(delta.to_le_bytes()),
                1 => v.extend((delta as u32).to_le_bytes()),
                _ => varint(delta, &mut v),
            }
            for k in names {
                varint(k, &mut v);
            }
        }
        v
    }

    fn attribute(raw: &[u8]) -> Vec<u8> {
        let mut z = Vec::new();
        super::super::zlib::deflate(raw, &mut z);
        let mut v = (raw.len() as u64).to_le_bytes().to_vec();
        v.extend(z);
        v
    }

    #[test]
    fn a_manifest_written_from_the_format_reads_back() {
        for storage in [0, 1, 2] {
            let m = IdManifest::from_attribute(&attribute(&serialized(storage))).unwrap();
            assert_eq!(m.groups.len(), 1);
            let g = &m.groups[0];
            assert_eq!(g.channels, ["id"]);
            assert_eq!(g.components, ["model", "material"]);
            assert_eq!((g.lifetime, &g.hash_scheme[..]), (2, "MurmurHash3_32"));
            assert_eq!(g.encoding_scheme, "id");
            let entries: Vec<(u64, String)> = g.entries.iter().map(|e| (e.id, e.text())).collect();
            assert_eq!(
                entries,
                [
                    (10, "chair,wood".to_string()),
                    (300, "chairs,wood".to_string())
                ]
            );
            assert_eq!(m.ids("id", "chair*").len(), 2);
            assert_eq!(m.ids("id", "chairs"), [("chairs,wood".to_string(), 300)]);
            assert_eq!(m.ids("id", "*,wood").len(), 2);
            assert!(m.ids("other", "*").is_empty(), "ids of another channel");
        }
    }

    #[test]
    fn bad_manifests_are_one_error_each() {
        let raw = serialized(2);
        let good = attribute(&raw);
        let err = |v: &[u8]| IdManifest::from_attribute(v).unwrap_err().to_string();
        assert!(err(&good[..5]).contains("8-byte size"));
        // A size the stream cannot hold is refused before any allocation.
        let mut absurd = good.clone();
        absurd[..8].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(err(&absurd).contains("declares"), "{}", err(&absurd));
        let mut zero = good.clone();
        zero[..8].copy_from_slice(&0u64.to_le_bytes());
        assert!(err(&zero).contains("declares"));
        let mut corrupt = good.clone();
        let at = corrupt.len() - 3;
        corrupt[at] ^= 0x55;
        assert!(err(&corrupt).contains("zlib"), "{}", err(&corrupt));
        assert!(err(&good[..good.len() - 4]).contains("zlib"));
        // Every truncation of the serialized manifest is an error, not a panic.
        for n in 0..raw.len() {
            assert!(IdManifest::from_serialized(&raw[..n]).is_err(), "{n} bytes");
        }
        // Counts beyond what is left, an index outside the table, a shared prefix too long.
        let mut huge = raw.clone();
        huge[4..8].copy_from_slice(&i32::MAX.to_le_bytes());
        assert!(IdManifest::from_serialized(&huge)
            .unwrap_err()
            .to_string()
            .contains("count"));
        let mut index = raw.clone();
        let last = index.len() - 1;
        index[last] = 9;
        assert!(IdManifest::from_serialized(&index)
            .unwrap_err()
            .to_string()
            .contains("string index"));
        let mut prefix = raw.clone();
        let at = prefix.windows(2).position(|w| w == b"\x05s").unwrap();
        prefix[at] = 6;
        assert!(IdManifest::from_serialized(&prefix)
            .unwrap_err()
            .to_string()
            .contains("prefix"));
        let mut version = raw;
        version[0] = 1;
        assert!(IdManifest::from_serialized(&version).is_err());
    }
}
