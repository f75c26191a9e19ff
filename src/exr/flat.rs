//! Flat EXR output of flattened results through the exr crate's ordinary writer.

use crate::error::{Error, ErrorKind, Result};
use crate::flat::FlatImage;
use ::exr::prelude::{
    AnyChannel, AnyChannels, Compression, Encoding, FlatSamples, Image, Layer, LayerAttributes,
    LineOrder, Vec2, WritableImage,
};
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

/// Writes `image` to `path` as a flat scanline EXR (ZIP compression).
pub fn write_flat(path: impl AsRef<Path>, image: &FlatImage, ty: FlatType) -> Result<()> {
    let path = path.as_ref();
    let bytes = write_flat_to_vec(image, ty)?;
    std::fs::write(path, bytes)
        .map_err(|e| Error::new(ErrorKind::Io, format!("{}: {e}", path.display())))
}

/// The bytes of `image` as a flat scanline EXR (ZIP compression).
pub fn write_flat_to_vec(image: &FlatImage, ty: FlatType) -> Result<Vec<u8>> {
    let w = image.window();
    if w.is_empty() || image.channel_names().is_empty() {
        return Err(Error::invalid_argument(
            "a flat EXR needs a non-empty window and at least one channel",
        ));
    }
    let n = image.channel_names().len();
    let data = image.data();
    let channels = image
        .channel_names()
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let values = data.iter().skip(c).step_by(n).copied();
            let samples = match ty {
                FlatType::Half => FlatSamples::F16(values.map(half::f16::from_f32).collect()),
                FlatType::Float => FlatSamples::F32(values.collect()),
            };
            AnyChannel::new(name.as_str(), samples)
        })
        .collect();
    let attributes = LayerAttributes {
        layer_position: Vec2(w.x_min, w.y_min),
        ..LayerAttributes::default()
    };
    let encoding = Encoding {
        compression: Compression::ZIP16,
        blocks: ::exr::image::Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let layer = Layer::new(
        (w.width(), w.height()),
        attributes,
        encoding,
        AnyChannels::sort(channels),
    );
    let mut out = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer)
        .write()
        .non_parallel()
        .to_buffered(&mut out)
        .map_err(|e| Error::new(ErrorKind::Io, format!("cannot write the flat EXR: {e}")))?;
    Ok(out.into_inner())
}
