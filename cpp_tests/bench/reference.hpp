// The oracle: a straightforward long-double composite written from the formulas, independent
// of deepcut's code, evaluated on a fixed random subset of pixels.
//
// Per pixel: every sample of every input is its own layer. Split at every boundary (each Z,
// each ZBack), walk front to back. A span [d0, d1) covered by exponential volumes i (density
// σ_i = -log(1 - α_i)/(ZBack_i - Z_i)) absorbs α = 1 - e^{-Σσ·w}, w = d1 - d0, and emits
// Σ (c_i σ_i/α_i) · α/Σσ (the limit w·Σ c_i/(ZBack_i - Z_i) when Σσ = 0). Point samples at
// one depth come before the span that starts there; when several coincide they are combined
// by the coincidence policy:
//   Symmetric: OpenEXR's merge formula, u_k = -log(1 - α_k), α = 1 - e^{-Σu},
//              colour Σ (c_k u_k/α_k) · α/Σu; opaque samples share equally;
//   Ordered:   over in input order, then stored order (CompositeDeepScanLine, Nuke).
#pragma once

#include "deep.hpp"

#include <cstdint>
#include <vector>

namespace bench::reference {

enum class Policy { Symmetric, Ordered };

struct Rgba {
  long double v[4] = {0, 0, 0, 0};
};

/// The flat composite at (x, y) of every input seen, or, with `seen` ≥ 0, of input `seen`
/// alone seen and the others only holding out (its cutout).
Rgba composite(const std::vector<const Deep*>& inputs, int x, int y, Policy policy, int seen = -1);

struct Pixel {
  int x, y;
};

/// `count` distinct pixels of `window` drawn by a fixed generator (all of them if fewer).
std::vector<Pixel> pick_pixels(const DeepcutWindow& window, std::size_t count, uint64_t seed);

/// composite() at every pixel of `pixels`.
std::vector<Rgba> expected(const std::vector<const Deep*>& inputs, const std::vector<Pixel>& pixels,
                           Policy policy, int seen = -1);

/// Max and RMS of |got - expected| over R, G, B, A of every pixel.
struct Error {
  double max = 0, rms = 0;
};

Error flat_error(const Flat4& got, const std::vector<Pixel>& pixels, const std::vector<Rgba>& want);
/// A deep result's error: the oracle's flatten of it against the expected composite.
Error deep_error(const Deep& got, const std::vector<Pixel>& pixels, const std::vector<Rgba>& want,
                 Policy policy);

}  // namespace bench::reference
