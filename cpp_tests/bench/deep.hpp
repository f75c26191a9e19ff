// The benchmark's own plain deep and flat images: one float array per channel, so that every
// tool (deepcut, OpenImageIO, OpenEXR) and the oracle are fed from, and read back into, the
// same numbers.
#pragma once

#include <deepcut.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace bench {

/// A deep image over `window` (inclusive), samples pixel after pixel in stored order.
struct Deep {
  DeepcutWindow window{0, 0, -1, -1};
  std::vector<uint32_t> counts;
  std::vector<uint64_t> first;  // pixels + 1 entries: index of each pixel's first sample
  std::vector<float> r, g, b, a, z, zback;  // zback empty: point samples only
  bool half_colour = false;                 // R, G, B, A came from HALF channels

  std::size_t width() const { return deepcut::width(window); }
  std::size_t height() const { return deepcut::height(window); }
  std::size_t pixels() const { return counts.size(); }
  uint64_t samples() const { return first.empty() ? 0 : first.back(); }
  bool volumes() const { return !zback.empty(); }
  std::size_t channels() const { return volumes() ? 6 : 5; }
  /// Bytes of the samples as deepcut holds them (every float channel as f32).
  uint64_t sample_bytes() const { return samples() * channels() * 4; }
  /// Pixel index of (x, y), or -1 outside the window.
  int64_t index(int x, int y) const;
  /// Fills `first` from `counts`.
  void index_counts();
};

/// A flat RGBA result over `window`, row-major.
struct Flat4 {
  DeepcutWindow window{0, 0, -1, -1};
  std::vector<float> c[4];  // R, G, B, A

  /// Channel `k` at (x, y); 0 outside the window.
  float at(int k, int x, int y) const;
};

/// The first `pixels` pixels of `d` in row order, as a window: whole rows when there are at
/// least a row of them (rounded down), else part of the first row.
Deep crop(const Deep& d, std::size_t pixels);
/// The window crop(d, pixels) keeps.
DeepcutWindow crop_window(const DeepcutWindow& window, std::size_t pixels);

/// `d` over the larger `window` (which must contain d's), the new pixels empty.
Deep pad_to(const Deep& d, const DeepcutWindow& window);

/// A deepcut image of `d`'s samples: R, G, B, A as HALF channels when d.half_colour (else
/// FLOAT), Z and ZBack FLOAT.
deepcut::Image to_deepcut(const Deep& d);
Deep from_deepcut(const deepcut::Image& image);
Flat4 from_deepcut(const deepcut::Flat& flat);

}  // namespace bench
