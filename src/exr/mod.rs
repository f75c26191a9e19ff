//! Deep OpenEXR files: reading deep scanline and deep tiled parts (single or multipart; NONE,
//! RLE, ZIPS; HALF, FLOAT, UINT), whole or a block of rows at a time; writing deep scanline
//! and deep tiled files and flat scanline files (ZIP, or NONE, RLE, ZIPS, PIZ), one part or several, whole or a block
//! of rows at a time, with the attributes of an input header carried through.
//!
//! Hostile files give errors, never panics: every size is checked against the file length,
//! what the compression can unpack, and [`crate::memory_limit`]. Deep tiled parts are read at
//! level 0 only (mip/rip levels are skipped). Files are written whole or not at all, through a
//! temporary file and a rename ([`crate::output_file`]).

mod attribute_value;
mod blocks;
mod bytes;
mod chunk;
mod compression;
mod encode;
mod flat;
mod flat_read;
mod header;
mod id_manifest;
mod manifests;
mod read;
mod stream_read;
mod stream_write;
mod subpixel;
mod tiles;
mod transform;
mod values;
mod write;
mod zlib;

pub use attribute_value::AttributeValue;
pub use blocks::{plan_blocks, plan_costed_blocks, read_block, DEFAULT_BLOCK_BYTES};
pub use compression::Compression;
pub use flat::{
    write_flat, write_flat_to_vec, write_flat_to_vec_with, write_flat_with, FlatCompression,
    FlatType, FlatWriteOptions,
};
pub use flat_read::{is_flat_file, read_flat, read_flat_header, read_flat_headers, FlatHeader};
pub use header::{
    Attribute, ChannelInfo, DeepImageState, LevelMode, LineOrder, PartHeader, Storage,
    TileDescription,
};
pub use id_manifest::{IdEntry, IdGroup, IdManifest, ID_MANIFEST_ATTRIBUTE, ID_MANIFEST_TYPE};
pub use manifests::OBJECT_ID_ATTRIBUTE;
pub(crate) use read::read_bytes;
pub use read::{
    read_deep, read_deep_bytes, read_deep_file, read_deep_file_bytes, read_deep_part,
    read_deep_part_bytes, read_headers, DeepFile, DeepPart, PartSelector,
};
pub use stream_read::{read_part_headers, DeepReader};
pub use stream_write::{DeepPartSpec, DeepWriter, FlatPartSpec, FlatWriter};
pub use write::{
    write_deep, write_deep_part, write_deep_part_to_vec, write_deep_to_vec, Carried, WriteOptions,
};
