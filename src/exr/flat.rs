//! Flat EXR output of flattened results: a single-part scanline file, blocks encoded in
//! parallel (ZIP by default: 16 scanlines a block; NONE, RLE, ZIPS, PIZ on request),
//! channels in name byte order, each float channel HALF or FLOAT (one type for all, or per
//! channel) and each id channel UINT, display window as given (else the data window). No
//! channel claims pLinear (a hint for B44 only). PIZ blocks are encoded by the `exr` crate's
//! PIZ codec (wavelet and Huffman), the others here.

use super::bytes::{put_i32, put_u64};
use super::compression::{pack, Compression};
use super::header::{write_flat_header, ChannelInfo, LineOrder, PartHeader, Storage};
use super::values::{put_floats, put_uints};
use super::write::Carried;
use crate::channel::SampleType;
use crate::error::{Error, ErrorKind, Result};
use crate::flat::FlatImage;
use crate::window::Window;
use std::cell::RefCell;
use std::path::Path;

/// The storage type of every channel of a flat file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FlatType {
    /// 16-bit float (values rounded to nearest).
    #[default]
    Half,
    /// 32-bit float, bit-exact.
    Float,
}

/// The compression of a flat file's blocks (OpenEXR's names; all lossless).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Hash)]
pub enum FlatCompression {
    /// Stored as is, one scanline a block.
    None,
    /// Run-length encoded, one scanline a block.
    Rle,
    /// zlib, one scanline a block.
    Zips,
    /// zlib, 16 scanlines a block (what flat files use most).
    #[default]
    Zip,
    /// Wavelet and Huffman, 32 scanlines a block: smaller than ZIP for grainy images.
    Piz,
}

impl FlatCompression {
    /// The OpenEXR id.
    pub fn id(self) -> u8 {
        match self {
            FlatCompression::None => 0,
            FlatCompression::Rle => 1,
            FlatCompression::Zips => 2,
            FlatCompression::Zip => 3,
            FlatCompression::Piz => 4,
        }
    }

    /// Scanlines per block (OpenEXR's).
    pub fn lines(self) -> usize {
        match self {
            FlatCompression::None | FlatCompression::Rle | FlatCompression::Zips => 1,
            FlatCompression::Zip => 16,
            FlatCompression::Piz => 32,
        }
    }

    /// The name, as OpenEXR's tools print it in lower case.
    pub fn name(self) -> &'static str {
        match self {
            FlatCompression::None => "none",
            FlatCompression::Rle => "rle",
            FlatCompression::Zips => "zips",
            FlatCompression::Zip => "zip",
            FlatCompression::Piz => "piz",
        }
    }
}

/// How to write a flat file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlatWriteOptions {
    /// The storage type of every float channel not named in `channel_types` (id channels
    /// are always UINT).
    pub ty: FlatType,
    /// Storage types of named channels (e.g. each channel's type in the input it came from);
    /// names the image lacks are ignored.
    pub channel_types: Vec<(String, FlatType)>,
    /// `displayWindow` (the frame the data window lies in); the data window when `None`.
    pub display_window: Option<Window>,
    /// Worker threads for encoding (0: every core); the bytes do not depend on it.
    pub threads: usize,
    /// Attributes carried from an input's header (name, screen attributes, custom ones).
    pub carried: Carried,
    /// The compression of the blocks (ZIP by default).
    pub compression: FlatCompression,
}

/// Writes `image` to `path` as a flat scanline EXR (ZIP compression), encoding on every core.
pub fn write_flat(path: impl AsRef<Path>, image: &FlatImage, ty: FlatType) -> Result<()> {
    write_flat_with(
        path,
        image,
        &FlatWriteOptions {
            ty,
            ..Default::default()
        },
    )
}

/// The bytes of `image` as a flat scanline EXR (ZIP compression), encoded on every core.
pub fn write_flat_to_vec(image: &FlatImage, ty: FlatType) -> Result<Vec<u8>> {
    write_flat_to_vec_with(
        image,
        &FlatWriteOptions {
            ty,
            ..Default::default()
        },
    )
}

