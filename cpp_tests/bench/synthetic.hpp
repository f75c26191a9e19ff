// Synthetic deep scenes generated in-process: n samples in every pixel, each pixel drawn from
// its own seeded generator (so any crop of rows is the same data as the full frame).
#pragma once

#include "deep.hpp"

#include <cstdint>
#include <string>

namespace bench::synthetic {

enum class Kind {
  /// Point samples at random depths in [1, 100).
  Points,
  /// Volumes of the inputs interleaved in depth, never overlapping: input i's sample j fills
  /// most of slot 2j + i of [1, 100).
  Interleaved,
  /// Volumes at random depths in [1, 100), 0.5 to 20 thick, overlapping each other.
  Overlapping,
};

const char* name(Kind kind);

/// Input `input` (0 or 1) of a two-input scene: `width`×`height` pixels of n samples each,
/// sorted by Z within a pixel (as renderers store them). Alphas are in (0, min(0.5, 4/n)],
/// colours premultiplied. Filled on `threads` threads.
Deep generate(Kind kind, uint32_t n, uint32_t width, uint32_t height, int input, unsigned threads);

}  // namespace bench::synthetic
