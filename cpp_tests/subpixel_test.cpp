// OpenDCX's subpixel masks and flags through the C++ wrapper and OpenEXR: two opaque surfaces
// that each cover half of a pixel stay side by side when merged per subpixel (the default
// options), and as before with DEEPCUT_SUBPIXEL_OFF; the masks deepcut writes are what
// OpenDCX reads: OpenEXR sees FLOAT channels deepabuf.sp1/sp2 whose bit patterns are the mask
// (SpMask8::fromFloat takes sp1 as bits 0-31) and deepmeta.flags holding the flags' value.
// The values are dyadic (halves of 0 and 1): exact in f32, compared exactly.
#include <deepcut.hpp>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfHeader.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

constexpr uint64_t kLeft = 0x0f0f0f0f0f0f0f0full;  // subpixel columns 0-3 of every row

struct Surface {
  float z, a = 1, r, g, b;
  uint32_t sp1, sp2, flags;
  std::vector<DeepcutChannel> channels;
  uint32_t count = 1;

  Surface(float z_, float r_, float g_, float b_, uint64_t mask, uint32_t flags_ = 0)
      : z(z_), r(r_), g(g_), b(b_), sp1(uint32_t(mask)), sp2(uint32_t(mask >> 32)), flags(flags_) {
    channels = {
        deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, &z),
        deepcut::contiguous_channel("A", DEEPCUT_TYPE_FLOAT, &a),
        deepcut::contiguous_channel("R", DEEPCUT_TYPE_FLOAT, &r),
        deepcut::contiguous_channel("G", DEEPCUT_TYPE_FLOAT, &g),
        deepcut::contiguous_channel("B", DEEPCUT_TYPE_FLOAT, &b),
        deepcut::contiguous_channel("deepabuf.sp1", DEEPCUT_TYPE_UINT, &sp1),
        deepcut::contiguous_channel("deepabuf.sp2", DEEPCUT_TYPE_UINT, &sp2),
        deepcut::contiguous_channel("deepmeta.flags", DEEPCUT_TYPE_UINT, &flags),
    };
  }

  deepcut::Image image() const {
    DeepcutImageDesc d{};
    d.window = DeepcutWindow{0, 0, 0, 0};
    d.counts = &count;
    d.channels = channels.data();
    d.channel_count = channels.size();
    d.value_policy = DEEPCUT_VALUES_REJECT;
    return deepcut::Image::create(d);
  }
};

std::array<float, 4> rgba(const deepcut::Flat& f) {
  return {f.read("R")[0], f.read("G")[0], f.read("B")[0], f.read("A")[0]};
}

TEST(Subpixel, HalfCoveringSurfacesStaySideBySide) {
  const deepcut::Image a = Surface(1, 1, 0, 0, kLeft).image();
  const deepcut::Image b = Surface(2, 0, 1, 0, ~kLeft).image();
  DeepcutOptions o = deepcut::default_options();
  EXPECT_EQ(o.subpixel, uint32_t(DEEPCUT_SUBPIXEL_ON));
  EXPECT_EQ(rgba(deepcut::merge_flat({a, b}, o)), (std::array<float, 4>{0.5f, 0.5f, 0, 1}));
  EXPECT_EQ(rgba(deepcut::cutout(b, {a}, o)), (std::array<float, 4>{0, 0.5f, 0, 0.5f}));
  const deepcut::Image merged = deepcut::merge({a, b}, o);
  EXPECT_EQ(merged.total_samples(), 2u);
  EXPECT_EQ(rgba(deepcut::flatten(merged, o)), (std::array<float, 4>{0.5f, 0.5f, 0, 1}));
  o.subpixel_filter = DEEPCUT_FILTER_TRIANGLE;
  EXPECT_EQ(rgba(deepcut::merge_flat({a, b}, o)), (std::array<float, 4>{0.5f, 0.5f, 0, 1}));
  o.subpixel = DEEPCUT_SUBPIXEL_OFF;
  EXPECT_EQ(rgba(deepcut::merge_flat({a, b}, o)), (std::array<float, 4>{1, 0, 0, 1}));
  o.subpixel = 7;
  EXPECT_THROW(deepcut::merge_flat({a, b}, o), deepcut::Error);
}

TEST(Subpixel, MasksAreWrittenAsOpenDcxReadsThem) {
  // Halves that are a NaN and an infinity as floats; flags: hard surface, half coverage.
  const uint64_t mask = 0x7f800000ffc00001ull;
  const uint32_t flags = DEEPCUT_SAMPLE_LINEAR | DEEPCUT_SAMPLE_ADDITIVE | 0x8000;
  const deepcut::Image img = Surface(1, 1, 0, 0, mask, flags).image();
  const std::string path = ::testing::TempDir() + "deepcut_subpixel_masks.exr";
  deepcut::check(deepcut_write_exr(img.get(), path.c_str(), DEEPCUT_COMPRESSION_ZIPS, 1));

  Imf::DeepScanLineInputFile file(path.c_str());
  const Imf::ChannelList& list = file.header().channels();
  for (const char* name : {"deepabuf.sp1", "deepabuf.sp2", "deepmeta.flags"}) {
    ASSERT_NE(list.findChannel(name), nullptr) << name;
    EXPECT_EQ(list.findChannel(name)->type, Imf::FLOAT) << name;
  }
  unsigned int count = 0;
  std::array<float, 3> values{};
  std::array<char*, 3> at{};
  for (int i = 0; i < 3; ++i) at[i] = reinterpret_cast<char*>(&values[i]);
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(&count), 4, 4));
  const char* names[3] = {"deepabuf.sp1", "deepabuf.sp2", "deepmeta.flags"};
  for (int i = 0; i < 3; ++i) {
    fb.insert(names[i], Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(&at[i]), sizeof(char*),
                                       sizeof(char*), sizeof(float)));
  }
  file.setFrameBuffer(fb);
  file.readPixelSampleCounts(0, 0);
  ASSERT_EQ(count, 1u);
  file.readPixels(0, 0);
  // SpMask8::fromFloat: the two floats' bytes, sp1 first, as one 64-bit mask.
  uint64_t bits = 0;
  std::memcpy(&bits, values.data(), sizeof(bits));
  EXPECT_EQ(bits, mask);
  // DeepFlags::fromFloat: the float's value.
  EXPECT_EQ(values[2], float(flags));
  std::remove(path.c_str());
}

}  // namespace
