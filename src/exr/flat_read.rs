//! Flat OpenEXR files read through the `exr` crate (every compression OpenEXR writes, PIZ and
//! B44 among them): the first flat part as a [`FlatImage`], and the headers of flat files.

use crate::error::{Error, ErrorKind, Result};
use crate::flat::FlatImage;
use crate::window::Window;
use crate::SampleType;
use std::path::Path;

/// The first flat part of the file at `path` over its data window: its HALF and FLOAT
/// channels as f32, its UINT channels as id channels (exact, as they are stored).
pub fn read_flat(path: impl AsRef<Path>) -> Result<FlatImage> {
    let path = path.as_ref();
    let name = path.display();
    let img = ::exr::prelude::read_first_flat_layer_from_file(path)
        .map_err(|e| Error::new(kind(&e), format!("{name}: {e}")))?;
    let layer = img.layer_data;
    let (x, y) = (
        layer.attributes.layer_position.x(),
        layer.attributes.layer_position.y(),
    );
    let (w, h) = (layer.size.width(), layer.size.height());
    let window = Window::new(x, y, x + w as i32 - 1, y + h as i32 - 1);
    let list = &layer.channel_data.list;
    let is_id = |c: &&::exr::image::AnyChannel<::exr::image::FlatSamples>| {
        matches!(c.sample_data, ::exr::image::FlatSamples::U32(_))
    };
    let (ids, values): (Vec<_>, Vec<_>) = list.iter().partition(is_id);
    let pixels = w
        .checked_mul(h)
        .ok_or_else(|| Error::overflow("the flat image's size"))?;
    let room = |n: usize| {
        pixels
            .checked_mul(n)
            .ok_or_else(|| Error::overflow("the flat image's size"))
    };
    let (n, nid) = (values.len(), ids.len());
    let mut data = crate::alloc::filled(room(n)?, 0f32)?;
    for (k, c) in values.iter().enumerate() {
        for p in 0..pixels {
            data[p * n + k] = c.sample_data.value_by_flat_index(p).to_f32();
        }
    }
    let mut id_data = crate::alloc::filled(room(nid)?, 0u32)?;
    for (k, c) in ids.iter().enumerate() {
        if let ::exr::image::FlatSamples::U32(v) = &c.sample_data {
            for (p, &id) in v.iter().enumerate().take(pixels) {
                id_data[p * nid + k] = id;
            }
        }
    }
    let names = values.iter().map(|c| c.name.to_string()).collect();
    let id_names = ids.iter().map(|c| c.name.to_string()).collect();
    let flat = FlatImage::new(window, names, data)
        .map_err(|e| Error::new(e.kind(), format!("{name}: {e}")))?;
    Ok(flat.with_ids(id_names, id_data))
}

/// The header of the first flat part of the file at `path` (the part [`read_flat`] reads):
/// its windows, and the attributes an image made from it carries (a single-part file has no
/// part type; its header's `storage` is [`Storage::Flat`](super::Storage::Flat) all the same).
pub fn read_flat_header(path: impl AsRef<Path>) -> Result<super::PartHeader> {
    let path = path.as_ref();
    let name = path.display();
    let named = |e: Error| Error::new(e.kind(), format!("{name}: {}", e.message()));
    let io = |e: std::io::Error| Error::new(ErrorKind::Io, format!("{name}: {e}"));
    let mut file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    // A prefix of the file, longer until the headers end inside it.
    let mut want = len.min(1 << 16);
    let parsed = loop {
        let mut bytes = crate::alloc::filled(want as usize, 0u8)?;
        std::io::Read::read_exact(&mut file, &mut bytes).map_err(io)?;
        let parsed = if is_flat_file(&bytes) {
            super::header::read_flat_file_header(&bytes).map(|h| vec![h])
        } else {
            super::header::read_file_header(&bytes).map(|f| f.parts)
        };
        match parsed {
            Err(e) if want < len && e.message().contains("ends inside") => {
                let more = want.saturating_mul(4).min(len).min(crate::memory_limit());
                if more == want {
                    return Err(named(e));
                }
                want = more;
                std::io::Seek::rewind(&mut file).map_err(io)?;
            }
            other => break other.map_err(named)?,
        }
    };
    parsed
        .into_iter()
        .find(|p| p.storage == super::Storage::Flat)
        .ok_or_else(|| Error::invalid_argument(format!("{name}: the file has no flat part")))
}

/// One part of a flat file, as its header describes it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FlatHeader {
    /// The part's name, if it has one.
    pub name: Option<String>,
    /// Tiles rather than scanlines.
    pub tiled: bool,
    /// The compression, as OpenEXR names it in lower case (`none`, `rle`, `zips`, `zip`,
    /// `piz`, `pxr24`, `b44`, `b44a`, `dwaa`, `dwab`).
    pub compression: String,
    /// Channel names and types.
    pub channels: Vec<(String, SampleType)>,
    /// The data window.
    pub data_window: Window,
}

/// True for a single-part file whose version field has neither the deep nor the multipart
/// flag: a flat file, which the deep reader refuses.
pub fn is_flat_file(bytes: &[u8]) -> bool {
    let magic = [0x76, 0x2f, 0x31, 0x01];
    bytes.len() >= 8 && bytes[..4] == magic && bytes[5] & 0x18 == 0
}

/// The headers of the flat file in `bytes`.
pub fn read_flat_headers(bytes: &[u8]) -> Result<Vec<FlatHeader>> {
    let meta = ::exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
        .map_err(|e| Error::new(kind(&e), e.to_string()))?;
    let headers = meta.headers.iter().map(|h| {
        let compression = match format!("{:?}", h.compression).to_lowercase().as_str() {
            "uncompressed" => "none".to_string(),
            "zip1" => "zips".to_string(),
            "zip16" => "zip".to_string(),
            other => other.to_string(),
        };
        let channels = h
            .channels
            .list
            .iter()
            .map(|c| {
                let t = match c.sample_type {
                    ::exr::meta::attribute::SampleType::U32 => SampleType::Uint,
                    ::exr::meta::attribute::SampleType::F16 => SampleType::Half,
                    ::exr::meta::attribute::SampleType::F32 => SampleType::Float,
                };
                (c.name.to_string(), t)
            })
            .collect();
        let d = h.data_window();
        FlatHeader {
            name: h.own_attributes.layer_name.as_ref().map(|n| n.to_string()),
            tiled: h.blocks != ::exr::meta::BlockDescription::ScanLines,
            compression,
            channels,
            data_window: Window::new(
                d.position.x(),
                d.position.y(),
                d.position.x() + d.size.width() as i32 - 1,
                d.position.y() + d.size.height() as i32 - 1,
            ),
        }
    });
    Ok(headers.collect())
}

/// The error kind of an `exr` crate error.
fn kind(e: &::exr::error::Error) -> ErrorKind {
    match e {
        ::exr::error::Error::Io(_) => ErrorKind::Io,
        ::exr::error::Error::NotSupported(_) => ErrorKind::Unsupported,
        _ => ErrorKind::Format,
    }
}
