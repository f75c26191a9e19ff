//! Writing deep (scanline or tiled) and flat scanline files a block of rows at a time, top to bottom: the header
//! and a placeholder offset table first, then each block's chunks as they come (encoded in
//! parallel, as the whole-image writers encode them), the table filled in at the end. The
//! bytes are those of [`super::write_deep_to_vec`] and [`super::write_flat_to_vec_with`] for
//! the whole image. The file is a temporary one until [`PendingFile::commit`].

use super::bytes::put_u64;
use super::flat::{FlatLayout, FlatWriteOptions};
use super::header::{
    state_value_at, write_single_part_header, ChannelInfo, DeepImageState, PartHeader, Storage,
};
use super::write::{base_header, encode_chunks, sorted_channels, WriteOptions};
use crate::channel::{Channel, ChannelData};
use crate::error::{Error, Result};
use crate::flat::FlatImage;
use crate::image::DeepImage;
use crate::output_file::{self, PendingFile, StagedFile};
use crate::window::Window;
use std::path::Path;

/// Where the rows written so far end, and the chunks' offsets.
#[derive(Debug)]
struct Progress {
    out: StagedFile,
    table_at: u64,
    at: u64,
    offsets: Vec<u64>,
}

impl Progress {
    fn start(path: &Path, head: &[u8], chunks: usize) -> Result<Progress> {
        let mut out = output_file::create(path)?;
        out.write_all(head)?;
        out.write_all(&crate::alloc::filled(chunks * 8, 0u8)?)?;
        Ok(Progress {
            out,
            table_at: head.len() as u64,
            at: (head.len() + chunks * 8) as u64,
            offsets: Vec::with_capacity(chunks),
        })
    }

    fn append(&mut self, chunks: &[Vec<u8>]) -> Result<()> {
        for c in chunks {
            self.out.write_all(c)?;
            self.offsets.push(self.at);
            self.at += c.len() as u64;
        }
        Ok(())
    }

    fn finish(mut self) -> Result<PendingFile> {
        let mut table = Vec::with_capacity(self.offsets.len() * 8);
        for &o in &self.offsets {
            put_u64(&mut table, o);
        }
        self.out.write_at(self.table_at, &table)?;
        self.out.finish()
    }
}

/// A single-part deep file (scanlines, or tiles when the options say so) written by blocks of
/// rows ([`DeepWriter::write_rows`]); rows that do not fill a row of tiles wait for the next
/// call.
#[derive(Debug)]
pub struct DeepWriter {
    progress: Progress,
    header: PartHeader,
    /// Where the `deepImageState` value lies, when the header has one.
    state_at: Option<u64>,
    /// Rows received so far.
    next_row: usize,
    /// Rows received but not yet written (fewer than a row of tiles).
    pending: Option<Rows>,
    threads: usize,
}

/// Rows held back: their offsets (from 0) and their channels, in the file's order.
#[derive(Debug)]
struct Rows {
    offsets: Vec<usize>,
    channels: Vec<Channel>,
}

impl Rows {
    /// `image`'s rows after these (same channels, in file order).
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

impl DeepWriter {
    /// Starts the file at `path` for `window` with `channels` (any order), as
    /// [`super::write_deep`] would write an image of them with `options`. A state in
    /// `options.deep_image_state` may be changed until [`DeepWriter::finish`].
    pub fn create(
        path: impl AsRef<Path>,
        window: Window,
        channels: &[ChannelInfo],
        options: &WriteOptions,
    ) -> Result<DeepWriter> {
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
        let head = write_single_part_header(&header)?;
        let state_at = state_value_at(&head).map(|p| p as u64);
        Ok(DeepWriter {
            progress: Progress::start(path.as_ref(), &head, header.chunk_count)?,
            header,
            state_at,
            next_row: 0,
            pending: None,
            threads: options.threads,
        })
    }

    /// The rows still to be given.
    pub fn rows_left(&self) -> usize {
        self.header.data_window.height() - self.next_row
    }

