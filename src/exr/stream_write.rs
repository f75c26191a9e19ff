//! Writing deep (scanline or tiled) and flat scanline files a block of rows at a time, top to
//! bottom, one part or several: the headers and placeholder offset tables first, then each
//! block's chunks as they come (encoded in parallel, as the whole-image writers encode them),
//! the tables filled in at the end. A single part's bytes are those of
//! [`super::write_deep_to_vec`] and [`super::write_flat_to_vec_with`] for the whole image. The
//! file is a temporary one until [`PendingFile::commit`].

use super::bytes::{put_i32, put_u64};
use super::flat::{Compose, FlatLayout, FlatWriteOptions};
use super::header::{
    write_multipart_header, write_single_part_header_at, ChannelInfo, DeepImageState, PartHeader,
    Storage,
};
use super::write::{base_header, encode_chunks, sorted_channels, WriteOptions};
use crate::channel::{Channel, ChannelData};
use crate::error::{Error, Result};
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::output_file::{self, PendingFile, StagedFile};
use crate::window::Window;
use std::path::Path;

/// The file being written: where its chunks end, and each part's table and chunk offsets.
#[derive(Debug)]
struct Progress {
    out: StagedFile,
    at: u64,
    /// Per part: where its offset table lies, and the offsets of its chunks so far.
    tables: Vec<(u64, Vec<u64>)>,
    /// Chunks carry their part's number (multipart files).
    numbered: bool,
}

impl Progress {
    fn start(path: &Path, head: &[u8], chunks: &[usize], numbered: bool) -> Result<Progress> {
        let mut out = output_file::create(path)?;
        out.write_all(head)?;
        let mut at = head.len() as u64;
        let mut tables = Vec::with_capacity(chunks.len());
        for &n in chunks {
            out.write_all(&crate::alloc::filled(n * 8, 0u8)?)?;
            tables.push((at, Vec::with_capacity(n)));
            at += n as u64 * 8;
        }
        Ok(Progress {
            out,
            at,
            tables,
            numbered,
        })
    }

    fn append(&mut self, part: usize, chunks: &[Vec<u8>]) -> Result<()> {
        let mut number = Vec::new();
        if self.numbered {
            put_i32(&mut number, part as i32);
        }
        let pieces: Vec<&[u8]> = chunks.iter().flat_map(|c| [&number[..], &c[..]]).collect();
        // The block's chunks in one write.
        self.out.write_all_pieces(&pieces)?;
        for c in chunks {
            self.tables[part].1.push(self.at);
            self.at += (number.len() + c.len()) as u64;
        }
        Ok(())
    }

    fn finish(mut self) -> Result<PendingFile> {
        for (at, offsets) in &self.tables {
            let mut table = Vec::with_capacity(offsets.len() * 8);
            for &o in offsets {
                put_u64(&mut table, o);
            }
            self.out.write_at(*at, &table)?;
        }
        self.out.finish()
    }
}

/// One part of a deep file written by [`DeepWriter::create_multipart`]: its data window,
/// channels (any order) and options (`options.carried.name` names it; it must be given).
#[derive(Clone, Debug)]
pub struct DeepPartSpec {
    /// The part's data window; not empty.
    pub window: Window,
    /// The channels, in any order, names unique; the rows written must have these names and
    /// types.
    pub channels: Vec<ChannelInfo>,
    /// How to write the part.
    pub options: WriteOptions,
}

/// A deep file (one part or several; scanlines, or tiles when the options say so) written by
/// blocks of rows ([`DeepWriter::write_rows`], [`DeepWriter::write_part_rows`]); rows that do
/// not fill a row of tiles wait for the next call.
#[derive(Debug)]
pub struct DeepWriter {
    progress: Progress,
    parts: Vec<DeepRows>,
    threads: usize,
}

/// One part's header and how far its rows have come.
#[derive(Debug)]
struct DeepRows {
    header: PartHeader,
    /// Where the `deepImageState` value lies, when the header has one.
    state_at: Option<u64>,
    /// Rows received so far.
    next_row: usize,
    /// Rows received but not yet written (fewer than a row of tiles).
    pending: Option<Rows>,
}

