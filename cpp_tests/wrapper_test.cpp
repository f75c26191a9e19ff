// The C++ wrapper on hand-made images: ownership, errors, both buffer layouts, results.
#include "tiny_image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <type_traits>

namespace {

TEST(Wrapper, HandlesAreMoveOnly) {
  static_assert(!std::is_copy_constructible_v<deepcut::Image>);
  static_assert(!std::is_copy_assignable_v<deepcut::Flat>);
  static_assert(std::is_nothrow_move_constructible_v<deepcut::Image>);
  static_assert(std::is_nothrow_move_assignable_v<deepcut::Flat>);

  TinyImage tiny;
  deepcut::Image a = tiny.image();
  const DeepcutImage* handle = a.get();
  deepcut::Image b = std::move(a);
  EXPECT_FALSE(a);
  EXPECT_EQ(b.get(), handle);
  deepcut::Image c = tiny.image();
  c = std::move(b);  // frees c's own image
  EXPECT_EQ(c.get(), handle);
  EXPECT_EQ(c.total_samples(), 3u);
}

TEST(Wrapper, AnEmptyHandleThrowsTheNullStatus) {
  deepcut::Image empty;
  try {
    (void)empty.window();
    FAIL() << "no exception";
  } catch (const deepcut::Error& e) {
    EXPECT_EQ(e.status(), DEEPCUT_STATUS_NULL_ARGUMENT);
    EXPECT_FALSE(e.message().empty());
    EXPECT_NE(std::string(e.what()).find("DEEPCUT_STATUS_NULL_ARGUMENT"), std::string::npos) << e.what();
  }
}

TEST(Wrapper, ErrorsCarryStatusAndMessage) {
  TinyImage tiny;
  tiny.A[0] = std::nanf("");
  try {
    (void)tiny.image();
    FAIL() << "NaN alpha accepted";
  } catch (const deepcut::Error& e) {
    EXPECT_EQ(e.status(), DEEPCUT_STATUS_INVALID_VALUE);
    EXPECT_FALSE(e.message().empty());
  }
}

TEST(Wrapper, FlattenComposesFrontToBack) {
  TinyImage tiny;
  const deepcut::Image image = tiny.image();
  const deepcut::Flat flat = deepcut::flatten(image);
  const std::vector<std::string> names = flat.channel_names();
  EXPECT_EQ(names, (std::vector<std::string>{"R", "G", "B", "A", "Z"}));
  const std::vector<float> R = flat.read("R"), G = flat.read("G"), B = flat.read("B"),
                           A = flat.read("A"), Z = flat.read("Z");
  ASSERT_EQ(R.size(), 2u);
  // Pixel 0: red at .5 over opaque blue. Pixel 1: green at .25.
  EXPECT_FLOAT_EQ(R[0], 0.5f);
  EXPECT_FLOAT_EQ(B[0], 0.5f);
  EXPECT_FLOAT_EQ(A[0], 1.0f);
  EXPECT_FLOAT_EQ(G[1], 0.25f);
  EXPECT_FLOAT_EQ(A[1], 0.25f);
  EXPECT_FLOAT_EQ(Z[0], 1.0f);  // front-most visible depth (the default)
  EXPECT_FLOAT_EQ(Z[1], 3.0f);
}

// The same samples given contiguously, interleaved with a stride, and per pixel with a
// padded pointer table read back identically.
TEST(Wrapper, LayoutsAndStridesGiveTheSameImage) {
  TinyImage tiny;
  const deepcut::Image plain = tiny.image();

  struct Sample {
    float z;
    uint16_t a_half;
    float r, g, b;
  };
  std::vector<Sample> interleaved;
  for (std::size_t i = 0; i < 3; ++i) {
    interleaved.push_back({tiny.Z[i], 0, tiny.R[i], tiny.G[i], tiny.B[i]});
  }
  interleaved[0].a_half = 0x3800;  // 0.5
  interleaved[1].a_half = 0x3c00;  // 1
  interleaved[2].a_half = 0x3400;  // 0.25
  const std::ptrdiff_t stride = sizeof(Sample);
  const DeepcutChannel strided[5] = {
      deepcut::contiguous_channel("R", DEEPCUT_TYPE_FLOAT, &interleaved[0].r, stride),
      deepcut::contiguous_channel("G", DEEPCUT_TYPE_FLOAT, &interleaved[0].g, stride),
      deepcut::contiguous_channel("B", DEEPCUT_TYPE_FLOAT, &interleaved[0].b, stride),
      deepcut::contiguous_channel("A", DEEPCUT_TYPE_HALF, &interleaved[0].a_half, stride),
      deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, &interleaved[0].z, stride),
  };
  DeepcutImageDesc d = tiny.desc();
  d.channels = strided;
  const deepcut::Image from_strided = deepcut::Image::create(d);

