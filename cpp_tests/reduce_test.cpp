// Cull, drop and consolidate through the C ABI and the C++ wrapper: what they keep, what they
// report, and that bad settings are refused.
#include "tiny_image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

TEST(Reduce, CullAtOneDropsOnlyWhatIsHidden) {
  // Pixel 0: red .5 in front of opaque blue, nothing behind; culling at 1 keeps both.
  TinyImage tiny;
  auto r = deepcut::cull(tiny.image(), 1.0);
  EXPECT_EQ(r.report.samples_in, 3u);
  EXPECT_EQ(r.report.samples_out, 3u);
  EXPECT_EQ(r.report.max_error, 0.0);
}

TEST(Reduce, CullAtAHalfReportsWhatIsBehind) {
  // Pixel 0 reaches alpha .5 at its first sample: the opaque blue behind goes, and it added
  // .5 of blue and .5 of alpha to the flat pixel.
  TinyImage tiny;
  auto r = deepcut::cull(tiny.image(), 0.5);
  EXPECT_EQ(r.report.samples_out, 2u);
  EXPECT_NEAR(r.report.max_error, 0.5, 1e-12);  // f64 sums of two terms
}

TEST(Reduce, DropAndConsolidateReport) {
  TinyImage tiny;
  // Green at .25 is the only sample below .3.
  auto d = deepcut::drop_transparent(tiny.image(), 0.3);
  EXPECT_EQ(d.report.samples_out, 2u);
  EXPECT_GE(d.report.max_error, 0.25);
  // Red at 1 and blue at 2 are 1 apart: a tolerance of 1 keeps them apart, 1.5 joins them.
  EXPECT_EQ(deepcut::consolidate(tiny.image(), 1.0, 1.0).report.samples_out, 3u);
  EXPECT_EQ(deepcut::consolidate(tiny.image(), 1.5, 1.0).report.samples_out, 2u);
}

TEST(Reduce, BadSettingsAreInvalidArguments) {
  TinyImage tiny;
  deepcut::Image img = tiny.image();
  DeepcutOptions o = deepcut::default_options();
  DeepcutImage* out = nullptr;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double t : {nan, -0.5, 1.5}) {
    EXPECT_EQ(deepcut_cull(img.get(), &o, t, &out, nullptr), DEEPCUT_STATUS_INVALID_ARGUMENT);
    EXPECT_EQ(deepcut_drop_transparent(img.get(), &o, t, &out, nullptr),
              DEEPCUT_STATUS_INVALID_ARGUMENT);
    EXPECT_EQ(deepcut_consolidate(img.get(), &o, 0.1, t, &out, nullptr),
              DEEPCUT_STATUS_INVALID_ARGUMENT);
  }
  EXPECT_EQ(deepcut_consolidate(img.get(), &o, nan, 1.0, &out, nullptr),
            DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_EQ(out, nullptr);
  // The report may be NULL; the output may not.
  EXPECT_EQ(deepcut_cull(img.get(), &o, 1.0, &out, nullptr), DEEPCUT_STATUS_OK);
  deepcut_image_free(out);
  EXPECT_NE(deepcut_cull(img.get(), &o, 1.0, nullptr, nullptr), DEEPCUT_STATUS_OK);
}

}  // namespace