/// [`write_flat`] with a choice of display window and threads.
pub fn write_flat_with(
    path: impl AsRef<Path>,
    image: &FlatImage,
    options: &FlatWriteOptions,
) -> Result<()> {
    let path = path.as_ref();
    let bytes = write_flat_to_vec_with(image, options)?;
    crate::output_file::write_atomically(path, &bytes)
}

/// [`write_flat_to_vec`] with a choice of display window and threads.
pub fn write_flat_to_vec_with(image: &FlatImage, options: &FlatWriteOptions) -> Result<Vec<u8>> {
    let layout = FlatLayout::new(
        image.window(),
        image.channel_names(),
        image.id_names(),
        options,
    )?;
    let chunks = layout.encode_blocks(image, options.threads)?;
    let head = &layout.head;
    let table_len = chunks.len() * 8;
    let body: usize = chunks.iter().map(Vec::len).sum();
    let mut out = Vec::new();
    out.try_reserve_exact(head.len() + table_len + body)
        .map_err(|_| Error::new(ErrorKind::OutOfMemory, "cannot hold the encoded file"))?;
    out.extend_from_slice(head);
    let mut at = (head.len() + table_len) as u64;
    for c in &chunks {
        put_u64(&mut out, at);
        at += c.len() as u64;
    }
    for c in &chunks {
        out.extend_from_slice(c);
    }
    Ok(out)
}

/// Composites the pixels of a window into a buffer of them, each pixel's float channels
/// interleaved (see [`FlatLayout::encode_composed`]).
pub(crate) type Compose<'a> = dyn Fn(Window, &mut [f32]) -> Result<()> + Sync + 'a;

/// What every block of a flat file shares: the file's window, its channels' order and types,
/// and the header's bytes.
#[derive(Clone, Debug)]
pub(crate) struct FlatLayout {
    pub window: Window,
    /// Indices of the float channels, then the id channels (from `float_count`), in file order.
    order: Vec<usize>,
    types: Vec<SampleType>,
    pub compression: FlatCompression,
    float_count: usize,
    id_count: usize,
    block_bytes: usize,
    /// The file up to its offset table.
    pub head: Vec<u8>,
    pub chunk_count: usize,
    /// The part's header (for a multipart file's list of headers).
    pub header: PartHeader,
}

impl FlatLayout {
    /// The layout of a file of `window` holding `floats` then `ids` channels.
    pub(crate) fn new(
        window: Window,
        floats: &[String],
        ids: &[String],
        options: &FlatWriteOptions,
    ) -> Result<FlatLayout> {
        let FlatWriteOptions {
            ty,
            ref channel_types,
            display_window,
            threads: _,
            ref carried,
            compression,
        } = *options;
        let lines = compression.lines();
        let w = window;
        // Float channels, then id channels: an index into `names` is one into the floats below
        // `nf`, else one into the ids.
        let nf = floats.len();
        let names: Vec<&String> = floats.iter().chain(ids).collect();
        if w.is_empty() || names.is_empty() {
            return Err(Error::invalid_argument(
                "a flat EXR needs a non-empty window and at least one channel",
            ));
        }
        // Indices of the image's channels in the file's order.
        let mut order: Vec<usize> = (0..names.len()).collect();
        order.sort_by(|&a, &b| names[a].as_bytes().cmp(names[b].as_bytes()));
        if let Some(p) = order.windows(2).find(|p| names[p[0]] == names[p[1]]) {
            return Err(Error::invalid_argument(format!(
                "channel {} appears twice",
                names[p[0]]
            )));
        }
        // The type of each channel, in file order.
        let types: Vec<SampleType> = order
            .iter()
            .map(|&c| {
                if c >= nf {
                    return SampleType::Uint;
                }
                let t = channel_types
                    .iter()
                    .find(|(n, _)| n == names[c])
                    .map_or(ty, |&(_, t)| t);
                match t {
                    FlatType::Half => SampleType::Half,
                    FlatType::Float => SampleType::Float,
                }
            })
            .collect();
        let header = PartHeader {
            name: carried.name.clone(),
            storage: Storage::Flat,
            compression: Compression::Zips,
            line_order: LineOrder::IncreasingY,
            data_window: w,
            display_window: display_window.unwrap_or(w),
            pixel_aspect_ratio: carried.pixel_aspect_ratio,
            screen_window_center: carried.screen_window_center,
            screen_window_width: carried.screen_window_width,
            attributes: carried.attributes.clone(),
            deep_image_state: None,
            volume_model: None,
            channels: order
                .iter()
                .zip(&types)
                .map(|(&c, &t)| ChannelInfo {
                    name: names[c].clone(),
                    sample_type: t,
                })
                .collect(),
            chunk_count: w.height().div_ceil(lines),
        };
        let head = write_flat_header(&header, compression.id())?;
        let pixel_bytes: usize = types
            .iter()
            .map(|t| match t {
                SampleType::Half => 2,
                SampleType::Float | SampleType::Uint => 4,
            })
            .sum();
        let block_bytes = (lines * w.width())
            .checked_mul(pixel_bytes)
            .filter(|&b| b <= i32::MAX as usize)
            .ok_or_else(|| {
                Error::unsupported(format!(
                    "the image is too wide for an OpenEXR block of {lines} scanlines"
                ))
            })?;
        Ok(FlatLayout {
            window: w,
            order,
            types,
            compression,
            float_count: nf,
            id_count: ids.len(),
            block_bytes,
            head,
            chunk_count: header.chunk_count,
            header,
        })
    }

