// deepcut::flatten_into and friends (the C++ wrapper over deepcut_flatten_into): a flat result
// written into the caller's own memory, interleaved, planar or as halves, over the image's
// window and a larger one, holds deepcut::flatten's values bit for bit (halves: rounded to
// nearest even, Imath's rounding); bad targets throw.
#include "loaders.hpp"
#include "peers.hpp"
#include "test_data.hpp"
#include "tiny_image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

uint32_t bits(float f) {
  uint32_t u = 0;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

/// The planes of every channel of `flat`, in its order.
std::vector<std::vector<float>> planes(const deepcut::Flat& flat) {
  std::vector<std::vector<float>> out;
  for (const std::string& n : flat.channel_names()) out.push_back(flat.read(n));
  return out;
}

TEST(FlatInto, InterleavedPlanarAndHalfHoldTheFlatten) {
  const std::string path = test_data::lowres("Balls.exr");
  REQUIRE_DATA(path);
  const deepcut::Image img = loaders::load_openexr(path);
  const deepcut::Flat flat = deepcut::flatten(img);
  const std::vector<std::string> names = flat.channel_names();
  const std::vector<std::vector<float>> want = planes(flat);
  const DeepcutWindow w = flat.window();
  const std::size_t n = names.size(), pixels = deepcut::pixel_count(w);

  std::vector<float> interleaved(pixels * n, -1.0f);
  deepcut::FlatTarget t;
  t.window = w;
  t.data = interleaved.data();
  t.channels = names;
  deepcut::flatten_into(img, t);

  std::vector<float> planar(pixels * n, -1.0f);
  t.data = planar.data();
  t.x_stride = sizeof(float);
  t.y_stride = std::ptrdiff_t(deepcut::width(w) * sizeof(float));
  for (std::size_t c = 0; c < n; ++c) t.offsets.push_back(std::ptrdiff_t(c * pixels * sizeof(float)));
  deepcut::flatten_into(img, t);

  std::vector<uint16_t> halves(pixels * n, 0);
  deepcut::FlatTarget h;
  h.window = w;
  h.data = halves.data();
  h.type = DEEPCUT_TYPE_HALF;
  h.channels = names;
  deepcut::flatten_into(img, h);

  std::size_t bad = 0;
  for (std::size_t p = 0; p < pixels; ++p) {
    for (std::size_t c = 0; c < n; ++c) {
      bad += bits(interleaved[p * n + c]) != bits(want[c][p]);
      bad += bits(planar[c * pixels + p]) != bits(want[c][p]);
      bad += halves[p * n + c] != peers::half_bits(want[c][p]);
    }
  }
  EXPECT_EQ(bad, 0u);
}

TEST(FlatInto, ALargerWindowIsEmptyOutsideAndKeptWhereAsked) {
  const std::string b = test_data::lowres("Balls.exr"), l = test_data::lowres("Leaves.exr");
  REQUIRE_DATA(b, l);
  const deepcut::Image balls = loaders::load_openexr(b), leaves = loaders::load_openexr(l);
  const deepcut::Flat flat = deepcut::merge_flat({balls, leaves});
  const std::vector<std::string> names = flat.channel_names();
  EXPECT_EQ(names, deepcut::composite_channels({{balls, DEEPCUT_PART_ELEMENT},
                                                {leaves, DEEPCUT_PART_ELEMENT}}));
  const std::vector<std::vector<float>> want = planes(flat);
  const DeepcutWindow w = flat.window();
  const DeepcutWindow big{w.x_min - 7, w.y_min - 3, w.x_max + 5, w.y_max + 9};
  const std::size_t n = names.size(), width = deepcut::width(big);
  const float sentinel = 0.125f;
  const float inf = std::numeric_limits<float>::infinity();
  // Which pixels have samples (in either input, on the merged window).
  std::vector<bool> has(deepcut::pixel_count(w), false);
  for (const deepcut::Image* img : {&balls, &leaves}) {
    const DeepcutWindow iw = img->window();
    const std::vector<uint32_t> counts = img->sample_counts();
    for (std::size_t i = 0; i < counts.size(); ++i) {
      const int x = iw.x_min + int(i % deepcut::width(iw)), y = iw.y_min + int(i / deepcut::width(iw));
      if (counts[i]) has[std::size_t(y - w.y_min) * deepcut::width(w) + std::size_t(x - w.x_min)] = true;
    }
  }
  for (const bool keep : {false, true}) {
    std::vector<float> buf(deepcut::pixel_count(big) * n, sentinel);
    deepcut::FlatTarget t;
    t.window = big;
    t.data = buf.data();
    t.channels = names;
    t.keep_empty = keep;
    deepcut::merge_flat_into({balls, leaves}, t);
    std::size_t bad = 0;
    for (int y = big.y_min; y <= big.y_max; ++y) {
      for (int x = big.x_min; x <= big.x_max; ++x) {
        const bool inside = x >= w.x_min && x <= w.x_max && y >= w.y_min && y <= w.y_max;
        const std::size_t p = inside ? std::size_t(y - w.y_min) * deepcut::width(w) + std::size_t(x - w.x_min) : 0;
        for (std::size_t c = 0; c < n; ++c) {
          float expect = inside ? want[c][p] : (names[c] == "Z" ? inf : 0.0f);
          if (keep && !(inside && has[p])) expect = sentinel;
          const float got = buf[(std::size_t(y - big.y_min) * width + std::size_t(x - big.x_min)) * n + c];
          bad += bits(got) != bits(expect);
        }
      }
    }
    EXPECT_EQ(bad, 0u) << "keep_empty " << keep;
  }
}

TEST(FlatInto, BadTargetsThrow) {
  TinyImage tiny;
  const deepcut::Image img = tiny.image();
  std::vector<float> buf(10, 0.0f);
  deepcut::FlatTarget t;
  t.window = DeepcutWindow{0, 0, 1, 0};
  t.data = buf.data();
  t.channels = {"R", "A"};
  t.offsets = {0};
  EXPECT_THROW(deepcut::flatten_into(img, t), deepcut::Error);
  t.offsets = {0, 4};
  t.x_stride = 4;  // two pixels of two channels one value apart: they overlap
  try {
    deepcut::flatten_into(img, t);
    FAIL() << "overlapping pixels accepted";
  } catch (const deepcut::Error& e) {
    EXPECT_EQ(e.status(), DEEPCUT_STATUS_INVALID_ARGUMENT);
  }
  t.x_stride = 8;
  deepcut::cutout_into(img, {}, t);
  EXPECT_EQ(buf[1], 1.0f);   // pixel 0: alpha .5 over opaque
  EXPECT_EQ(buf[3], 0.25f);  // pixel 1
}

}  // namespace
