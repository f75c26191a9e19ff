// The peers' side of the benchmark: OpenImageIO ImageBufs and in-memory OpenEXR files made
// from bench::Deep, the peers' composites, and their results read back.
#pragma once

#include "deep.hpp"
#include "reference.hpp"

// OpenImageIO: imageio.h before deepdata.h.
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebuf.h>

#include <string>
#include <vector>

namespace bench::peer {

/// A deep ImageBuf of channels R, G, B, A, Z (, ZBack) holding `d`'s samples: FLOAT, but
/// R, G, B, A HALF when d.half_colour.
OIIO::ImageBuf to_oiio(const Deep& d);
/// `buf`, or OpenImageIO's error (from the call named `what`) as an exception.
OIIO::ImageBuf checked(OIIO::ImageBuf buf, const char* what);
/// A deep file read whole by OpenImageIO in its own channel types.
OIIO::ImageBuf read_oiio(const std::string& path);
/// OpenImageIO's flat result as RGBA.
Flat4 oiio_flat(const OIIO::ImageBuf& flat);
/// The samples of a deep ImageBuf at `pixels` only (every other pixel left empty).
Deep oiio_deep(const OIIO::ImageBuf& deep, const std::vector<reference::Pixel>& pixels);

/// `d` as the bytes of a deep scanline OpenEXR file, uncompressed or ZIPS (colours HALF when
/// d.half_colour, depths FLOAT), whose display window is `display` (NULL: the data window).
/// CompositeDeepScanLine wants one display window and reads the union of the data windows
/// from every source, so composited inputs are padded to one window first (pad_to).
std::string exr_memory(const Deep& d, const DeepcutWindow* display = nullptr, bool zips = false);
/// Imf::CompositeDeepScanLine over in-memory files (each opened from an in-memory stream
/// with `threads` threads), into a FLOAT RGBA frame buffer over the union of their windows.
Flat4 exr_composite(const std::vector<const std::string*>& files, int threads);
/// Reads every sample of an in-memory deep file into a FLOAT DeepFrameBuffer: OpenEXR's
/// decode alone, the part of a composite that is not compositing.
void exr_read_only(const std::string& bytes, int threads);

}  // namespace bench::peer