/// Rows held back: their offsets (from 0) and their channels, in the file's order.
#[derive(Debug)]
struct Rows {
    offsets: Vec<usize>,
    channels: Vec<Channel>,
}

impl Rows {
    fn empty(like: &[&Channel]) -> Rows {
        Rows {
            offsets: vec![0],
            channels: like.iter().map(|c| c.empty_like()).collect(),
        }
    }

    /// More rows after these (same channels, in file order).
    fn append(&mut self, offsets: &[usize], channels: &[&Channel]) {
        let base = *self.offsets.last().unwrap_or(&0);
        self.offsets.extend(offsets[1..].iter().map(|o| o + base));
        for (mine, theirs) in self.channels.iter_mut().zip(channels) {
            match (&mut mine.data, &theirs.data) {
                (ChannelData::Float(a), ChannelData::Float(b)) => a.extend_from_slice(b),
                (ChannelData::Uint(a), ChannelData::Uint(b)) => a.extend_from_slice(b),
                _ => unreachable!("channels checked against the file's"),
            }
        }
    }

    /// Pixels from `pixel` on, as rows of their own.
    fn tail(&self, pixel: usize) -> Rows {
        let s0 = self.offsets[pixel];
        Rows {
            offsets: self.offsets[pixel..].iter().map(|o| o - s0).collect(),
            channels: self
                .channels
                .iter()
                .map(|c| Channel {
                    name: c.name.clone(),
                    sample_type: c.sample_type,
                    data: match &c.data {
                        ChannelData::Float(v) => ChannelData::Float(v[s0..].to_vec()),
                        ChannelData::Uint(v) => ChannelData::Uint(v[s0..].to_vec()),
                    },
                })
                .collect(),
        }
    }
}

/// The header of a deep part of `window` with `channels`, as `options` say.
fn deep_header(
    window: Window,
    channels: &[ChannelInfo],
    options: &WriteOptions,
) -> Result<PartHeader> {
    if window.is_empty() {
        return Err(Error::invalid_argument(
            "OpenEXR cannot store an empty data window",
        ));
    }
    let mut header = base_header(window, options)?;
    let mut sorted = channels.to_vec();
    sorted.sort_by(|a, b| a.name.as_bytes().cmp(b.name.as_bytes()));
    if let Some(p) = sorted.windows(2).find(|p| p[0].name == p[1].name) {
        return Err(Error::invalid_argument(format!(
            "channel {} appears twice",
            p[0].name
        )));
    }
    header.channels = sorted;
    Ok(header)
}

impl DeepWriter {
    /// Starts the single-part file at `path` for `window` with `channels` (any order), as
    /// [`super::write_deep`] would write an image of them with `options`. A state in
    /// `options.deep_image_state` may be changed until [`DeepWriter::finish`].
    pub fn create(
        path: impl AsRef<Path>,
        window: Window,
        channels: &[ChannelInfo],
        options: &WriteOptions,
    ) -> Result<DeepWriter> {
        let header = deep_header(window, channels, options)?;
        let (head, state_at) = write_single_part_header_at(&header)?;
        let state_at = state_at.map(|p| p as u64);
        Ok(DeepWriter {
            progress: Progress::start(path.as_ref(), &head, &[header.chunk_count], false)?,
            parts: vec![DeepRows {
                header,
                state_at,
                next_row: 0,
                pending: None,
            }],
            threads: options.threads,
        })
    }

    /// Starts a multipart file at `path` with `parts`, in that order (each named); their rows
    /// may come in any order of parts, each part's top to bottom.
    pub fn create_multipart(path: impl AsRef<Path>, parts: &[DeepPartSpec]) -> Result<DeepWriter> {
        let headers = parts
            .iter()
            .map(|p| deep_header(p.window, &p.channels, &p.options))
            .collect::<Result<Vec<_>>>()?;
        let (head, states) = write_multipart_header(&headers, &[])?;
        let chunks: Vec<usize> = headers.iter().map(|h| h.chunk_count).collect();
        Ok(DeepWriter {
            progress: Progress::start(path.as_ref(), &head, &chunks, true)?,
            parts: headers
                .into_iter()
                .zip(states)
                .map(|(header, s)| DeepRows {
                    header,
                    state_at: s.map(|p| p as u64),
                    next_row: 0,
                    pending: None,
                })
                .collect(),
            threads: parts.first().map_or(0, |p| p.options.threads),
        })
    }

