//! What a file holds, for `info` and for scripts: every part's header and, for the deep parts
//! read, sample statistics computed from the data.

use super::parts::{in_file, Named};
use super::stats::{compute, SampleStats};
use crate::error::Result;
use crate::exr::{
    is_flat_file, read_bytes, read_deep_file_bytes, read_deep_part_bytes, read_flat_headers,
    read_headers, DeepPart, FlatHeader, PartHeader, PartSelector, Storage,
};
use std::path::Path;

/// One part of a file: its header and, for a deep part that was read, its statistics.
#[derive(Clone, Debug, PartialEq)]
pub struct PartDescription {
    /// The part's index in the file.
    pub index: usize,
    /// Its header.
    pub header: PartHeader,
    /// Statistics of its samples (`None` for flat parts, and deep parts not read).
    pub stats: Option<SampleStats>,
    /// Why the samples of this deep part could not be read (a truncated or damaged file),
    /// when they could not: the header is described all the same.
    pub unreadable: Option<String>,
}

/// What a file holds.
#[derive(Clone, Debug, PartialEq)]
pub enum FileDescription {
    /// A file with deep parts: how many parts in all, and the parts described.
    Deep {
        /// Parts in the file.
        parts: usize,
        /// The parts asked for (every part when the selector is the default).
        described: Vec<PartDescription>,
    },
    /// A flat file (deepcut reads its pixels with [`read_flat`](crate::exr::read_flat)).
    Flat(Vec<FlatHeader>),
}

/// Describes the file at `path`: with [`PartSelector::FirstDeep`] every part (every deep one
/// decoded for its statistics), else the one part selected; decoding on `threads` workers.
/// A file whose headers read but whose samples do not (a truncated file) is described from
/// its headers, each deep part saying why in [`PartDescription::unreadable`].
pub fn describe(
    path: impl AsRef<Path>,
    part: &PartSelector,
    threads: usize,
) -> Result<FileDescription> {
    let input = Named::new(path.as_ref());
    let bytes = read_bytes(&input.path)?;
    if is_flat_file(&bytes) {
        let headers = read_flat_headers(&bytes).map_err(in_file(&input.name))?;
        return Ok(FileDescription::Flat(headers));
    }
    let headers = read_headers(&bytes).map_err(in_file(&input.name))?;
    let decoded: Result<Vec<DeepPart>> = match part {
        PartSelector::FirstDeep => read_deep_file_bytes(&bytes, threads).map(|f| f.parts),
        sel => read_deep_part_bytes(&bytes, sel, threads).map(|p| vec![p]),
    };
    let (decoded, unreadable) = match decoded {
        Ok(d) => (d, None),
        Err(e) => (Vec::new(), Some(e)),
    };
    let mut described = Vec::new();
    for (index, header) in headers.iter().enumerate() {
        let found = decoded.iter().find(|p| p.index() == index);
        let selected = match part {
            PartSelector::FirstDeep => true,
            PartSelector::Index(i) => *i == index,
            PartSelector::Name(n) => header.name.as_deref() == Some(n.as_str()),
        };
        let failed = unreadable
            .as_ref()
            .filter(|_| selected && header.storage != Storage::Flat);
        let every = matches!(part, PartSelector::FirstDeep);
        if every || found.is_some() || (selected && unreadable.is_some()) {
            described.push(PartDescription {
                index,
                header: header.clone(),
                stats: found.map(part_stats),
                unreadable: failed.map(|e| e.message().to_string()),
            });
        }
    }
    if let (Some(e), true) = (&unreadable, described.is_empty()) {
        return Err(in_file(&input.name)(e.clone()));
    }
    Ok(FileDescription::Deep {
        parts: headers.len(),
        described,
    })
}

/// The statistics of a decoded part.
fn part_stats(part: &DeepPart) -> SampleStats {
    let float = |n: &str| {
        part.channels()
            .iter()
            .find(|c| c.name == n)
            .and_then(|c| c.data.as_float())
    };
    compute(part.offsets(), float("Z"), float("ZBack"))
}
