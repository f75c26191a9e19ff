// Deep scanline EXR files into deepcut images, through OpenEXR and through OpenImageIO. Each
// channel keeps its file type (HALF stays HALF).
#pragma once

#include <deepcut.hpp>

#include <string>

namespace loaders {

/// Imf::DeepScanLineInputFile into a DeepFrameBuffer whose per-pixel pointers point into one
/// contiguous allocation per channel, handed over with DEEPCUT_LAYOUT_PER_PIXEL.
deepcut::Image load_openexr(const std::string& path);

enum class OiioLayout {
  /// DeepData's interleaved samples as one strided array per channel (CONTIGUOUS).
  Contiguous,
  /// A table of DeepData::data_ptr(pixel, channel, 0) pointers (PER_PIXEL).
  PerPixel,
};

/// ImageInput::read_native_deep_image into an OIIO::DeepData, handed over in `layout`.
deepcut::Image load_oiio(const std::string& path, OiioLayout layout = OiioLayout::Contiguous);

}  // namespace loaders