    /// The rows of the (first) part still to be given.
    pub fn rows_left(&self) -> usize {
        self.parts[0].rows_left()
    }

    /// Takes the next rows of the (first) part: `image` covers the part's columns and the
    /// rows after those given so far, with the part's channels.
    pub fn write_rows(&mut self, image: &DeepImage) -> Result<()> {
        self.write_part_rows(0, image)
    }

    /// Takes the next rows of part `part` (see [`DeepWriter::write_rows`]).
    pub fn write_part_rows(&mut self, part: usize, image: &DeepImage) -> Result<()> {
        let rows = self.parts.get_mut(part).ok_or_else(|| {
            Error::invalid_argument(format!("part {part} of a file of fewer parts"))
        })?;
        let chunks = rows.take(image, self.threads)?;
        self.progress.append(part, &chunks)
    }

    /// Records `state` in the (first) part's `deepImageState` (which it must have been
    /// started with).
    pub fn set_deep_image_state(&mut self, state: DeepImageState) -> Result<()> {
        self.set_part_state(0, state)
    }

    /// Records `state` in part `part`'s `deepImageState`.
    pub fn set_part_state(&mut self, part: usize, state: DeepImageState) -> Result<()> {
        let rows = self.parts.get_mut(part).ok_or_else(|| {
            Error::invalid_argument(format!("part {part} of a file of fewer parts"))
        })?;
        let at = rows.state_at.ok_or_else(|| {
            Error::invalid_argument("the part was started without a deepImageState")
        })?;
        rows.header.deep_image_state = Some(state);
        self.progress.out.write_at(at, &[state.id()])
    }

    /// Fills in the offset tables and flushes the file, once every row of every part is
    /// written.
    pub fn finish(self) -> Result<PendingFile> {
        for (i, p) in self.parts.iter().enumerate() {
            if p.rows_left() > 0 || p.pending.is_some() {
                return Err(Error::invalid_argument(format!(
                    "{} of the {} rows of the deep file's part {i} were not written",
                    p.rows_left(),
                    p.header.data_window.height()
                )));
            }
        }
        self.progress.finish()
    }
}

impl DeepRows {
    fn rows_left(&self) -> usize {
        self.header.data_window.height() - self.next_row
    }

    /// Takes `image`'s rows; returns the chunks now complete.
    fn take(&mut self, image: &DeepImage, threads: usize) -> Result<Vec<Vec<u8>>> {
        let w = self.header.data_window;
        let iw = image.window();
        let top = w.y_min as i64 + self.next_row as i64;
        if iw.x_min != w.x_min || iw.x_max != w.x_max || iw.y_min as i64 != top {
            return Err(Error::invalid_argument(format!(
                "rows of window {iw:?} do not continue a deep part of window {w:?} at row {}",
                self.next_row
            )));
        }
        if iw.height() > self.rows_left() {
            return Err(Error::invalid_argument(
                "more rows than the deep part has left",
            ));
        }
        let sorted = sorted_channels(image.offsets(), image.channels())?;
        let same = sorted.len() == self.header.channels.len()
            && sorted
                .iter()
                .zip(&self.header.channels)
                .all(|(c, i)| c.name == i.name && c.sample_type == i.sample_type);
        if !same {
            return Err(Error::invalid_argument(
                "the rows' channels are not the deep part's",
            ));
        }
        let held_before = self
            .pending
            .as_ref()
            .map_or(0, |p| (p.offsets.len() - 1) / w.width());
        let first = self.next_row - held_before;
        self.next_row += iw.height();
        let band = match self.header.storage {
            Storage::DeepTiled(t) => t.y_size as usize,
            _ => 1,
        };
        let at_end = self.rows_left() == 0;
        match self.pending.take() {
            None if band == 1 || at_end || iw.height() % band == 0 => {
                encode_chunks(&self.header, first, image.offsets(), &sorted, threads)
            }
            pending => {
                let mut rows = pending.unwrap_or_else(|| Rows::empty(&sorted));
                rows.append(image.offsets(), &sorted);
                let held = (rows.offsets.len() - 1) / w.width();
                let whole = if at_end { held } else { held / band * band };
                let mut chunks = Vec::new();
                if whole > 0 {
                    let cut = whole * w.width();
                    let refs: Vec<&Channel> = rows.channels.iter().collect();
                    chunks =
                        encode_chunks(&self.header, first, &rows.offsets[..=cut], &refs, threads)?;
                }
                if whole < held {
                    self.pending = Some(rows.tail(whole * w.width()));
                }
                Ok(chunks)
            }
        }
    }
}

