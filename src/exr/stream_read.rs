//! Reading a deep part a block of rows at a time, from an open file: the header and the offset
//! table once, then for each block only its chunks, decoded as [`super::read`] decodes whole
//! parts (same checks, same values), so memory follows the block, not the image.

use super::bytes::{format_error, Cursor};
use super::header::{read_file_header, FileHeader, PartHeader, Storage};
use super::read::{decode_bands, named, select_part, Bands, DeepPart, PartSelector};
use crate::alloc::{filled, with_capacity};
use crate::error::{Error, ErrorKind, Result};
use crate::window::Window;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Largest chunk blob OpenEXR accepts (as [`super::chunk`] checks).
const MAX_BLOB: u64 = i32::MAX as u64;

/// Files up to this size are read whole when opened, in one read: their chunks are then taken
/// from memory instead of a seek and a read each (what a block's chunks hold unpacked is
/// budgeted apart, by the callers).
pub(crate) const WHOLE_FILE_BYTES: u64 = 64 << 20;

/// First guess at the header's size; doubled until the header parses.
const HEADER_GUESS: u64 = 64 << 10;

/// One chunk's place in the file, from its offset and its own header.
#[derive(Clone, Copy, Debug)]
struct ChunkSpan {
    at: u64,
    len: u64,
    /// Unpacked sample data (what decoding it allocates, besides the counts).
    unpacked: u64,
}

/// An open deep part, read by blocks of rows ([`DeepReader::read_rows`]).
#[derive(Debug)]
pub struct DeepReader {
    file: File,
    path: PathBuf,
    len: u64,
    index: usize,
    header: PartHeader,
    part: Option<i32>,
    bands: Bands,
    /// Level-0 chunk offsets, in table order.
    offsets: Vec<u64>,
    /// Each chunk's span, once its header has been read.
    spans: Vec<Option<ChunkSpan>>,
    /// The whole file, when it is at most [`WHOLE_FILE_BYTES`].
    whole: Option<Vec<u8>>,
}

