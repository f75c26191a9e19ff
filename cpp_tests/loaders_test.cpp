// The OpenEXR and OpenImageIO loaders give identical deepcut images of the real scene: the
// same window, counts, channel types and every sample of every channel, read back through
// deepcut_image_read.
#include "loaders.hpp"
#include "test_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace {

class Loaders : public ::testing::TestWithParam<const char*> {};

void expect_same(const deepcut::Image& a, const deepcut::Image& b, const char* what) {
  const DeepcutWindow wa = a.window(), wb = b.window();
  ASSERT_EQ(std::memcmp(&wa, &wb, sizeof wa), 0) << what << ": windows differ";
  ASSERT_EQ(a.sample_counts(), b.sample_counts()) << what;
  // OpenEXR lists channels by name, OpenImageIO as R, G, B, A, Z: compare them by name.
  std::vector<deepcut::ChannelInfo> ca = a.channels(), cb = b.channels();
  const auto by_name = [](const deepcut::ChannelInfo& x, const deepcut::ChannelInfo& y) { return x.name < y.name; };
  std::sort(ca.begin(), ca.end(), by_name);
  std::sort(cb.begin(), cb.end(), by_name);
  ASSERT_EQ(ca.size(), cb.size()) << what;
  for (std::size_t i = 0; i < ca.size(); ++i) {
    ASSERT_EQ(ca[i].name, cb[i].name) << what;
    EXPECT_EQ(ca[i].type, cb[i].type) << what << " " << ca[i].name;
    // Compare bits: read as the stored type, never through a conversion.
    if (ca[i].type == DEEPCUT_TYPE_UINT) {
      EXPECT_EQ(a.read_uint(ca[i].name), b.read_uint(ca[i].name)) << what << " " << ca[i].name;
    } else if (ca[i].type == DEEPCUT_TYPE_HALF) {
      EXPECT_EQ(a.read_half(ca[i].name), b.read_half(ca[i].name)) << what << " " << ca[i].name;
    } else {
      const std::vector<float> fa = a.read_float(ca[i].name), fb = b.read_float(ca[i].name);
      ASSERT_EQ(fa.size(), fb.size());
      EXPECT_EQ(std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(float)), 0) << what << " " << ca[i].name;
    }
  }
}

TEST_P(Loaders, OpenExrAndOpenImageIoGiveIdenticalImages) {
  const std::string path = test_data::lowres(GetParam());
  REQUIRE_DATA(path);
  const deepcut::Image exr = loaders::load_openexr(path);
  const deepcut::Image oiio = loaders::load_oiio(path, loaders::OiioLayout::Contiguous);
  const deepcut::Image oiio_table = loaders::load_oiio(path, loaders::OiioLayout::PerPixel);
  ASSERT_GT(exr.total_samples(), 0u);
  // The files' types are kept: HALF R, G, B, A and FLOAT Z.
  for (const deepcut::ChannelInfo& c : exr.channels()) {
    EXPECT_EQ(c.type, c.name == "Z" ? DEEPCUT_TYPE_FLOAT : DEEPCUT_TYPE_HALF) << c.name;
  }
  expect_same(exr, oiio, "OpenEXR vs OpenImageIO (contiguous)");
  expect_same(exr, oiio_table, "OpenEXR vs OpenImageIO (per-pixel pointers)");
  std::cout << "[figures] " << GetParam() << ": " << exr.total_samples()
            << " samples, loaders identical" << std::endl;
}

INSTANTIATE_TEST_SUITE_P(LowResLeftView, Loaders, ::testing::Values("Balls.exr", "Leaves.exr", "Trunks.exr"),
                         [](const auto& info) {
                           std::string n = info.param;
                           return n.substr(0, n.find('.'));
                         });

}  // namespace
