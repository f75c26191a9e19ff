// Volume samples (ZBack > Z) under the default exponential model, through the C++ API, on the
// case OpenEXR's CompositeDeepScanLine gets wrong: a red volume [1, 3) and a
// green volume [2, 4), each alpha .5, in two images.
#include <deepcut.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

deepcut::Image volume(float z, float zback, float alpha, float r, float g) {
  const uint32_t count = 1;
  const float b = 0;
  const DeepcutChannel channels[6] = {
      deepcut::contiguous_channel("R", DEEPCUT_TYPE_FLOAT, &r),
      deepcut::contiguous_channel("G", DEEPCUT_TYPE_FLOAT, &g),
      deepcut::contiguous_channel("B", DEEPCUT_TYPE_FLOAT, &b),
      deepcut::contiguous_channel("A", DEEPCUT_TYPE_FLOAT, &alpha),
      deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, &z),
      deepcut::contiguous_channel("ZBack", DEEPCUT_TYPE_FLOAT, &zback),
  };
  DeepcutImageDesc d{};
  d.window = DeepcutWindow{0, 0, 0, 0};
  d.counts = &count;
  d.channels = channels;
  d.channel_count = 6;
  return deepcut::Image::create(d);
}

TEST(Volumes, OverlappingExponentialVolumesMergeExactly) {
  const deepcut::Image red = volume(1, 3, 0.5f, 0.5f, 0), green = volume(2, 4, 0.5f, 0, 0.5f);
  // Exact: with s = sqrt(1/2), red absorbs 1 - s on [1, 2) and half of s/2 on [2, 3); green
  // the other half there and (s/2)(1 - s) on [3, 4). R = 1 - 3s/4, G = 3s/4 - 1/4, A = 3/4.
  const double s = std::sqrt(0.5);
  const double R = 1 - 0.75 * s, G = 0.75 * s - 0.25;
  // Float results of a double computation: a few float ulps.
  const double tol = 4 * 1.2e-7;
  const deepcut::Flat merged = deepcut::merge_flat({red, green});
  EXPECT_NEAR(merged.read("R")[0], R, tol);
  EXPECT_NEAR(merged.read("G")[0], G, tol);
  EXPECT_NEAR(merged.read("A")[0], 0.75, tol);
  // The deep route agrees, and the cutouts add up to the merge.
  const deepcut::Flat via_deep = deepcut::flatten(deepcut::merge({red, green}));
  const deepcut::Flat rg = deepcut::cutout(red, {green}), gr = deepcut::cutout(green, {red});
  for (const char* c : {"R", "G", "A"}) {
    EXPECT_NEAR(via_deep.read(c)[0], merged.read(c)[0], tol) << c;
    EXPECT_NEAR(rg.read(c)[0] + gr.read(c)[0], merged.read(c)[0], tol) << c;
  }
  std::cout << "[figures] volumes red [1,3) + green [2,4), alpha .5 each: R " << merged.read("R")[0] << " G "
            << merged.read("G")[0] << " (exact " << R << ", " << G << ")" << std::endl;
}

}  // namespace
