// deepcut::oiio::flatten_into, merge_flat_into and cutout_into: the flat result written
// straight into an ImageBuf's own pixels is, pixel for pixel, what deepcut's flat result holds
// (the C API on the same image, read back with deepcut_flat_read), and what the drop-in
// flatten() makes of OpenImageIO's read: bit for bit in float, and in half the float rounded
// to nearest even (Imath's rounding, peers::half_bits). Over larger and offset windows, pixels
// outside the image are empty (0, Z +inf), or as the caller left them with keep_empty.
#include <deepcut/oiio.hpp>

#include "peers.hpp"
#include "test_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

OIIO::ImageBuf read_deep(const std::string& path) {
  OIIO::ImageBuf b(path);
  EXPECT_TRUE(b.read(0, 0, true)) << b.geterror();
  return b;
}

uint32_t bits(float f) {
  uint32_t u = 0;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

/// A flat ImageBuf over `roi` with `names` of `format`, every value `fill`.
OIIO::ImageBuf filled(const OIIO::ROI& roi, const std::vector<std::string>& names,
                      OIIO::TypeDesc format, float fill) {
  OIIO::ImageSpec spec(roi.width(), roi.height(), int(names.size()), format);
  spec.x = roi.xbegin;
  spec.y = roi.ybegin;
  spec.channelnames = names;
  OIIO::ImageBuf b(spec);
  std::vector<float> values(std::size_t(roi.npixels()) * names.size(), fill);
  EXPECT_TRUE(b.set_pixels(b.roi(), OIIO::TypeDesc::FLOAT, values.data()));
  return b;
}

/// What channel `name` of `flat` is at (x, y) in a target: its value, or outside its window
/// empty (0, Z +inf); 0 for a channel it lacks (ZBack takes Z).
float wanted(const deepcut::Flat& flat, const std::vector<std::string>& have,
             const std::vector<std::vector<float>>& planes, int x, int y, std::string name) {
  if (name == "ZBack") name = "Z";
  const DeepcutWindow w = flat.window();
  for (std::size_t c = 0; c < have.size(); ++c) {
    if (have[c] != name) continue;
    if (x < w.x_min || x > w.x_max || y < w.y_min || y > w.y_max)
      return name == "Z" ? std::numeric_limits<float>::infinity() : 0.0f;
    return planes[c][std::size_t(y - w.y_min) * deepcut::width(w) + std::size_t(x - w.x_min)];
  }
  return 0.0f;
}

/// Every value of `dst` against `flat` (rounded to half where dst is half); pixels where
/// `has` says no input has a sample are `kept` when it is not NaN.
void expect_holds(const OIIO::ImageBuf& dst, const deepcut::Flat& flat,
                  const std::vector<uint32_t>* counts = nullptr, float kept = std::nanf("")) {
  const std::vector<std::string> have = flat.channel_names();
  std::vector<std::vector<float>> planes;
  for (const std::string& n : have) planes.push_back(flat.read(n));
  const OIIO::ImageSpec& spec = dst.spec();
  const bool half = dst.pixeltype() == OIIO::TypeDesc::HALF;
  const DeepcutWindow w = flat.window();
  std::vector<float> got(std::size_t(spec.width) * std::size_t(spec.height) *
                         std::size_t(spec.nchannels));
  ASSERT_TRUE(dst.get_pixels(dst.roi(), OIIO::TypeDesc::FLOAT, got.data()));
  std::size_t bad = 0, i = 0;
  for (int y = spec.y; y < spec.y + spec.height; ++y) {
    for (int x = spec.x; x < spec.x + spec.width; ++x) {
      const bool inside = x >= w.x_min && x <= w.x_max && y >= w.y_min && y <= w.y_max;
      const bool empty =
          !inside || (counts && (*counts)[std::size_t(y - w.y_min) * deepcut::width(w) +
                                          std::size_t(x - w.x_min)] == 0);
      for (int c = 0; c < spec.nchannels; ++c, ++i) {
        float want = wanted(flat, have, planes, x, y, spec.channelnames[std::size_t(c)]);
        if (empty && !std::isnan(kept)) want = kept;
        if (half) want = peers::half_value(peers::half_bits(want));
        if (bits(got[i]) != bits(want) && ++bad < 5)
          ADD_FAILURE() << "(" << x << ", " << y << ") " << spec.channelnames[std::size_t(c)]
                        << ": " << got[i] << ", want " << want;
      }
    }
  }
  EXPECT_EQ(bad, 0u);
}

TEST(OiioFlatInto, AnImageBufHoldsTheFlattenBitForBit) {
  const std::string path = test_data::lowres("Balls.exr");
  REQUIRE_DATA(path);
  const OIIO::ImageBuf src = read_deep(path);
  const deepcut::Image deep = deepcut::oiio::image(src);
  const deepcut::Flat flat = deepcut::flatten(deep);
  for (const OIIO::TypeDesc format : {OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::HALF}) {
    OIIO::ImageBuf dst = filled(src.roi(), {"R", "G", "B", "A", "Z"}, format, -2.0f);
    ASSERT_TRUE(deepcut::oiio::flatten_into(dst, src)) << dst.geterror();
    expect_holds(dst, flat);
  }
}

TEST(OiioFlatInto, AnUninitializedImageBufIsMadeAsTheDropInMakesIt) {
  const std::string path = test_data::lowres("Balls.exr");
  REQUIRE_DATA(path);
  const OIIO::ImageBuf src = read_deep(path);
  OIIO::ImageBuf into;
  ASSERT_TRUE(deepcut::oiio::flatten_into(into, src)) << into.geterror();
  const OIIO::ImageBuf made = deepcut::oiio::flatten(src);
  ASSERT_FALSE(made.has_error()) << made.geterror();
  ASSERT_EQ(into.spec().channelnames, made.spec().channelnames);
  ASSERT_EQ(into.pixeltype(), made.pixeltype());
  ASSERT_TRUE(into.roi() == made.roi());
  // Values through OpenImageIO's own conversion (the drop-in) and deepcut's (into): the same
  // bits, half too.
  const std::size_t n = std::size_t(made.spec().image_pixels()) * std::size_t(made.nchannels());
  std::vector<float> a(n), b(n);
  ASSERT_TRUE(into.get_pixels(into.roi(), OIIO::TypeDesc::FLOAT, a.data()));
  ASSERT_TRUE(made.get_pixels(made.roi(), OIIO::TypeDesc::FLOAT, b.data()));
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) bad += bits(a[i]) != bits(b[i]);
  EXPECT_EQ(bad, 0u) << "of " << n << " values (" << into.pixeltype().c_str() << ")";
  expect_holds(into, deepcut::flatten(deepcut::oiio::image(src)));
}