  // Per pixel: a pointer table with one unused slot after every pointer (x stride 2 slots).
  std::vector<const void*> table[5];
  const char* bases[5] = {reinterpret_cast<const char*>(&interleaved[0].r),
                          reinterpret_cast<const char*>(&interleaved[0].g),
                          reinterpret_cast<const char*>(&interleaved[0].b),
                          reinterpret_cast<const char*>(&interleaved[0].a_half),
                          reinterpret_cast<const char*>(&interleaved[0].z)};
  DeepcutChannel per_pixel[5];
  for (int c = 0; c < 5; ++c) {
    table[c] = {bases[c], nullptr, bases[c] + 2 * stride, nullptr};
    per_pixel[c] = deepcut::per_pixel_channel(strided[c].name, DeepcutSampleType(strided[c].sample_type),
                                              table[c].data(), stride, 2 * sizeof(void*),
                                              4 * sizeof(void*));
  }
  d.channels = per_pixel;
  const deepcut::Image from_table = deepcut::Image::create(d);

  for (const deepcut::Image* img : {&from_strided, &from_table}) {
    EXPECT_EQ(img->sample_counts(), plain.sample_counts());
    for (const char* n : {"R", "G", "B", "A", "Z"}) {
      EXPECT_EQ(img->read_float(n), plain.read_float(n)) << n;
    }
    // The half channel stays half.
    for (const deepcut::ChannelInfo& c : img->channels()) {
      EXPECT_EQ(c.type, c.name == "A" ? DEEPCUT_TYPE_HALF : DEEPCUT_TYPE_FLOAT) << c.name;
    }
  }
  EXPECT_EQ(from_table.read_half("A"), (std::vector<uint16_t>{0x3800, 0x3c00, 0x3400}));
}

TEST(Wrapper, MergeCutoutAndCompositeAgree) {
  TinyImage a_src, b_src;
  b_src.Z = {1.5f, 0.5f, 3};  // B's second sample in front of A's, its third coincident
  const deepcut::Image a = a_src.image(), b = b_src.image();
  const deepcut::Flat merged = deepcut::merge_flat({a, b});
  const deepcut::Flat ab = deepcut::cutout(a, {b}), ba = deepcut::cutout(b, {a});
  const deepcut::Flat comp = deepcut::composite({{a, DEEPCUT_PART_ELEMENT}, {b, DEEPCUT_PART_HOLDOUT}});
  const deepcut::Flat via_deep = deepcut::flatten(deepcut::merge({a, b}));
  for (const char* n : {"R", "G", "B", "A"}) {
    const std::vector<float> m = merged.read(n), x = ab.read(n), y = ba.read(n), c = comp.read(n),
                             d = via_deep.read(n);
    for (std::size_t i = 0; i < m.size(); ++i) {
      EXPECT_NEAR(x[i] + y[i], m[i], 1e-6) << n << i;
      EXPECT_NEAR(c[i], x[i], 1e-7) << n << i;
      EXPECT_NEAR(d[i], m[i], 1e-6) << n << i;
    }
  }
}

}  // namespace