/// One part of a flat file written by [`FlatWriter::create_multipart`]: its data window,
/// float and id channel names, and options (`options.carried.name` names it).
#[derive(Clone, Debug)]
pub struct FlatPartSpec {
    /// The part's data window.
    pub window: Window,
    /// The float channels' names, in the order of the rows written to the part.
    pub names: Vec<String>,
    /// The id (UINT) channels' names, in the order of the rows written to the part.
    pub id_names: Vec<String>,
    /// How to write the part.
    pub options: FlatWriteOptions,
}

/// A flat scanline file (one part or several) written by blocks of rows
/// ([`FlatWriter::write_rows`], [`FlatWriter::write_part_rows`]); rows that do not fill a
/// block (of 16 scanlines for ZIP, 32 for PIZ, 1 for the others) wait for the next call.
#[derive(Debug)]
pub struct FlatWriter {
    progress: Progress,
    parts: Vec<FlatRows>,
    threads: usize,
}

/// One flat part's layout and how far its rows have come.
#[derive(Debug)]
struct FlatRows {
    layout: FlatLayout,
    names: Vec<String>,
    id_names: Vec<String>,
    /// Rows received but not yet written (fewer than a block).
    carry: Option<FlatImage>,
    next_row: usize,
}

impl FlatWriter {
    /// Starts the single-part file at `path` for `window` with float channels `names` and
    /// UINT channels `id_names`, as [`super::write_flat_with`] would write such an image with
    /// `options`.
    pub fn create(
        path: impl AsRef<Path>,
        window: Window,
        names: &[String],
        id_names: &[String],
        options: &FlatWriteOptions,
    ) -> Result<FlatWriter> {
        let layout = FlatLayout::new(window, names, id_names, options)?;
        Ok(FlatWriter {
            progress: Progress::start(path.as_ref(), &layout.head, &[layout.chunk_count], false)?,
            parts: vec![FlatRows {
                layout,
                names: names.to_vec(),
                id_names: id_names.to_vec(),
                carry: None,
                next_row: 0,
            }],
            threads: options.threads,
        })
    }

    /// Starts a multipart flat file at `path` with `parts`, in that order (each named).
    pub fn create_multipart(path: impl AsRef<Path>, parts: &[FlatPartSpec]) -> Result<FlatWriter> {
        let mut rows = Vec::with_capacity(parts.len());
        for p in parts {
            rows.push(FlatRows {
                layout: FlatLayout::new(p.window, &p.names, &p.id_names, &p.options)?,
                names: p.names.clone(),
                id_names: p.id_names.clone(),
                carry: None,
                next_row: 0,
            });
        }
        let headers: Vec<PartHeader> = rows.iter().map(|r| r.layout.header.clone()).collect();
        let ids: Vec<u8> = rows.iter().map(|r| r.layout.compression.id()).collect();
        let (head, _) = write_multipart_header(&headers, &ids)?;
        let chunks: Vec<usize> = rows.iter().map(|r| r.layout.chunk_count).collect();
        Ok(FlatWriter {
            progress: Progress::start(path.as_ref(), &head, &chunks, true)?,
            parts: rows,
            threads: parts.first().map_or(0, |p| p.options.threads),
        })
    }

    /// The rows of the (first) part still to be given.
    pub fn rows_left(&self) -> usize {
        self.parts[0].rows_left()
    }

    /// Takes the next rows of the (first) part: `image` covers the part's columns and the
    /// rows after those given so far, with its channels in the same order.
    pub fn write_rows(&mut self, image: &FlatImage) -> Result<()> {
        self.write_part_rows(0, image)
    }

