// deepcut's flatten of each scene file against OpenEXR's CompositeDeepScanLine and
// OpenImageIO's ImageBufAlgo::flatten, on the pixels where their semantics agree.
//
// Where they do not agree, pixels are excluded and counted: both peers composite one source
// in stored order (OpenEXR sorts only when several sources meet), so a pixel whose samples
// are not stored front to back, or which holds two samples at the same Z (deepcut's default
// coincidence policy is symmetric, the peers' is stored order), is not comparable.
//
// Tolerance, two checks. (1) After rounding to half, the results are equal or 1 half ulp
// apart: the inputs are half, deepcut accumulates in double and rounds once to float, the peers
// work in float; both are within a few float ulps of the exact value, far below a half ulp
// (2^-11 relative), so their halves differ only where the exact value lies within those few
// float ulps of a half rounding boundary, and then by one half ulp. (2) In float: each over
// step of a peer rounds at most twice (product and sum, 1/2 ulp each) and deepcut rounds once,
// so with n samples they differ by at most n ulps of the largest magnitude, taken as
// max(1, |value|) (colours and alphas here are at most about 1).
#include "deep_view.hpp"
#include "loaders.hpp"
#include "peers.hpp"
#include "test_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace {

struct Comparison {
  const char* peer;
  std::size_t compared = 0, one_ulp = 0, failures = 0;
  double max_abs = 0;

  void add(float ours, float theirs, uint32_t samples, int x, int y, int c) {
    const double d = std::fabs(double(ours) - double(theirs));
    max_abs = std::max(max_abs, d);
    const int u = peers::half_ulps(ours, theirs);
    one_ulp += (u == 1);
    const double ulp = FLT_EPSILON * std::max({1.0f, std::fabs(ours), std::fabs(theirs)});
    const bool ok = u <= 1 && d <= std::max(1u, samples) * ulp;
    if (!ok && ++failures <= 10) {
      ADD_FAILURE() << peer << ", pixel " << x << "," << y << " channel " << "RGBA"[c] << " (" << samples
                    << " samples): deepcut " << ours << ", " << peer << " " << theirs << ", " << u
                    << " half ulps apart";
    }
  }
};

class FlattenVsPeers : public ::testing::TestWithParam<const char*> {};

TEST_P(FlattenVsPeers, AgreesWhereTheSemanticsAgree) {
  const std::string path = test_data::lowres(GetParam());
  REQUIRE_DATA(path);
  const deepcut::Image image = loaders::load_openexr(path);
  const DeepView deep(image);
  const deepcut::Flat flat = deepcut::flatten(image);
  const DeepcutWindow w = flat.window();
  const std::vector<float> ours[4] = {flat.read("R"), flat.read("G"), flat.read("B"), flat.read("A")};
  const peers::Rgba<float> exr = peers::openexr_flatten(path);
  const peers::Rgba<float> oiio = peers::oiio_flatten(path);

  const DeepcutWindow dw = deep.window;
  ASSERT_TRUE(w.x_min == dw.x_min && w.y_min == dw.y_min && w.x_max == dw.x_max && w.y_max == dw.y_max);

  Comparison vs_exr{"OpenEXR"}, vs_oiio{"OpenImageIO"};
  std::size_t pixels = 0, coincident = 0, unsorted = 0, empty = 0;
  for (int y = w.y_min; y <= w.y_max; ++y) {
    for (int x = w.x_min; x <= w.x_max; ++x) {
      ++pixels;
      if (deep.count(x, y) == 0) ++empty;
      if (coincident_z({&deep}, x, y)) {
        ++coincident;
        continue;
      }
      if (!sorted_z(deep, x, y)) {
        ++unsorted;
        continue;
      }
      ASSERT_TRUE(exr.contains(x, y) && oiio.contains(x, y)) << x << "," << y;
      const std::size_t i = deep.pixel(x, y), ie = exr.index(x, y), io = oiio.index(x, y);
      const uint32_t n = deep.count(x, y);
      for (int c = 0; c < 4; ++c) {
        vs_exr.add(ours[c][i], exr.channel(c)[ie], n, x, y, c);
        vs_oiio.add(ours[c][i], oiio.channel(c)[io], n, x, y, c);
      }
      ++vs_exr.compared;
    }
  }
  EXPECT_EQ(vs_exr.failures, 0u) << "channel values out of tolerance vs OpenEXR";
  EXPECT_EQ(vs_oiio.failures, 0u) << "channel values out of tolerance vs OpenImageIO";
  std::cout << "[figures] flatten " << GetParam() << ": " << vs_exr.compared << " of " << pixels
            << " pixels compared (" << pixels - empty << " non-empty); excluded " << coincident
            << " with coincident Z, " << unsorted << " unsorted; max |deepcut - OpenEXR| "
            << vs_exr.max_abs << " (" << vs_exr.one_ulp << " channel values 1 half ulp apart), "
            << "max |deepcut - OIIO| " << vs_oiio.max_abs << " (" << vs_oiio.one_ulp
            << " channel values 1 half ulp apart)" << std::endl;
}

INSTANTIATE_TEST_SUITE_P(LowResLeftView, FlattenVsPeers,
                         ::testing::Values("Balls.exr", "Leaves.exr", "Trunks.exr"),
                         [](const auto& info) {
                           std::string n = info.param;
                           return n.substr(0, n.find('.'));
                         });

}  // namespace