    /// Takes the next rows: `image` covers the file's columns and the rows after those given
    /// so far, with the file's channels.
    pub fn write_rows(&mut self, image: &DeepImage) -> Result<()> {
        let w = self.header.data_window;
        let iw = image.window();
        let top = w.y_min as i64 + self.next_row as i64;
        if iw.x_min != w.x_min || iw.x_max != w.x_max || iw.y_min as i64 != top {
            return Err(Error::invalid_argument(format!(
                "rows of window {iw:?} do not continue a deep file of window {w:?} at row {}",
                self.next_row
            )));
        }
        if iw.height() > self.rows_left() {
            return Err(Error::invalid_argument(
                "more rows than the deep file has left",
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
                "the rows' channels are not the deep file's",
            ));
        }
        let first = self.next_row
            - self
                .pending
                .as_ref()
                .map_or(0, |p| (p.offsets.len() - 1) / w.width());
        self.next_row += iw.height();
        let band = match self.header.storage {
            Storage::DeepTiled(t) => t.y_size as usize,
            _ => 1,
        };
        let at_end = self.rows_left() == 0;
        match self.pending.take() {
            None if band == 1 || at_end || iw.height() % band == 0 => {
                let chunks =
                    encode_chunks(&self.header, first, image.offsets(), &sorted, self.threads)?;
                self.progress.append(&chunks)
            }
            pending => {
                let mut rows = pending.unwrap_or_else(|| Rows {
                    offsets: vec![0],
                    channels: sorted
                        .iter()
                        .map(|c| Channel {
                            name: c.name.clone(),
                            sample_type: c.sample_type,
                            data: match c.data {
                                ChannelData::Float(_) => ChannelData::Float(Vec::new()),
                                ChannelData::Uint(_) => ChannelData::Uint(Vec::new()),
                            },
                        })
                        .collect(),
                });
                rows.append(image.offsets(), &sorted);
                let held = (rows.offsets.len() - 1) / w.width();
                let whole = if at_end { held } else { held / band * band };
                if whole > 0 {
                    let cut = whole * w.width();
                    let refs: Vec<&Channel> = rows.channels.iter().collect();
                    let chunks = encode_chunks(
                        &self.header,
                        first,
                        &rows.offsets[..=cut],
                        &refs,
                        self.threads,
                    )?;
                    self.progress.append(&chunks)?;
                }
                if whole < held {
                    self.pending = Some(rows.tail(whole * w.width()));
                }
                Ok(())
            }
        }
    }

    /// Records `state` in the header's `deepImageState` (which `create` must have written).
    pub fn set_deep_image_state(&mut self, state: DeepImageState) -> Result<()> {
        let at = self.state_at.ok_or_else(|| {
            Error::invalid_argument("the file was started without a deepImageState")
        })?;
        self.header.deep_image_state = Some(state);
        self.progress.out.write_at(at, &[state.id()])
    }

    /// Fills in the offset table and flushes the file, once every row is written.
    pub fn finish(self) -> Result<PendingFile> {
        if self.rows_left() > 0 || self.pending.is_some() {
            return Err(Error::invalid_argument(format!(
                "{} of the deep file's {} rows were not written",
                self.rows_left(),
                self.header.data_window.height()
            )));
        }
        self.progress.finish()
    }
}

/// A flat scanline file written by blocks of rows ([`FlatWriter::write_rows`]); rows that do
/// not fill a block of 16 wait for the next call.
#[derive(Debug)]
pub struct FlatWriter {
    progress: Progress,
    layout: FlatLayout,
    names: Vec<String>,
    id_names: Vec<String>,
    /// Rows received but not yet written (fewer than a block).
    carry: Option<FlatImage>,
    next_row: usize,
    threads: usize,
}

impl FlatWriter {
    /// Starts the file at `path` for `window` with float channels `names` and UINT channels
    /// `id_names`, as [`super::write_flat_with`] would write such an image with `options`.
    pub fn create(
        path: impl AsRef<Path>,
        window: Window,
        names: &[String],
        id_names: &[String],
        options: &FlatWriteOptions,
    ) -> Result<FlatWriter> {
        let layout = FlatLayout::new(window, names, id_names, options)?;
        Ok(FlatWriter {
            progress: Progress::start(path.as_ref(), &layout.head, layout.chunk_count)?,
            layout,
            names: names.to_vec(),
            id_names: id_names.to_vec(),
            carry: None,
            next_row: 0,
            threads: options.threads,
        })
    }

    /// The rows still to be given.
    pub fn rows_left(&self) -> usize {
        self.layout.window.height() - self.next_row
    }

    /// Takes the next rows: `image` covers the file's columns and the rows after those given
    /// so far, with the file's channels in the same order.
    pub fn write_rows(&mut self, image: &FlatImage) -> Result<()> {
        let w = self.layout.window;
        let iw = image.window();
        let top = w.y_min as i64 + self.next_row as i64;
        if iw.x_min != w.x_min || iw.x_max != w.x_max || iw.y_min as i64 != top {
            return Err(Error::invalid_argument(format!(
                "rows of window {iw:?} do not continue a flat file of window {w:?} at row {}",
                self.next_row
            )));
        }
        if iw.height() > self.rows_left() {
            return Err(Error::invalid_argument(
                "more rows than the flat file has left",
            ));
        }
        if image.channel_names() != self.names || image.id_names() != self.id_names {
            return Err(Error::invalid_argument(
                "the rows' channels are not the flat file's",
            ));
        }
        self.next_row += iw.height();
        let rows = match self.carry.take() {
            Some(c) => stack(&c, image),
            None => image.clone(),
        };
        let h = rows.window().height();
        let whole = if self.rows_left() == 0 {
            h
        } else {
            h / FlatLayout::LINES * FlatLayout::LINES
        };
        let (ready, rest) = split_rows(rows, whole);
        if let Some(ready) = ready {
            let chunks = self.layout.encode_blocks(&ready, self.threads)?;
            self.progress.append(&chunks)?;
        }
        self.carry = rest;
        Ok(())
    }

    /// Fills in the offset table and flushes the file, once every row is written.
    pub fn finish(self) -> Result<PendingFile> {
        if self.rows_left() > 0 || self.carry.is_some() {
            return Err(Error::invalid_argument(format!(
                "{} of the flat file's {} rows were not written",
                self.rows_left(),
                self.layout.window.height()
            )));
        }
        self.progress.finish()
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