    /// Takes the next rows of part `part` (see [`FlatWriter::write_rows`]).
    pub fn write_part_rows(&mut self, part: usize, image: &FlatImage) -> Result<()> {
        let rows = self.parts.get_mut(part).ok_or_else(|| {
            Error::invalid_argument(format!("part {part} of a file of fewer parts"))
        })?;
        let chunks = rows.take(image, self.threads)?;
        self.progress.append(part, &chunks)
    }

    /// Takes the next rows of part `part`, `rows` (the part's columns, the rows after those
    /// given so far), composited by `compose` block by block as they are encoded (see
    /// [`FlatLayout::encode_composed`]): the same bytes as [`FlatWriter::write_part_rows`] of
    /// the image `compose` gives, without that image; `names` are its channels. `false`, and
    /// nothing taken, where the rows cannot go so (rows or channels that are not the part's
    /// next, a part with id channels, rows waiting from an earlier call, rows that end inside
    /// a block before the part's end): the caller then gives the image.
    pub(crate) fn write_part_composed(
        &mut self,
        part: usize,
        rows: Window,
        names: &[String],
        compose: &Compose,
    ) -> Result<bool> {
        let p = self.parts.get_mut(part).ok_or_else(|| {
            Error::invalid_argument(format!("part {part} of a file of fewer parts"))
        })?;
        let w = p.layout.window;
        let follows = rows.x_min == w.x_min
            && rows.x_max == w.x_max
            && rows.y_min as i64 == w.y_min as i64 + p.next_row as i64
            && rows.height() <= p.rows_left();
        let whole = rows.height() % p.layout.lines() == 0 || rows.height() == p.rows_left();
        if !follows || !whole || p.carry.is_some() || !p.id_names.is_empty() || p.names != names {
            return Ok(false);
        }
        let chunks = p.layout.encode_composed(rows, self.threads, compose)?;
        p.next_row += rows.height();
        self.progress.append(part, &chunks)?;
        Ok(true)
    }

    /// Fills in the offset tables and flushes the file, once every row is written.
    pub fn finish(self) -> Result<PendingFile> {
        for (i, p) in self.parts.iter().enumerate() {
            if p.rows_left() > 0 || p.carry.is_some() {
                return Err(Error::invalid_argument(format!(
                    "{} of the {} rows of the flat file's part {i} were not written",
                    p.rows_left(),
                    p.layout.window.height()
                )));
            }
        }
        self.progress.finish()
    }
}

impl FlatRows {
    fn rows_left(&self) -> usize {
        self.layout.window.height() - self.next_row
    }

    /// Takes `image`'s rows; returns the blocks now complete.
    fn take(&mut self, image: &FlatImage, threads: usize) -> Result<Vec<Vec<u8>>> {
        let w = self.layout.window;
        let iw = image.window();
        let top = w.y_min as i64 + self.next_row as i64;
        if iw.x_min != w.x_min || iw.x_max != w.x_max || iw.y_min as i64 != top {
            return Err(Error::invalid_argument(format!(
                "rows of window {iw:?} do not continue a flat part of window {w:?} at row {}",
                self.next_row
            )));
        }
        if iw.height() > self.rows_left() {
            return Err(Error::invalid_argument(
                "more rows than the flat part has left",
            ));
        }
        if image.channel_names() != self.names || image.id_names() != self.id_names {
            return Err(Error::invalid_argument(
                "the rows' channels are not the flat part's",
            ));
        }
        self.next_row += iw.height();
        let at_end = self.rows_left() == 0;
        // Whole blocks and no rows waiting: encoded as they are, not copied.
        let lines = self.layout.lines();
        if self.carry.is_none() && (at_end || iw.height() % lines == 0) {
            return self.layout.encode_blocks(image, threads);
        }
        let rows = match self.carry.take() {
            Some(c) => stack(&c, image),
            None => image.clone(),
        };
        let h = rows.window().height();
        let whole = if at_end { h } else { h / lines * lines };
        let (ready, rest) = split_rows(rows, whole);
        self.carry = rest;
        match ready {
            Some(ready) => self.layout.encode_blocks(&ready, threads),
            None => Ok(Vec::new()),
        }
    }
}