    /// Scanlines per block.
    pub(crate) fn lines(&self) -> usize {
        self.compression.lines()
    }

    /// The blocks of `image`, whose rows are whole blocks of the file's window (the last may
    /// end with the window), encoded on `threads` workers.
    pub(crate) fn encode_blocks(&self, image: &FlatImage, threads: usize) -> Result<Vec<Vec<u8>>> {
        let w = image.window();
        let width = self.window.width();
        let lines = self.lines();
        let same = w.x_min == self.window.x_min
            && w.x_max == self.window.x_max
            && (w.y_min - self.window.y_min) as usize % lines == 0
            && image.channel_names().len() == self.float_count
            && image.id_names().len() == self.id_count;
        if !same {
            return Err(Error::invalid_argument(
                "the rows do not match the flat file's window, blocks or channels",
            ));
        }
        let blocks: Vec<usize> = (0..w.height().div_ceil(lines)).collect();
        let piz = (self.compression == FlatCompression::Piz).then(|| self.piz_header());
        let (n, nid) = (self.float_count, self.id_count);
        crate::parallel::try_map(
            threads,
            blocks,
            || Kept::take(width, self.block_bytes),
            |b, block| {
                let rows = block * lines..((block + 1) * lines).min(w.height());
                let y = w.y_min + rows.start as i32;
                let values = &image.data()[rows.start * width * n..rows.end * width * n];
                let ids = &image.ids()[rows.start * width * nid..rows.end * width * nid];
                b.fill(values, ids, (n, nid), &self.order, &self.types, rows.len());
                self.encode(b, &piz, y, rows.len())
            },
        )
    }

    /// The blocks of the rows `rows` (whole blocks of the file's window, the last may end
    /// with it), each composited by `compose` into a buffer of its own (its window, and its
    /// pixels' float channels interleaved in the layout's order) as it is encoded, on
    /// `threads` workers: no image of all the rows is made. Only for layouts without id
    /// channels.
    pub(crate) fn encode_composed(
        &self,
        rows: Window,
        threads: usize,
        compose: &Compose,
    ) -> Result<Vec<Vec<u8>>> {
        let width = self.window.width();
        let lines = self.lines();
        let same = rows.x_min == self.window.x_min
            && rows.x_max == self.window.x_max
            && (rows.y_min - self.window.y_min) as usize % lines == 0
            && self.id_count == 0;
        if !same {
            return Err(Error::invalid_argument(
                "the rows do not match the flat file's window, blocks or channels",
            ));
        }
        let blocks: Vec<usize> = (0..rows.height().div_ceil(lines)).collect();
        let piz = (self.compression == FlatCompression::Piz).then(|| self.piz_header());
        let n = self.float_count;
        crate::parallel::try_map(
            threads,
            blocks,
            || Kept::take(width, self.block_bytes),
            |b, block| {
                let y = rows.y_min + (block * lines) as i32;
                let height = lines.min(rows.height() - block * lines);
                let window = Window::new(rows.x_min, y, rows.x_max, y + height as i32 - 1);
                // Grown, never shrunk: `compose` writes every value.
                let mut values = std::mem::take(&mut b.values);
                values.resize(values.len().max(height * width * n), 0.0);
                let composed = compose(window, &mut values[..height * width * n]);
                let filled = composed.map(|()| {
                    let values = &values[..height * width * n];
                    b.fill(values, &[], (n, 0), &self.order, &self.types, height)
                });
                b.values = values;
                filled?;
                self.encode(b, &piz, y, height)
            },
        )
    }