TEST(OiioFlatInto, ALargerOffsetWindowIsEmptyOutsideOrKept) {
  const std::string path = test_data::lowres("Balls.exr");
  REQUIRE_DATA(path);
  const OIIO::ImageBuf src = read_deep(path);
  const deepcut::Image deep = deepcut::oiio::image(src);
  const deepcut::Flat flat = deepcut::flatten(deep);
  const std::vector<uint32_t> counts = deep.sample_counts();
  const OIIO::ROI r = src.roi();
  const OIIO::ROI larger(r.xbegin - 17, r.xend + 9, r.ybegin - 5, r.yend + 11);
  const OIIO::ROI offset(r.xbegin + 300, r.xend + 300, r.ybegin - 100, r.yend - 100);
  for (const OIIO::ROI& roi : {larger, offset}) {
    for (const OIIO::TypeDesc format : {OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::HALF}) {
      // Z and ZBack, a channel the flatten lacks, and no B.
      const std::vector<std::string> names{"A", "R", "Q", "G", "Z", "ZBack"};
      OIIO::ImageBuf dst = filled(roi, names, format, 0.5f);
      ASSERT_TRUE(deepcut::oiio::flatten_into(dst, src)) << dst.geterror();
      expect_holds(dst, flat);
      OIIO::ImageBuf kept = filled(roi, names, format, 0.5f);
      ASSERT_TRUE(deepcut::oiio::flatten_into(kept, src, true)) << kept.geterror();
      expect_holds(kept, flat, &counts, 0.5f);
    }
  }
}

