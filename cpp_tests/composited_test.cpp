// The merge of Balls, Leaves and Trunks against composited.exr, the flat composite made in
// Nuke (sort + over, in input then stored order, rounded to half). Ground.exr, which covers
// rows 180 and below, is not in the data, so only rows 1-179 are a valid reference.
#include "deep_view.hpp"
#include "peers.hpp"
#include "scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace {

constexpr int kFirstRow = 1, kLastRow = 179;

struct Result {
  std::size_t pixels = 0, non_empty = 0, differing = 0, coincident = 0, differing_not_coincident = 0;
  double max_abs = 0;
};

// Compares deepcut's flat result with the stored halves, pixel by pixel, on rows 1-179.
Result compare(const deepcut::Flat& flat, const peers::Rgba<uint16_t>& ref,
               const std::vector<const DeepView*>& inputs) {
  Result r;
  const DeepcutWindow w = flat.window();
  const std::vector<float> ours[4] = {flat.read("R"), flat.read("G"), flat.read("B"), flat.read("A")};
  const int y0 = std::max(kFirstRow, ref.window.y_min), y1 = std::min(kLastRow, ref.window.y_max);
  for (int y = y0; y <= y1; ++y) {
    for (int x = ref.window.x_min; x <= ref.window.x_max; ++x) {
      ++r.pixels;
      bool any = false;
      for (const DeepView* v : inputs) any |= v->count(x, y) > 0;
      r.non_empty += any;
      const bool coincident = coincident_z(inputs, x, y);
      r.coincident += coincident;
      bool differs = false;
      for (int c = 0; c < 4; ++c) {
        const float mine = (x >= w.x_min && x <= w.x_max && y >= w.y_min && y <= w.y_max)
                               ? ours[c][std::size_t(y - w.y_min) * deepcut::width(w) + std::size_t(x - w.x_min)]
                               : 0.0f;
        const uint16_t theirs = ref.channel(c)[ref.index(x, y)];
        if (peers::half_bits(mine) != theirs) {
          differs = true;
          r.max_abs = std::max(r.max_abs, double(std::fabs(mine - peers::half_value(theirs))));
        }
      }
      r.differing += differs;
      r.differing_not_coincident += differs && !coincident;
    }
  }
  return r;
}

class Composited : public ::testing::Test {
 protected:
  void SetUp() override {
    REQUIRE_SCENE();
    REQUIRE_DATA(test_data::lowres("composited.exr"));
    images = scene::load();
    for (const deepcut::Image& i : images) views.emplace_back(i);
    for (const DeepView& v : views) inputs.push_back(&v);
    ref = peers::read_flat_half(test_data::lowres("composited.exr"));
  }

  std::array<deepcut::Image, 3> images;
  std::vector<DeepView> views;
  std::vector<const DeepView*> inputs;
  peers::Rgba<uint16_t> ref;
};

TEST_F(Composited, OrderedMergeReproducesItBitForBit) {
  ASSERT_EQ(ref.window.y_min, kFirstRow) << "composited.exr's data window changed";
  const DeepcutOptions ordered = scene::with_coincidence(DEEPCUT_COINCIDENCE_ORDERED);
  const deepcut::Flat flat = deepcut::merge_flat({images[0], images[1], images[2]}, ordered);
  const Result r = compare(flat, ref, inputs);
  std::cout << "[figures] composited.exr, ordered merge_flat, rows " << kFirstRow << "-" << kLastRow
            << ": " << r.pixels << " pixels compared (" << r.non_empty << " non-empty), "
            << r.differing << " differ after rounding to half, max abs difference " << r.max_abs
            << std::endl;
  EXPECT_EQ(r.differing, 0u);

  // The deep route (merge, then flatten) gives the same halves.
  const deepcut::Image merged = deepcut::merge({images[0], images[1], images[2]}, ordered);
  const Result d = compare(deepcut::flatten(merged, ordered), ref, inputs);
  std::cout << "[figures] composited.exr, ordered merge then flatten: " << d.differing
            << " pixels differ after rounding to half, max abs difference " << d.max_abs << std::endl;
  EXPECT_EQ(d.differing, 0u);
}

TEST_F(Composited, SymmetricMergeDiffersOnlyAtCoincidentSamples) {
  const deepcut::Flat flat = deepcut::merge_flat({images[0], images[1], images[2]});
  const Result r = compare(flat, ref, inputs);
  std::cout << "[figures] composited.exr, symmetric (default) merge_flat, rows " << kFirstRow << "-"
            << kLastRow << ": " << r.coincident << " of " << r.non_empty
            << " non-empty pixels have coincident-Z samples; " << r.differing
            << " pixels differ after rounding to half, max abs difference " << r.max_abs << std::endl;
  EXPECT_EQ(r.differing_not_coincident, 0u) << "pixels without coincident samples differ";
  EXPECT_LE(r.differing, r.coincident);
  // A symmetric policy must change something where samples coincide (else this test is moot).
  EXPECT_GT(r.differing, 0u);
}

}  // namespace