    /// The chunk of the rows `b` holds, first line `y`, `height` lines.
    fn encode(
        &self,
        b: &mut Block,
        piz: &Option<exr::meta::header::Header>,
        y: i32,
        height: usize,
    ) -> Result<Vec<u8>> {
        match piz {
            None => Ok(b.chunk(self.compression, y)),
            Some(h) => b.piz_chunk(h, self.window.x_min, y, self.window.width(), height),
        }
    }

    /// The `exr` crate's header of this layout's blocks, for its PIZ codec: the channels in
    /// file order over blocks of 32 scanlines of the window's width.
    fn piz_header(&self) -> exr::meta::header::Header {
        use exr::meta::attribute::{ChannelDescription, SampleType as ExrType, Text};
        let channels = self
            .header
            .channels
            .iter()
            .map(|c| {
                let ty = match c.sample_type {
                    SampleType::Half => ExrType::F16,
                    SampleType::Float => ExrType::F32,
                    SampleType::Uint => ExrType::U32,
                };
                ChannelDescription::new(Text::from(c.name.as_str()), ty, false)
            })
            .collect();
        let size = (self.window.width(), self.lines());
        let mut h = exr::meta::header::Header::new(Text::from("piz"), size, channels);
        h.blocks = exr::meta::BlockDescription::ScanLines;
        h.compression = exr::compression::Compression::PIZ;
        h
    }
}

/// One worker's buffers for encoding blocks.
#[derive(Default)]
struct Block {
    raw: Vec<u8>,
    packed: Vec<u8>,
    scratch: Vec<u8>,
    line: Vec<f32>,
    id_line: Vec<u32>,
    bits: Vec<u16>,
    /// The pixels a composed block is composited into.
    values: Vec<f32>,
}

thread_local! {
    /// The encoding buffers each thread keeps between jobs. A block's buffers are larger than
    /// what the allocator maps afresh for each allocation (128 KiB), and rayon makes a worker
    /// state for every job it splits off (seven a call of two threads on Balls): made anew for
    /// each, their pages were first touched anew each time. Kept, a thread holds one set (a
    /// few hundred KiB) for its life.
    static KEPT: RefCell<Option<Block>> = const { RefCell::new(None) };
}

/// A worker's [`Block`], taken from its thread's store and put back when dropped.
struct Kept(Block);

impl Kept {
    /// This thread's kept buffers, or new ones, ready for blocks of `bytes` raw bytes of
    /// scanlines `width` pixels wide.
    fn take(width: usize, bytes: usize) -> Kept {
        let mut b = KEPT.with_borrow_mut(Option::take).unwrap_or_default();
        b.raw.reserve(bytes);
        b.line.resize(width, 0.0);
        b.id_line.resize(width, 0);
        b.bits.reserve(width);
        Kept(b)
    }
}

impl Drop for Kept {
    fn drop(&mut self) {
        let b = std::mem::take(&mut self.0);
        // A thread whose store is already gone (it is ending) frees the buffers instead.
        let _ = KEPT.try_with(|kept| *kept.borrow_mut() = Some(b));
    }
}

impl std::ops::Deref for Kept {
    type Target = Block;
    fn deref(&self) -> &Block {
        &self.0
    }
}

impl std::ops::DerefMut for Kept {
    fn deref_mut(&mut self) -> &mut Block {
        &mut self.0
    }
}