TEST(OiioFlatInto, TheCallersOwnBufferAtItsStrides) {
  const std::string path = test_data::lowres("Balls.exr");
  REQUIRE_DATA(path);
  const OIIO::ImageBuf src = read_deep(path);
  const deepcut::Flat flat = deepcut::flatten(deepcut::oiio::image(src));
  // RGBAZ in pixels of 6 floats, rows padded by 3 floats: an application's buffer.
  OIIO::ImageSpec spec(src.spec().width, src.spec().height, 5, OIIO::TypeDesc::FLOAT);
  spec.x = src.spec().x;
  spec.y = src.spec().y;
  spec.channelnames = {"R", "G", "B", "A", "Z"};
  const std::ptrdiff_t xs = 6 * sizeof(float), ys = (6 * spec.width + 3) * sizeof(float);
  std::vector<float> memory(std::size_t(ys / sizeof(float)) * std::size_t(spec.height), -9.0f);
  OIIO::ImageBuf dst(spec, memory.data(), xs, ys);
  ASSERT_TRUE(deepcut::oiio::flatten_into(dst, src)) << dst.geterror();
  expect_holds(dst, flat);
  // The padding is untouched.
  for (int y = 0; y < spec.height; ++y) {
    const float* row = memory.data() + std::size_t(y) * std::size_t(ys / sizeof(float));
    for (int x = 0; x < spec.width; ++x) ASSERT_EQ(row[6 * x + 5], -9.0f);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(row[6 * spec.width + k], -9.0f);
  }
}

TEST(OiioFlatInto, MergesAndCutoutsIntoAnImageBuf) {
  const std::string b = test_data::lowres("Balls.exr"), l = test_data::lowres("Leaves.exr"),
                    t = test_data::lowres("Trunks.exr");
  REQUIRE_DATA(b, l, t);
  const OIIO::ImageBuf balls = read_deep(b), leaves = read_deep(l), trunks = read_deep(t);
  const deepcut::Image db = deepcut::oiio::image(balls), dl = deepcut::oiio::image(leaves),
                       dt = deepcut::oiio::image(trunks);
  const OIIO::ImageBuf* all[3] = {&balls, &leaves, &trunks};
  const deepcut::Flat merged = deepcut::merge_flat({db, dl, dt});
  OIIO::ImageBuf made;
  ASSERT_TRUE(deepcut::oiio::merge_flat_into(made, all)) << made.geterror();
  EXPECT_EQ(made.spec().channelnames, merged.channel_names());
  expect_holds(made, merged);
  OIIO::ImageBuf half = filled(made.roi(), {"R", "G", "B", "A", "Z"}, OIIO::TypeDesc::HALF, 0);
  ASSERT_TRUE(deepcut::oiio::merge_flat_into(half, all)) << half.geterror();
  expect_holds(half, merged);

  const OIIO::ImageBuf* holdouts[2] = {&balls, &leaves};
  const deepcut::Flat cut = deepcut::cutout(dt, {db, dl});
  OIIO::ImageBuf dst = filled(made.roi(), {"R", "G", "B", "A", "Z"}, OIIO::TypeDesc::FLOAT, 0);
  ASSERT_TRUE(deepcut::oiio::cutout_into(dst, trunks, holdouts)) << dst.geterror();
  expect_holds(dst, cut);
}

TEST(OiioFlatInto, BadTargetsReturnFalseWithTheMessage) {
  const std::string path = test_data::lowres("Balls.exr");
  REQUIRE_DATA(path);
  const OIIO::ImageBuf src = read_deep(path);
  OIIO::ImageBuf bytes = filled(src.roi(), {"R", "A"}, OIIO::TypeDesc::UINT8, 0);
  EXPECT_FALSE(deepcut::oiio::flatten_into(bytes, src));
  EXPECT_NE(bytes.geterror().find("float or half"), std::string::npos);
  OIIO::ImageBuf deep = read_deep(path);
  EXPECT_FALSE(deepcut::oiio::flatten_into(deep, src));
  EXPECT_NE(deep.geterror().find("deep"), std::string::npos);
  OIIO::ImageBuf flat = filled(src.roi(), {"R", "A"}, OIIO::TypeDesc::FLOAT, 0);
  EXPECT_FALSE(deepcut::oiio::flatten_into(flat, flat));
  EXPECT_FALSE(flat.geterror().empty());
}

}  // namespace
