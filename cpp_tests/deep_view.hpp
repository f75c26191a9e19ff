// Per-pixel access to a deepcut image read back through the C API (counts and float
// channels), and the pixel classes the peer comparisons exclude.
#pragma once

#include <deepcut.hpp>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

struct DeepView {
  DeepcutWindow window{};
  std::vector<uint32_t> counts;
  std::vector<std::size_t> first;  // per pixel: index of its first sample
  std::map<std::string, std::vector<float>> channels;

  explicit DeepView(const deepcut::Image& image, const std::vector<std::string>& names = {"Z"})
      : window(image.window()), counts(image.sample_counts()), first(counts.size() + 1, 0) {
    for (std::size_t p = 0; p < counts.size(); ++p) first[p + 1] = first[p] + counts[p];
    for (const std::string& n : names) channels[n] = image.read_float(n);
  }

  bool contains(int x, int y) const {
    return x >= window.x_min && x <= window.x_max && y >= window.y_min && y <= window.y_max;
  }
  std::size_t pixel(int x, int y) const {
    return std::size_t(y - window.y_min) * deepcut::width(window) + std::size_t(x - window.x_min);
  }
  /// Channel `name` of the samples of pixel (x, y), in stored order (empty outside).
  std::vector<float> at(const std::string& name, int x, int y) const {
    if (!contains(x, y)) return {};
    const std::size_t p = pixel(x, y);
    const std::vector<float>& v = channels.at(name);
    return std::vector<float>(v.begin() + std::ptrdiff_t(first[p]), v.begin() + std::ptrdiff_t(first[p + 1]));
  }
  uint32_t count(int x, int y) const { return contains(x, y) ? counts[pixel(x, y)] : 0; }
};

/// Two samples at the same Z at (x, y), within one image or across the images.
inline bool coincident_z(const std::vector<const DeepView*>& images, int x, int y) {
  std::vector<float> z;
  for (const DeepView* v : images) {
    const std::vector<float> s = v->at("Z", x, y);
    z.insert(z.end(), s.begin(), s.end());
  }
  std::sort(z.begin(), z.end());
  return std::adjacent_find(z.begin(), z.end()) != z.end();
}

/// The samples at (x, y) are stored in non-decreasing Z.
inline bool sorted_z(const DeepView& v, int x, int y) {
  const std::vector<float> z = v.at("Z", x, y);
  return std::is_sorted(z.begin(), z.end());
}