impl Block {
    /// Fills the raw bytes of the `rows` scanlines whose pixels `values` and `ids` hold (`n`
    /// floats and `nid` ids a pixel, interleaved, rows one after the other): per scanline every
    /// channel's values in file order, little-endian. `order` indexes the float channels,
    /// then the id channels.
    fn fill(
        &mut self,
        values: &[f32],
        ids: &[u32],
        (n, nid): (usize, usize),
        order: &[usize],
        types: &[SampleType],
        rows: usize,
    ) {
        let width = self.line.len();
        self.raw.clear();
        for row in 0..rows {
            let values = &values[row * width * n..(row + 1) * width * n];
            let ids = &ids[row * width * nid..(row + 1) * width * nid];
            for (&c, &ty) in order.iter().zip(types) {
                if c >= n {
                    for (v, px) in self.id_line.iter_mut().zip(ids.chunks_exact(nid)) {
                        *v = px[c - n];
                    }
                    put_uints(&mut self.raw, &self.id_line);
                    continue;
                }
                for (v, px) in self.line.iter_mut().zip(values.chunks_exact(n)) {
                    *v = px[c];
                }
                put_floats(
                    &mut self.raw,
                    &self.line,
                    ty == SampleType::Half,
                    &mut self.bits,
                );
            }
        }
    }

    /// The chunk of the filled scanlines, first line `y`: y, packed size, then the bytes
    /// packed as `compression` packs them (ZIP packs as ZIPS does, over more scanlines).
    fn chunk(&mut self, compression: FlatCompression, y: i32) -> Vec<u8> {
        let packing = match compression {
            FlatCompression::None => Compression::None,
            FlatCompression::Rle => Compression::Rle,
            FlatCompression::Zips | FlatCompression::Zip | FlatCompression::Piz => {
                Compression::Zips
            }
        };
        pack(packing, &self.raw, &mut self.packed, &mut self.scratch);
        framed(y, &self.packed)
    }

    /// The PIZ chunk of the filled scanlines (`rows` lines of `width` pixels from column
    /// `x`, first line `y`), by the `exr` crate's codec, which stores a block raw when PIZ
    /// does not shrink it.
    fn piz_chunk(
        &mut self,
        header: &exr::meta::header::Header,
        x: i32,
        y: i32,
        width: usize,
        rows: usize,
    ) -> Result<Vec<u8>> {
        // The codec takes the host's byte order; the bytes here are little-endian.
        if cfg!(target_endian = "big") {
            return Err(Error::unsupported("PIZ output on a big-endian machine"));
        }
        let bounds = exr::meta::attribute::IntegerBounds::new((x, y), (width, rows));
        let packed = exr::compression::Compression::PIZ
            .compress_image_section_to_le(header, self.raw.clone(), bounds)
            .map_err(|e| Error::new(ErrorKind::Io, format!("PIZ compression: {e}")))?;
        Ok(framed(y, &packed))
    }
}