impl DeepReader {
    /// Opens the selected deep part of the file at `path`: reads its header and offset table.
    pub fn open(path: impl AsRef<Path>, selector: &PartSelector) -> Result<DeepReader> {
        let path = path.as_ref().to_path_buf();
        let io = |e: std::io::Error| Error::new(ErrorKind::Io, format!("{}: {e}", path.display()));
        let mut file = File::open(&path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        let (file_header, head) = read_header(&mut file, len).map_err(|e| named(&path, e))?;
        let index = select_part(&file_header.parts, selector).map_err(|e| named(&path, e))?;
        let header = file_header.parts[index].clone();
        let bands = Bands::of(&header).map_err(|e| named(&path, e))?;
        super::subpixel::check(&header.channels).map_err(|e| named(&path, e))?;
        // The tables follow the headers, one per part, in part order.
        let mut table = file_header.tables_start as u64;
        for h in &file_header.parts[..index] {
            table = (h.chunk_count as u64)
                .checked_mul(8)
                .and_then(|n| n.checked_add(table))
                .ok_or_else(|| format_error("offset tables overflow"))?;
        }
        let n = bands.count.saturating_mul(bands.chunks);
        let bytes = (n as u64).checked_mul(8).filter(|&b| {
            table.checked_add(b).is_some_and(|end| end <= len) && n <= header.chunk_count
        });
        let bytes = bytes.ok_or_else(|| {
            named(
                &path,
                format_error(format!(
                    "the offset table of {} chunks does not fit in the file",
                    header.chunk_count
                )),
            )
        })?;
        let raw = read_span(&mut file, table, bytes, &head).map_err(|e| named(&path, e))?;
        let mut c = Cursor::new(&raw, 0);
        let mut offsets = with_capacity(n)?;
        for _ in 0..n {
            offsets.push(c.u64("offset table")?);
        }
        let whole = if len <= WHOLE_FILE_BYTES.min(crate::memory_limit()) {
            // Read into the reserved room, not zeroed first (the read is its first touch), in
            // one call: the file's size is the read's hint.
            let mut all = with_capacity(len as usize)?;
            crate::profile::timed(crate::profile::Stage::Read, len as usize, || {
                file.seek(SeekFrom::Start(0))?;
                file.read_to_end(&mut all)
            })
            .map_err(io)?;
            if all.len() as u64 != len {
                return Err(io(std::io::ErrorKind::UnexpectedEof.into()));
            }
            Some(all)
        } else {
            None
        };
        Ok(DeepReader {
            file,
            path,
            len,
            whole,
            index,
            header,
            part: file_header.multipart.then_some(index as i32),
            bands,
            spans: filled(n, None)?,
            offsets,
        })
    }

    /// The part's index in its file.
    pub fn index(&self) -> usize {
        self.index
    }

    /// The part's header.
    pub fn header(&self) -> &PartHeader {
        &self.header
    }

    /// The part's data window.
    pub fn window(&self) -> Window {
        self.header.data_window
    }

    /// Rows per chunk band (1 for scanlines, the tile height for tiles): blocks that start on
    /// a multiple of it read no row twice.
    pub fn band_rows(&self) -> usize {
        self.bands.rows
    }

    /// Bytes of unpacked sample data in `rows` (from the window's top), from the chunks' own
    /// headers: what reading those rows holds in memory, besides the counts.
    pub fn sample_bytes(&mut self, rows: Range<usize>) -> Result<u64> {
        let mut total = 0u64;
        for i in self.chunks_of(&rows) {
            total = total.saturating_add(self.span(i)?.unpacked);
        }
        Ok(total)
    }

    /// Decodes `rows` (from the window's top, within it) into a part whose data window holds
    /// just those rows, reading only their chunks; on `threads` workers (0: all cores).
    pub fn read_rows(&mut self, rows: Range<usize>, threads: usize) -> Result<DeepPart> {
        let height = self.window().height();
        if rows.start >= rows.end || rows.end > height {
            return Err(Error::invalid_argument(format!(
                "rows {}..{} of a part {height} rows high",
                rows.start, rows.end
            )));
        }
        let chunks = self.chunks_of(&rows);
        let mut spans = Vec::with_capacity(chunks.len());
        for i in chunks.clone() {
            spans.push(self.span(i)?);
        }
        let total = spans.iter().try_fold(0u64, |t, s| t.checked_add(s.len));
        let total = total
            .filter(|&t| t <= crate::memory_limit())
            .ok_or_else(|| {
                Error::new(
                    ErrorKind::OutOfMemory,
                    "the chunks of the rows exceed the memory limit",
                )
            })?;
        let r = self.bands.rows;
        let (b0, b1) = (rows.start / r, rows.end.div_ceil(r));
        // The chunks where they lie in the file read whole, or in a buffer of their own.
        let (buffer, offsets) = match self.whole {
            Some(_) => (None, spans.iter().map(|s| s.at).collect()),
            None => {
                let (buffer, local) = self.read_spans(&spans, total as usize)?;
                (Some(buffer), local)
            }
        };
        let bytes = buffer
            .as_deref()
            .or(self.whole.as_deref())
            .unwrap_or_default();
        let header = self.header.clone();
        let part = decode_bands(
            bytes,
            self.index,
            header,
            &offsets,
            b0..b1,
            self.part,
            threads,
        )
        .map_err(|e| named(&self.path, e))?;
        Ok(part.crop_rows(rows.start - b0 * r..rows.end - b0 * r))
    }

    /// The chunks of `spans` one after the other in a buffer of their own (`total` bytes), and
    /// their offsets into it; chunks that follow each other in the file are read in one go.
    fn read_spans(&mut self, spans: &[ChunkSpan], total: usize) -> Result<(Vec<u8>, Vec<u64>)> {
        let mut buffer = filled(total, 0u8)?;
        let mut local = Vec::with_capacity(spans.len());
        let (mut at, mut k) = (0usize, 0);
        while k < spans.len() {
            let (start, first) = (spans[k].at, at);
            let mut end = start;
            while k < spans.len() && spans[k].at == end {
                local.push(at as u64);
                at += spans[k].len as usize;
                end += spans[k].len;
                k += 1;
            }
            let piece = &mut buffer[first..at];
            let file = &mut self.file;
            crate::profile::timed(crate::profile::Stage::Read, piece.len(), || {
                file.seek(SeekFrom::Start(start))?;
                file.read_exact(piece)
            })
            .map_err(|e| self.io(e))?;
        }
        Ok((buffer, local))
    }

    fn io(&self, e: std::io::Error) -> Error {
        Error::new(ErrorKind::Io, format!("{}: {e}", self.path.display()))
    }

    /// The chunk indices of the bands that cover `rows`.
    fn chunks_of(&self, rows: &Range<usize>) -> Range<usize> {
        let r = self.bands.rows;
        let (b0, b1) = (rows.start / r, rows.end.div_ceil(r).min(self.bands.count));
        b0 * self.bands.chunks..b1.max(b0) * self.bands.chunks
    }

    /// Chunk `i`'s span: its offset, then its own header's sizes, checked against the file.
    fn span(&mut self, i: usize) -> Result<ChunkSpan> {
        if let Some(s) = self.spans[i] {
            return Ok(s);
        }
        let at = self.offsets[i];
        // Part number (multipart), coordinates (1 or 4 ints), then three or two 64-bit sizes.
        let ids = 4 * usize::from(self.part.is_some())
            + if matches!(self.header.storage, Storage::DeepScanline) {
                4
            } else {
                16
            };
        let head = ids + 24;
        let bad = |m: String| named(&self.path, format_error(m));
        if at.checked_add(head as u64).is_none_or(|end| end > self.len) {
            return Err(bad(format!("chunk offset {at} lies outside the file")));
        }
        let mut raw = [0u8; 44];
        match &self.whole {
            Some(all) => raw[..head].copy_from_slice(&all[at as usize..at as usize + head]),
            None => {
                self.file
                    .seek(SeekFrom::Start(at))
                    .map_err(|e| self.io(e))?;
                self.file
                    .read_exact(&mut raw[..head])
                    .map_err(|e| self.io(e))?;
            }
        }
        let size =
            |k: usize| u64::from_le_bytes(raw[ids + 8 * k..ids + 8 * k + 8].try_into().unwrap());
        let (table, data, unpacked) = (size(0), size(1), size(2));
        if table > MAX_BLOB || data > MAX_BLOB || unpacked > MAX_BLOB {
            return Err(bad(format!(
                "a size of the chunk at {at} is negative or above INT32_MAX"
            )));
        }
        let len = head as u64 + table + data;
        if at + len > self.len {
            return Err(bad(format!(
                "the chunk at {at} runs past the end of the file"
            )));
        }
        let s = ChunkSpan { at, len, unpacked };
        self.spans[i] = Some(s);
        Ok(s)
    }
}

/// The headers of every part of the file at `path` (flat parts too), reading only the start of
/// the file.
pub fn read_part_headers(path: impl AsRef<Path>) -> Result<Vec<PartHeader>> {
    let path = path.as_ref();
    let io = |e: std::io::Error| Error::new(ErrorKind::Io, format!("{}: {e}", path.display()));
    let mut file = File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    let (h, _) = read_header(&mut file, len).map_err(|e| named(path, e))?;
    Ok(h.parts)
}

/// Parses the file's headers from a prefix of it, reading more while the headers run past
/// the prefix; returns them with the prefix read.
fn read_header(file: &mut File, len: u64) -> Result<(FileHeader, Vec<u8>)> {
    let mut want = HEADER_GUESS.min(len);
    loop {
        if want > crate::memory_limit() {
            return Err(Error::new(
                ErrorKind::OutOfMemory,
                "the file's headers exceed the memory limit",
            ));
        }
        let mut bytes = filled(want as usize, 0u8)?;
        file.seek(SeekFrom::Start(0))
            .and_then(|_| file.read_exact(&mut bytes))
            .map_err(|e| Error::new(ErrorKind::Io, e.to_string()))?;
        match read_file_header(&bytes) {
            Ok(h) => return Ok((h, bytes)),
            Err(e) if want < len && e.message().starts_with("file ends inside") => {
                want = want.saturating_mul(2).min(len);
            }
            Err(e) => return Err(e),
        }
    }
}

/// `len` bytes at `at`, from `head` (the prefix already read) where it holds them.
fn read_span(file: &mut File, at: u64, len: u64, head: &[u8]) -> Result<Vec<u8>> {
    let end = at + len;
    if end <= head.len() as u64 {
        return Ok(head[at as usize..end as usize].to_vec());
    }
    let mut out = filled(usize::try_from(len).unwrap_or(usize::MAX), 0u8)?;
    file.seek(SeekFrom::Start(at))
        .and_then(|_| file.read_exact(&mut out))
        .map_err(|e| Error::new(ErrorKind::Io, e.to_string()))?;
    Ok(out)
}
