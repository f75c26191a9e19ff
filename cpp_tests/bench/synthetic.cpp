#include "synthetic.hpp"

#include <algorithm>
#include <array>
#include <thread>
#include <vector>

namespace bench::synthetic {

namespace {

// SplitMix64: a small, well-mixed generator, seeded per pixel.
struct Random {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }
};

struct Sample {
  float r, g, b, a, z, zback;
};

void fill_pixel(Kind kind, uint32_t n, int input, Random& rng, std::vector<Sample>& out) {
  out.clear();
  const double alpha_max = std::min(0.5, 4.0 / double(n));
  const double slot = 99.0 / (2.0 * double(n));
  for (uint32_t j = 0; j < n; ++j) {
    Sample s{};
    s.a = float(alpha_max * (0.1 + 0.9 * rng.uniform()));
    s.r = float(s.a * rng.uniform());
    s.g = float(s.a * rng.uniform());
    s.b = float(s.a * rng.uniform());
    switch (kind) {
      case Kind::Points:
        s.z = float(1.0 + 99.0 * rng.uniform());
        s.zback = s.z;
        break;
      case Kind::Interleaved:
        s.z = float(1.0 + double(2 * j + uint32_t(input)) * slot);
        s.zback = float(1.0 + (double(2 * j + uint32_t(input)) + 0.8) * slot);
        break;
      case Kind::Overlapping:
        s.z = float(1.0 + 99.0 * rng.uniform());
        s.zback = float(double(s.z) + 0.5 + 19.5 * rng.uniform());
        break;
    }
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](const Sample& a, const Sample& b) { return a.z < b.z; });
}

}  // namespace

const char* name(Kind kind) {
  switch (kind) {
    case Kind::Points: return "points";
    case Kind::Interleaved: return "interleaved volumes";
    default: return "overlapping volumes";
  }
}

Deep generate(Kind kind, uint32_t n, uint32_t width, uint32_t height, int input, unsigned threads) {
  Deep d;
  d.window = DeepcutWindow{0, 0, int32_t(width) - 1, int32_t(height) - 1};
  d.counts.assign(std::size_t(width) * height, n);
  d.index_counts();
  const std::size_t total = d.samples();
  for (std::vector<float>* v : {&d.r, &d.g, &d.b, &d.a, &d.z}) v->resize(total);
  if (kind != Kind::Points) d.zback.resize(total);

  auto rows = [&](uint32_t y0, uint32_t y1) {
    std::vector<Sample> pixel;
    for (uint32_t y = y0; y < y1; ++y) {
      for (uint32_t x = 0; x < width; ++x) {
        const uint64_t p = uint64_t(y) * width + x;
        Random rng{(uint64_t(input + 1) << 56) ^ (uint64_t(kind) << 48) ^ (uint64_t(n) << 36) ^ p};
        fill_pixel(kind, n, input, rng, pixel);
        std::size_t at = std::size_t(d.first[p]);
        for (const Sample& s : pixel) {
          d.r[at] = s.r;
          d.g[at] = s.g;
          d.b[at] = s.b;
          d.a[at] = s.a;
          d.z[at] = s.z;
          if (!d.zback.empty()) d.zback[at] = s.zback;
          ++at;
        }
      }
    }
  };
  threads = std::max(1u, std::min(threads, height));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) {
    pool.emplace_back(rows, uint32_t(uint64_t(height) * t / threads), uint32_t(uint64_t(height) * (t + 1) / threads));
  }
  for (std::thread& t : pool) t.join();
  return d;
}

}  // namespace bench::synthetic