/// A scanline chunk: its first line, the packed size and the packed bytes.
fn framed(y: i32, packed: &[u8]) -> Vec<u8> {
    let mut chunk = Vec::with_capacity(8 + packed.len());
    put_i32(&mut chunk, y);
    put_i32(&mut chunk, packed.len() as i32);
    chunk.extend_from_slice(packed);
    chunk
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::test_rng::uniform;

    /// An image of random values of `names` over `window`.
    pub(crate) fn image(window: Window, names: &[&str], seed: u64) -> FlatImage {
        let mut rng = uniform(seed);
        let n = window.width() * window.height() * names.len();
        let data = (0..n).map(|_| rng() * 4.0 - 1.0).collect();
        FlatImage::from_parts(window, names.iter().map(|s| s.to_string()).collect(), data)
    }

    #[test]
    fn bytes_do_not_depend_on_the_thread_count() {
        let img = image(Window::new(-3, 5, 60, 74), &["R", "G", "B", "A", "Z"], 3);
        for ty in [FlatType::Half, FlatType::Float] {
            let on = |threads| FlatWriteOptions {
                ty,
                channel_types: vec![("Z".into(), FlatType::Float)],
                display_window: None,
                threads,
                ..Default::default()
            };
            let one = write_flat_to_vec_with(&img, &on(1)).unwrap();
            for threads in [2, 3, 0] {
                assert_eq!(write_flat_to_vec_with(&img, &on(threads)).unwrap(), one);
            }
        }
    }

    /// A `compose` that copies `img`'s pixels of each window asked for.
    pub(crate) fn copying(
        img: &FlatImage,
    ) -> impl Fn(Window, &mut [f32]) -> Result<()> + Sync + '_ {
        move |w: Window, out: &mut [f32]| {
            let n = img.channel_names().len();
            assert_eq!(out.len(), w.pixel_count().unwrap() * n);
            let pixels = (w.y_min..=w.y_max).flat_map(|y| (w.x_min..=w.x_max).map(move |x| (x, y)));
            for (k, (x, y)) in pixels.enumerate() {
                out[k * n..(k + 1) * n].copy_from_slice(img.pixel(x, y));
            }
            Ok(())
        }
    }

    #[test]
    fn composed_blocks_are_the_images_blocks() {
        // 70 rows: whole and partial blocks of 16 (ZIP) and 32 (PIZ) scanlines.
        let window = Window::new(-3, 5, 60, 74);
        let img = image(window, &["R", "G", "B", "A", "Z"], 9);
        let compressions = [
            FlatCompression::None,
            FlatCompression::Rle,
            FlatCompression::Zips,
            FlatCompression::Zip,
            FlatCompression::Piz,
        ];
        for compression in compressions {
            for threads in [1, 2] {
                let options = FlatWriteOptions {
                    channel_types: vec![("Z".into(), FlatType::Float)],
                    threads,
                    compression,
                    ..Default::default()
                };
                let layout = FlatLayout::new(window, img.channel_names(), &[], &options).unwrap();
                let want = layout.encode_blocks(&img, threads).unwrap();
                let got = layout
                    .encode_composed(window, threads, &copying(&img))
                    .unwrap();
                assert_eq!(got, want, "{compression:?}, {threads} threads");
                // From the second block on: the blocks after the first.
                let lines = compression.lines() as i32;
                let rest = Window::new(
                    window.x_min,
                    window.y_min + lines,
                    window.x_max,
                    window.y_max,
                );
                let got = layout
                    .encode_composed(rest, threads, &copying(&img))
                    .unwrap();
                assert_eq!(got, want[1..], "{compression:?} from block 1");
            }
        }
        // Rows that start inside a block, or other columns, are refused.
        let zip = FlatLayout::new(window, img.channel_names(), &[], &Default::default()).unwrap();
        let inside = Window::new(window.x_min, window.y_min + 3, window.x_max, window.y_max);
        assert!(zip.encode_composed(inside, 1, &copying(&img)).is_err());
        let narrow = Window::new(window.x_min + 1, window.y_min, window.x_max, window.y_max);
        assert!(zip.encode_composed(narrow, 1, &copying(&img)).is_err());
    }

    #[test]
    fn kept_buffers_carry_nothing_from_one_file_to_the_next() {
        // One thread: every file's blocks are encoded with this thread's kept buffers, grown
        // for a wide file, then used for a narrow one and one of other channels.
        let dir = std::env::temp_dir().join(format!("deepcut-kept-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let images = [
            image(Window::new(0, 0, 199, 40), &["R", "G", "B", "A", "Z"], 1),
            image(Window::new(-3, 2, 3, 30), &["A"], 2),
            image(Window::new(5, 5, 54, 21), &["A", "B", "G", "R"], 3),
        ];
        for (k, img) in images.iter().enumerate() {
            let path = dir.join(format!("{k}.exr"));
            let options = FlatWriteOptions {
                ty: FlatType::Float,
                threads: 1,
                ..Default::default()
            };
            write_flat_with(&path, img, &options).unwrap();
            let back = crate::exr::read_flat(&path).unwrap();
            assert_eq!(back.window(), img.window(), "file {k}");
            for y in img.window().y_min..=img.window().y_max {
                for x in img.window().x_min..=img.window().x_max {
                    let want = img.pixel(x, y);
                    for (c, name) in img.channel_names().iter().enumerate() {
                        let i = back.channel_index(name).unwrap();
                        assert_eq!(back.pixel(x, y)[i], want[c], "file {k} ({x}, {y}) {name}");
                    }
                }
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_images_are_refused() {
        let empty = FlatImage::from_parts(Window::new(0, 0, 1, 1), vec![], vec![]);
        assert!(write_flat_to_vec(&empty, FlatType::Half).is_err());
        let twice = image(Window::new(0, 0, 1, 1), &["A", "A"], 1);
        assert!(write_flat_to_vec(&twice, FlatType::Half)
            .unwrap_err()
            .message()
            .contains("twice"));
    }
}