/// `top` with `bottom` below it (same columns and channels).
fn stack(top: &FlatImage, bottom: &FlatImage) -> FlatImage {
    let (a, b) = (top.window(), bottom.window());
    let w = Window::new(a.x_min, a.y_min, a.x_max, b.y_max);
    let data = [top.data(), bottom.data()].concat();
    let ids = [top.ids(), bottom.ids()].concat();
    FlatImage::from_parts(w, top.channel_names().to_vec(), data)
        .with_ids(top.id_names().to_vec(), ids)
}

/// The first `n` rows of `image` and the rest, each `None` when empty.
fn split_rows(image: FlatImage, n: usize) -> (Option<FlatImage>, Option<FlatImage>) {
    let w = image.window();
    if n == w.height() {
        return (Some(image), None);
    }
    let (nf, ni) = (image.channel_names().len(), image.id_names().len());
    let cut = n * w.width();
    let piece = |rows: Window, d: &[f32], i: &[u32]| {
        FlatImage::from_parts(rows, image.channel_names().to_vec(), d.to_vec())
            .with_ids(image.id_names().to_vec(), i.to_vec())
    };
    let mid = w.y_min + n as i32;
    let first = (n > 0).then(|| {
        piece(
            Window::new(w.x_min, w.y_min, w.x_max, mid - 1),
            &image.data()[..cut * nf],
            &image.ids()[..cut * ni],
        )
    });
    let rest = piece(
        Window::new(w.x_min, mid, w.x_max, w.y_max),
        &image.data()[cut * nf..],
        &image.ids()[cut * ni..],
    );
    (first, Some(rest))
}

#[cfg(test)]
mod tests {
    use super::super::flat::tests::{copying, image};
    use super::*;
    use crate::exr::write_flat_to_vec_with;

    /// The image's rows `ys` (absolute, inclusive).
    fn rows(img: &FlatImage, y0: i32, y1: i32) -> FlatImage {
        let w = img.window();
        let n = img.channel_names().len() * w.width();
        let (a, b) = ((y0 - w.y_min) as usize * n, (y1 + 1 - w.y_min) as usize * n);
        let rows = Window::new(w.x_min, y0, w.x_max, y1);
        FlatImage::from_parts(
            rows,
            img.channel_names().to_vec(),
            img.data()[a..b].to_vec(),
        )
    }

    #[test]
    fn composed_rows_write_the_images_file_or_are_declined() {
        let window = Window::new(2, -4, 40, 45); // 50 rows: ZIP blocks of 16
        let img = image(window, &["R", "G", "B", "A", "Z"], 5);
        let options = FlatWriteOptions {
            threads: 2,
            ..Default::default()
        };
        let want = write_flat_to_vec_with(&img, &options).unwrap();
        let names = img.channel_names().to_vec();
        let compose = copying(&img);
        let dir = std::env::temp_dir().join(format!("deepcut-composed-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("flat.exr");
        let mut w = FlatWriter::create(&path, window, &names, &[], &options).unwrap();
        let band = |y0: i32, y1: i32| Window::new(window.x_min, y0, window.x_max, y1);
        // Rows that are not the next, other channels, and rows ending inside a block before
        // the end are declined, and nothing is taken.
        assert!(!w
            .write_part_composed(0, band(12, 27), &names, &compose)
            .unwrap());
        let other = vec!["A".to_string(), "Z".to_string()];
        assert!(!w
            .write_part_composed(0, band(-4, 11), &other, &compose)
            .unwrap());
        assert!(!w
            .write_part_composed(0, band(-4, 5), &names, &compose)
            .unwrap());
        assert!(w
            .write_part_composed(0, band(-4, 11), &names, &compose)
            .unwrap());
        // Rows given as an image that leave some waiting: the next composed rows are declined.
        w.write_rows(&rows(&img, 12, 20)).unwrap();
        assert!(!w
            .write_part_composed(0, band(21, 27), &names, &compose)
            .unwrap());
        w.write_rows(&rows(&img, 21, 27)).unwrap();
        // The last rows end the part inside a block: taken.
        assert!(w
            .write_part_composed(0, band(28, 45), &names, &compose)
            .unwrap());
        w.finish().unwrap().commit().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), want);
        // A part with id channels is always declined.
        let ids = vec!["id".to_string()];
        let mut w =
            FlatWriter::create(dir.join("ids.exr"), window, &names, &ids, &options).unwrap();
        assert!(!w.write_part_composed(0, window, &names, &compose).unwrap());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
