//! Which part of every input each output part is made from, and the inputs opened for it.
//!
//! [`FileOptions::part`](super::FileOptions::part) names one part of every input. Without it,
//! when the first input has several deep parts (a stereo render), every one of them is
//! processed, each with the part of the same name of every other input (or that input's only
//! deep part), and the outputs have the same parts, under the same names.

use crate::error::{Error, Result};
use crate::exr::{read_part_headers, DeepReader, PartHeader, PartSelector, Storage};
use crate::validate::Report;
use std::path::{Path, PathBuf};

/// A path and the name messages give it.
#[derive(Clone, Debug)]
pub(crate) struct Named {
    pub path: PathBuf,
    pub name: String,
}

impl Named {
    pub fn new(path: &Path) -> Named {
        Named {
            path: path.to_path_buf(),
            name: path.display().to_string(),
        }
    }
}

/// The paths of `paths`, named.
pub(crate) fn named<P: AsRef<Path>>(paths: &[P]) -> Vec<Named> {
    paths.iter().map(|p| Named::new(p.as_ref())).collect()
}

/// Prefixes an error with the file it concerns (unless its message names it already).
pub(crate) fn in_file(name: &str) -> impl Fn(Error) -> Error + '_ {
    move |e| match e.message().starts_with(&format!("{name}: ")) {
        true => e,
        false => Error::new(e.kind(), format!("{name}: {}", e.message())),
    }
}

/// One opened input part, with what was read of it so far.
pub(crate) struct Source {
    pub reader: DeepReader,
    pub name: String,
    pub report: Report,
    pub samples: usize,
}

impl Source {
    pub fn header(&self) -> &PartHeader {
        self.reader.header()
    }
}

/// The part of every input for each part to process (see the module docs).
pub(crate) fn part_plan(inputs: &[Named], part: &PartSelector) -> Result<Vec<Vec<PartSelector>>> {
    let single = || vec![vec![part.clone(); inputs.len()]];
    if *part != PartSelector::FirstDeep {
        return Ok(single());
    }
    let headers = |i: &Named| read_part_headers(&i.path).map_err(in_file(&i.name));
    let first = headers(&inputs[0])?;
    let deep: Vec<&PartHeader> = first
        .iter()
        .filter(|h| h.storage != Storage::Flat)
        .collect();
    if deep.len() < 2 {
        return Ok(single());
    }
    let others = inputs[1..]
        .iter()
        .map(headers)
        .collect::<Result<Vec<_>>>()?;
    let mut plan = Vec::with_capacity(deep.len());
    for h in deep {
        let name = h.name.clone().unwrap_or_default(); // multipart parts are named
        let mut row = vec![PartSelector::Name(name.clone())];
        for (input, parts) in inputs[1..].iter().zip(&others) {
            let deep_parts = parts.iter().filter(|p| p.storage != Storage::Flat).count();
            let has = parts
                .iter()
                .any(|p| p.name.as_deref() == Some(name.as_str()));
            row.push(if has {
                PartSelector::Name(name.clone())
            } else if deep_parts == 1 {
                PartSelector::FirstDeep
            } else {
                return Err(Error::invalid_argument(format!(
                    "{} has no part named {name:?} (the parts of {} are processed one by one; \
                     choose one with --part)",
                    input.name, inputs[0].name
                )));
            });
        }
        plan.push(row);
    }
    Ok(plan)
}

/// Opens the parts `selectors` of `inputs` (headers and offset tables, and a small file's
/// bytes whole), the inputs side by side on `threads`; an error is the first input's that
/// fails, in input order.
pub(crate) fn open(
    inputs: &[Named],
    selectors: &[PartSelector],
    threads: usize,
) -> Result<Vec<Source>> {
    let items: Vec<_> = inputs.iter().zip(selectors).collect();
    // Each file is read whole. Under a memory cap without room for the pool's threads (their
    // malloc arenas and stacks) beside those bytes, the files are opened on the calling
    // thread: an allocation failing in a worker would abort the process, where the calling
    // thread's fail as errors and the block planner then says what fits.
    let bytes: u64 = inputs
        .iter()
        .filter_map(|i| std::fs::metadata(&i.path).ok())
        .map(|m| m.len())
        .sum();
    let room = crate::alloc::memory_available_to(crate::parallel::workers(threads));
    let threads = if room.is_some_and(|r| r < bytes) {
        1
    } else {
        threads
    };
    crate::parallel::try_map(
        threads,
        items,
        || (),
        |_, (input, selector)| {
            let reader = DeepReader::open(&input.path, selector).map_err(in_file(&input.name))?;
            Ok(Source {
                reader,
                name: input.name.clone(),
                report: Report::default(),
                samples: 0,
            })
        },
    )
}

/// The header of the part of `input` that `selector` names (the first deep one by default).
pub(crate) fn part_header(input: &Named, selector: &PartSelector) -> Result<PartHeader> {
    let headers = read_part_headers(&input.path).map_err(in_file(&input.name))?;
    let found = match selector {
        PartSelector::FirstDeep => headers.iter().find(|h| h.storage != Storage::Flat),
        PartSelector::Index(i) => headers.get(*i),
        PartSelector::Name(n) => headers.iter().find(|h| h.name.as_deref() == Some(n)),
    };
    found
        .cloned()
        .ok_or_else(|| Error::invalid_argument(format!("{}: no such deep part", input.name)))
}

#[cfg(test)]
mod tests {
    use super::{named, open};
    use crate::exr::{write_deep, PartSelector, WriteOptions};
    use crate::test_images::{varied, Channels};
    use crate::window::Window;

    #[test]
    fn inputs_opened_side_by_side_keep_their_order_and_the_first_error() {
        let dir = std::env::temp_dir().join(format!("deepcut-parts-open-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files: Vec<_> = (0..4)
            .map(|k| {
                let p = dir.join(format!("in{k}.exr"));
                let window = Window::new(k, 0, 8 + 2 * k, 5);
                let image = varied(k as u64, window, Channels::RGBA, false);
                write_deep(&p, &image, &WriteOptions::default()).unwrap();
                p
            })
            .collect();
        let inputs = named(&files);
        let selectors = vec![PartSelector::default(); inputs.len()];
        for threads in [1, 2, 3] {
            let sources = open(&inputs, &selectors, threads).unwrap();
            let windows: Vec<_> = sources.iter().map(|s| s.header().data_window).collect();
            let want: Vec<_> = (0..4).map(|k| Window::new(k, 0, 8 + 2 * k, 5)).collect();
            assert_eq!(windows, want, "{threads} threads");
            // Two inputs missing: the error is the first one's, whatever the threads.
            let mut missing = files.clone();
            missing[1] = dir.join("none1.exr");
            missing[3] = dir.join("none3.exr");
            let err = open(&named(&missing), &selectors, threads).err().unwrap();
            assert!(
                err.to_string().contains("none1.exr"),
                "{threads} threads: {err}"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
