#include "deep.hpp"

#include <Imath/half.h>

#include <algorithm>

namespace bench {

int64_t Deep::index(int x, int y) const {
  if (x < window.x_min || x > window.x_max || y < window.y_min || y > window.y_max) return -1;
  return int64_t(y - window.y_min) * int64_t(width()) + int64_t(x - window.x_min);
}

void Deep::index_counts() {
  first.assign(counts.size() + 1, 0);
  for (std::size_t p = 0; p < counts.size(); ++p) first[p + 1] = first[p] + counts[p];
}

float Flat4::at(int k, int x, int y) const {
  if (x < window.x_min || x > window.x_max || y < window.y_min || y > window.y_max) return 0.0f;
  return c[k][std::size_t(y - window.y_min) * deepcut::width(window) + std::size_t(x - window.x_min)];
}

DeepcutWindow crop_window(const DeepcutWindow& window, std::size_t pixels) {
  const std::size_t width = deepcut::width(window), height = deepcut::height(window);
  DeepcutWindow w = window;
  if (pixels < width) {
    w.x_max = window.x_min + int32_t(std::max<std::size_t>(1, pixels)) - 1;
    w.y_max = window.y_min;
  } else {
    w.y_max = window.y_min + int32_t(std::min(height, pixels / width)) - 1;
  }
  return w;
}

Deep crop(const Deep& d, std::size_t pixels) {
  Deep out;
  out.window = crop_window(d.window, pixels);
  out.half_colour = d.half_colour;
  const bool volumes = d.volumes();
  for (int y = out.window.y_min; y <= out.window.y_max; ++y) {
    const std::size_t p0 = std::size_t(d.index(out.window.x_min, y)), p1 = p0 + out.width();
    out.counts.insert(out.counts.end(), d.counts.begin() + std::ptrdiff_t(p0), d.counts.begin() + std::ptrdiff_t(p1));
    const auto s0 = std::ptrdiff_t(d.first[p0]), s1 = std::ptrdiff_t(d.first[p1]);
    out.r.insert(out.r.end(), d.r.begin() + s0, d.r.begin() + s1);
    out.g.insert(out.g.end(), d.g.begin() + s0, d.g.begin() + s1);
    out.b.insert(out.b.end(), d.b.begin() + s0, d.b.begin() + s1);
    out.a.insert(out.a.end(), d.a.begin() + s0, d.a.begin() + s1);
    out.z.insert(out.z.end(), d.z.begin() + s0, d.z.begin() + s1);
    if (volumes) out.zback.insert(out.zback.end(), d.zback.begin() + s0, d.zback.begin() + s1);
  }
  out.index_counts();
  return out;
}

Deep pad_to(const Deep& d, const DeepcutWindow& window) {
  Deep out = d;
  out.window = window;
  out.counts.assign(deepcut::pixel_count(window), 0);
  for (int y = d.window.y_min; y <= d.window.y_max; ++y) {
    for (int x = d.window.x_min; x <= d.window.x_max; ++x) {
      out.counts[std::size_t(out.index(x, y))] = d.counts[std::size_t(d.index(x, y))];
    }
  }
  out.index_counts();
  return out;
}

deepcut::Image to_deepcut(const Deep& d) {
  // Half colours go over as HALF channels, as a loader hands over a file's.
  const std::vector<float>* colour[4] = {&d.r, &d.g, &d.b, &d.a};
  const char* names[4] = {"R", "G", "B", "A"};
  std::vector<Imath::half> halves[4];
  std::vector<DeepcutChannel> ch;
  for (int k = 0; k < 4; ++k) {
    if (d.half_colour) {
      halves[k].assign(colour[k]->begin(), colour[k]->end());
      ch.push_back(deepcut::contiguous_channel(names[k], DEEPCUT_TYPE_HALF, halves[k].data()));
    } else {
      ch.push_back(deepcut::contiguous_channel(names[k], DEEPCUT_TYPE_FLOAT, colour[k]->data()));
    }
  }
  ch.push_back(deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, d.z.data()));
  if (d.volumes()) ch.push_back(deepcut::contiguous_channel("ZBack", DEEPCUT_TYPE_FLOAT, d.zback.data()));
  DeepcutImageDesc desc{};
  desc.window = d.window;
  desc.counts = d.counts.data();
  desc.channels = ch.data();
  desc.channel_count = ch.size();
  return deepcut::Image::create(desc);
}

Deep from_deepcut(const deepcut::Image& image) {
  Deep d;
  d.window = image.window();
  d.counts = image.sample_counts();
  d.index_counts();
  bool zback = false;
  for (const deepcut::ChannelInfo& c : image.channels()) {
    zback |= c.name == "ZBack";
    d.half_colour |= c.name == "R" && c.type == DEEPCUT_TYPE_HALF;
  }
  d.r = image.read_float("R");
  d.g = image.read_float("G");
  d.b = image.read_float("B");
  d.a = image.read_float("A");
  d.z = image.read_float("Z");
  if (zback) d.zback = image.read_float("ZBack");
  return d;
}

Flat4 from_deepcut(const deepcut::Flat& flat) {
  Flat4 f;
  f.window = flat.window();
  const char* names[4] = {"R", "G", "B", "A"};
  for (int k = 0; k < 4; ++k) f.c[k] = flat.read(names[k]);
  return f;
}

}  // namespace bench
