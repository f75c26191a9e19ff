// Objects by id through the C ABI, on objectid.deep.exr loaded by OpenImageIO (its DeepData
// handed over by loaders::load_oiio): the mattes of every id add up to the flatten (bound as
// in tests/select_ids.rs: 2^-24 (sum of |matte| + |flatten|) x 2), the deep matte holds only
// the chosen ids, and the sample-count map equals OpenImageIO's own per-pixel counts.
#include "loaders.hpp"
#include "test_data.hpp"

#include <deepcut.hpp>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/deepdata.h>

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

namespace {

const std::string kObjectId = "openexr-test-images/objectid.deep.exr";

std::set<uint32_t> ids_of(const deepcut::Image& img) {
  const std::vector<uint32_t> v = img.read_uint("id");
  return std::set<uint32_t>(v.begin(), v.end());
}

}  // namespace

TEST(Select, MattesOfEveryIdAddUpToTheFlatten) {
  const std::string path = test_data::file(kObjectId);
  REQUIRE_DATA(path);
  const deepcut::Image img = loaders::load_oiio(path);
  const deepcut::Flat whole = deepcut::flatten(img);
  const std::set<uint32_t> all = ids_of(img);
  std::vector<deepcut::Flat> mattes;
  for (uint32_t id : all) mattes.push_back(deepcut::select(img, "id", {{id, id}}));
  double worst = -1.0;
  for (const char* c : {"R", "G", "B", "A"}) {
    const std::vector<float> f = whole.read(c);
    std::vector<double> sum(f.size(), 0.0), mag(f.size(), 0.0);
    for (const deepcut::Flat& m : mattes) {
      const std::vector<float> v = m.read(c);
      for (std::size_t p = 0; p < v.size(); ++p) {
        sum[p] += v[p];
        mag[p] += std::fabs(double(v[p]));
      }
    }
    for (std::size_t p = 0; p < f.size(); ++p) {
      const double bound = 2.0 * std::ldexp(1.0, -24) * (mag[p] + std::fabs(double(f[p]))) + 1e-30;
      worst = std::max(worst, std::fabs(sum[p] - f[p]) - bound);
    }
  }
  EXPECT_LE(worst, 0.0) << "the sum of the mattes exceeds the bound";
  // The deep matte of a range holds those ids only.
  const uint32_t lo = *all.begin(), hi = *std::next(all.begin(), 5);
  const deepcut::Image deep = deepcut::select_deep(img, "id", {{lo, hi}});
  for (uint32_t id : ids_of(deep)) EXPECT_TRUE(id >= lo && id <= hi) << id;
  EXPECT_THROW(deepcut::select(img, "no such channel", {{1, 1}}), deepcut::Error);
  std::cout << "[figures] objectid.deep.exr through OpenImageIO: " << all.size()
            << " per-id mattes add up to the flatten within the rounding bound" << std::endl;
}

TEST(Select, SampleCountsAreOpenImageIosCounts) {
  const std::string path = test_data::file(kObjectId);
  REQUIRE_DATA(path);
  OIIO::ImageBuf buf(path);
  ASSERT_TRUE(buf.read(0, 0, true)) << buf.geterror();
  const OIIO::DeepData* dd = buf.deepdata();
  ASSERT_NE(dd, nullptr);
  const deepcut::Flat counts = deepcut::sample_counts(loaders::load_oiio(path));
  const std::vector<uint32_t> samples = counts.read_ids("samples");
  const std::vector<uint32_t> volumes = counts.read_ids("volumes");
  ASSERT_EQ(samples.size(), std::size_t(dd->pixels()));
  for (int64_t p = 0; p < dd->pixels(); ++p) {
    ASSERT_EQ(samples[std::size_t(p)], uint32_t(dd->samples(p))) << "pixel " << p;
    ASSERT_EQ(volumes[std::size_t(p)], 0u);
  }
}

// Recolouring through the C ABI: Balls (read by OpenImageIO) given the colours of the Leaves'
// flatten, rebuilt with deepcut_flat_new from plain arrays, flattens to them where Balls has
// alpha; bound as in tests/recolour_ops.rs: 3.01 x 2^-24 x |C|.
TEST(Select, RecolouredImagesFlattenToTheFlatColours) {
  const std::string balls_path = test_data::lowres("Balls.exr");
  const std::string leaves_path = test_data::lowres("Leaves.exr");
  REQUIRE_DATA(balls_path, leaves_path);
  const deepcut::Image balls = loaders::load_oiio(balls_path);
  const deepcut::Flat leaves = deepcut::flatten(loaders::load_oiio(leaves_path));
  const std::vector<std::string> names = leaves.channel_names();
  const std::size_t n = names.size(), pixels = deepcut::pixel_count(leaves.window());
  std::vector<float> data(pixels * n);
  for (std::size_t c = 0; c < n; ++c) {
    const std::vector<float> v = leaves.read(names[c]);
    for (std::size_t p = 0; p < pixels; ++p) data[p * n + c] = v[p];
  }
  const deepcut::Flat target = deepcut::flat_image(leaves.window(), names, data);
  uint64_t unmatched = 0;
  const deepcut::Image r = deepcut::recolour(balls, target, false, deepcut::default_options(), &unmatched);
  const deepcut::Flat got = deepcut::flatten(r);
  const deepcut::Flat before = deepcut::flatten(balls);
  const DeepcutWindow bw = got.window(), lw = target.window();
  const std::vector<float> alpha = before.read("A");
  std::size_t checked = 0;
  double worst = -1.0;
  for (const char* c : {"R", "G", "B"}) {
    const std::vector<float> g = got.read(c), t = target.read(c);
    for (int32_t y = bw.y_min; y <= bw.y_max; ++y) {
      for (int32_t x = bw.x_min; x <= bw.x_max; ++x) {
        const std::size_t pb = std::size_t(y - bw.y_min) * deepcut::width(bw) + std::size_t(x - bw.x_min);
        const std::size_t pl = std::size_t(y - lw.y_min) * deepcut::width(lw) + std::size_t(x - lw.x_min);
        if (alpha[pb] <= 0.0f) continue;
        const double bound = 3.01 * std::ldexp(1.0, -24) * std::fabs(double(t[pl])) + 1e-30;
        worst = std::max(worst, std::fabs(double(g[pb]) - double(t[pl])) - bound);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_LE(worst, 0.0);
}
