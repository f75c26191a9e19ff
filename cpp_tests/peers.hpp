// What the peers compute: OpenEXR's CompositeDeepScanLine and OpenImageIO's flatten of a deep
// file, a flat RGBA file as stored (half), and half rounding for comparisons.
#pragma once

#include <deepcut.h>

#include <cstdint>
#include <string>
#include <vector>

namespace peers {

/// A flat RGBA image over `window`, row-major.
template <class T>
struct Rgba {
  DeepcutWindow window{};
  std::vector<T> R, G, B, A;

  bool contains(int x, int y) const {
    return x >= window.x_min && x <= window.x_max && y >= window.y_min && y <= window.y_max;
  }
  std::size_t index(int x, int y) const {
    return std::size_t(y - window.y_min) * std::size_t(window.x_max - window.x_min + 1) +
           std::size_t(x - window.x_min);
  }
  const std::vector<T>& channel(int c) const { return c == 0 ? R : c == 1 ? G : c == 2 ? B : A; }
};

/// Imf::CompositeDeepScanLine over the one file, into a FLOAT frame buffer.
Rgba<float> openexr_flatten(const std::string& path);
/// OIIO::ImageBufAlgo::flatten of the file, read back as float.
Rgba<float> oiio_flatten(const std::string& path);
/// A flat RGBA file read with Imf::RgbaInputFile: the stored half bits.
Rgba<uint16_t> read_flat_half(const std::string& path);

/// IEEE half bits of `f`, rounded to nearest even (Imath).
uint16_t half_bits(float f);
float half_value(uint16_t bits);
/// How many representable halfs lie between half(a) and half(b) (0: equal after rounding).
int half_ulps(float a, float b);

}  // namespace peers
