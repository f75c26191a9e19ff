// deepcut/oiio.hpp: the adapters between ImageBuf and deepcut images, and the ImageBufAlgo
// drop-ins, checked against two references independent of the header: deepcut's C API fed by
// the OpenEXR loader (cpp_tests/loaders.cpp), and ImageBufAlgo itself where both compute the
// same thing (sorted point samples at distinct depths, opaque holdouts).
//
// Tolerances, by check:
// - adapters (round trips, image() against the OpenEXR loader): 0, every sample's bits;
// - drop-ins against the C API: 0 after rounding to the output's type (the same engine on the
//   same samples; only the final conversion differs, round to nearest in both);
// - drop-ins against ImageBufAlgo: n float ulps of max(1, |value|) for a pixel of n samples
//   (each of ImageBufAlgo's float over steps rounds at most twice, deepcut rounds once from
//   double; the derivation of flatten_peers_test.cpp).
#include <deepcut/oiio.hpp>

#include "loaders.hpp"
#include "peers.hpp"
#include "test_data.hpp"

#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

OIIO::ImageBuf read_deep(const std::string& path) {
  OIIO::ImageBuf b(path);
  EXPECT_TRUE(b.read(0, 0, true)) << b.geterror();
  EXPECT_TRUE(b.deep()) << path;
  return b;
}

std::string scene(const char* name) {
  const std::string n = name;
  return n.find(".deep.") != std::string::npos ? test_data::file("openexr-test-images/" + n)
                                               : test_data::lowres(n);
}

/// The same pixels (channel ranges aside).
bool same_xy(const OIIO::ROI& a, const OIIO::ROI& b) {
  return a.xbegin == b.xbegin && a.xend == b.xend && a.ybegin == b.ybegin && a.yend == b.yend;
}

int64_t pixel_of(const OIIO::ImageSpec& s, int x, int y) {
  return int64_t(y - s.y) * s.width + (x - s.x);
}

/// Every sample of every channel of `b` over `roi` equals `a`'s, bit for bit (channels by name).
void expect_same_deep(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, OIIO::ROI roi = {}) {
  ASSERT_TRUE(a.deep() && b.deep());
  const OIIO::ImageSpec &sa = a.spec(), &sb = b.spec();
  if (!roi.defined()) {
    roi = a.roi();
    EXPECT_TRUE(same_xy(a.roi(), b.roi()));
  }
  ASSERT_EQ(sa.nchannels, sb.nchannels);
  const OIIO::DeepData &da = *a.deepdata(), &db = *b.deepdata();
  for (int ca = 0; ca < sa.nchannels; ++ca) {
    const int cb = sb.channelindex(sa.channelnames[ca]);
    ASSERT_GE(cb, 0) << sa.channelnames[ca];
    ASSERT_EQ(da.channeltype(ca), db.channeltype(cb)) << sa.channelnames[ca];
    const std::size_t size = da.channelsize(ca);
    std::size_t mismatches = 0;
    for (int y = roi.ybegin; y < roi.yend; ++y) {
      for (int x = roi.xbegin; x < roi.xend; ++x) {
        const int64_t pa = pixel_of(sa, x, y), pb = pixel_of(sb, x, y);
        ASSERT_EQ(da.samples(pa), db.samples(pb)) << x << "," << y;
        for (int s = 0; s < da.samples(pa); ++s) {
          mismatches += std::memcmp(da.data_ptr(pa, ca, s), db.data_ptr(pb, cb, s), size) != 0;
        }
      }
    }
    EXPECT_EQ(mismatches, 0u) << sa.channelnames[ca];
  }
}

/// Two deepcut images hold the same window, counts and bits of every channel.
void expect_same_image(const deepcut::Image& a, const deepcut::Image& b) {
  const DeepcutWindow wa = a.window(), wb = b.window();
  ASSERT_EQ(std::memcmp(&wa, &wb, sizeof wa), 0);
  ASSERT_EQ(a.sample_counts(), b.sample_counts());
  const std::vector<deepcut::ChannelInfo> ca = a.channels();
  ASSERT_EQ(ca.size(), b.channels().size());
  for (const deepcut::ChannelInfo& c : ca) {
    if (c.type == DEEPCUT_TYPE_UINT) {
      EXPECT_EQ(a.read_uint(c.name), b.read_uint(c.name)) << c.name;
    } else if (c.type == DEEPCUT_TYPE_HALF) {
      EXPECT_EQ(a.read_half(c.name), b.read_half(c.name)) << c.name;
    } else {
      const std::vector<float> fa = a.read_float(c.name), fb = b.read_float(c.name);
      ASSERT_EQ(fa.size(), fb.size());
      EXPECT_EQ(std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(float)), 0) << c.name;
    }
  }
}

/// `buf` (flat) holds `flat`'s channel `name` in channel `c`, after rounding to buf's type.
void expect_flat_channel(const OIIO::ImageBuf& buf, int c, const deepcut::Flat& flat,
                         const std::string& name) {
  const DeepcutWindow w = flat.window();
  ASSERT_TRUE(same_xy(buf.roi(), deepcut::oiio::detail::roi_of(w)));
  const std::vector<float> want = flat.read(name);
  std::vector<float> got(want.size());
  ASSERT_TRUE(buf.get_pixels(OIIO::ROI(w.x_min, w.x_max + 1, w.y_min, w.y_max + 1, 0, 1, c, c + 1),
                             OIIO::TypeDesc::FLOAT, got.data()));
  const bool half = buf.spec().channelformat(c) == OIIO::TypeDesc::HALF;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    const float expected = half ? peers::half_value(peers::half_bits(want[i])) : want[i];
    bad += !(std::memcmp(&expected, &got[i], sizeof(float)) == 0 ||
             (std::isnan(expected) && std::isnan(got[i])));
  }
  EXPECT_EQ(bad, 0u) << "channel " << name << (half ? " (half)" : " (float)");
}

/// A deterministic deep RGBAZ float image: each pixel holds 0..max_samples point samples,
/// sorted front to back at distinct depths, premultiplied colours, alpha in [0.05, 0.95]
/// (and, when `opaque_every` > 0, some samples with alpha exactly 1).
OIIO::ImageBuf synthetic(int w, int h, int max_samples, uint32_t seed, int x0 = 0, int y0 = 0,
                         int opaque_every = 0) {
  OIIO::ImageSpec spec(w, h, 5, OIIO::TypeDesc::FLOAT);
  spec.x = x0;
  spec.y = y0;
  spec.channelnames = {"R", "G", "B", "A", "Z"};
  spec.alpha_channel = 3;
  spec.z_channel = 4;
  spec.deep = true;
  OIIO::ImageBuf buf(spec);
  OIIO::DeepData& dd = *buf.deepdata();
  uint32_t state = seed;
  const auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return double(state >> 8) / double(1u << 24);
  };
  std::vector<unsigned int> counts(std::size_t(w) * h);
  for (auto& c : counts) c = unsigned(next() * (max_samples + 1)) % unsigned(max_samples + 1);
  dd.set_all_samples(counts);
  int k = 0;
  for (int64_t p = 0; p < int64_t(counts.size()); ++p) {
    // Distinct depths across inputs too: the seed picks an offset within each unit step.
    double z = 1.0 + (seed % 7) * 0.1;
    for (unsigned s = 0; s < counts[std::size_t(p)]; ++s) {
      z += 0.75 + next();
      const bool opaque = opaque_every > 0 && ++k % opaque_every == 0;
      const float a = opaque ? 1.0f : float(0.05 + 0.9 * next());
      dd.set_deep_value(p, 0, int(s), float(a * next()));
      dd.set_deep_value(p, 1, int(s), float(a * next()));
      dd.set_deep_value(p, 2, int(s), float(a * next()));
      dd.set_deep_value(p, 3, int(s), a);
      dd.set_deep_value(p, 4, int(s), float(z));
    }
  }
  return buf;
}

/// Flat RGBA of `a` and `b` agree within n float ulps of max(1, |value|), n the pixel's samples
/// in `deep` (at least 1).
void expect_rgba_near(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, const OIIO::ImageBuf& deep) {
  ASSERT_EQ(a.roi().xbegin, b.roi().xbegin);
  ASSERT_EQ(a.roi().yend, b.roi().yend);
  std::size_t compared = 0, failures = 0;
  for (int y = a.ybegin(); y < a.yend(); ++y) {
    for (int x = a.xbegin(); x < a.xend(); ++x) {
      const int64_t p = pixel_of(deep.spec(), x, y);
      const int n = std::max(1, deep.deepdata()->samples(p));
      for (const char* name : {"R", "G", "B", "A"}) {
        const float va = a.getchannel(x, y, 0, a.spec().channelindex(name));
        const float vb = b.getchannel(x, y, 0, b.spec().channelindex(name));
        const double ulp = FLT_EPSILON * std::max({1.0f, std::fabs(va), std::fabs(vb)});
        ++compared;
        if (!(std::fabs(double(va) - vb) <= n * ulp) && ++failures <= 10) {
          ADD_FAILURE() << "pixel " << x << "," << y << " " << name << ": " << va << " vs " << vb
                        << " (" << n << " samples)";
        }
      }
    }
  }
  EXPECT_GT(compared, 0u);
}

class Adapters : public ::testing::TestWithParam<const char*> {};

TEST_P(Adapters, ImageEqualsTheOpenExrLoaderAndRoundTripsLosslessly) {
  const std::string path = scene(GetParam());
  REQUIRE_DATA(path);
  const OIIO::ImageBuf buf = read_deep(path);
  const deepcut::Image image = deepcut::oiio::image(buf);
  expect_same_image(image, loaders::load_openexr(path));

  OIIO::ImageBuf back;
  deepcut::oiio::to_imagebuf(back, image, buf.spec());
  EXPECT_EQ(back.spec().channelnames, buf.spec().channelnames);
  expect_same_deep(buf, back);
}

TEST_P(Adapters, RoiTakesThoseSamplesOnly) {
  const std::string path = scene(GetParam());
  REQUIRE_DATA(path);
  const OIIO::ImageBuf buf = read_deep(path);
  const OIIO::ROI all = buf.roi();
  const OIIO::ROI roi(all.xbegin + all.width() / 3, all.xend - all.width() / 4,
                      all.ybegin + all.height() / 5, all.yend - all.height() / 3);
  const deepcut::Image part = deepcut::oiio::image(buf, roi);
  const DeepcutWindow w = part.window();
  EXPECT_TRUE(same_xy(deepcut::oiio::detail::roi_of(w), roi));
  OIIO::ImageBuf back;
  deepcut::oiio::to_imagebuf(back, part, buf.spec());
  expect_same_deep(buf, back, roi);
}

INSTANTIATE_TEST_SUITE_P(RealFiles, Adapters,
                         ::testing::Values("Balls.exr", "Leaves.exr", "Trunks.exr", "11.deep.exr",
                                           "64.deep.exr"),
                         [](const auto& info) {
                           std::string n = info.param;
                           n.erase(std::remove_if(n.begin(), n.end(), [](char c) { return !std::isalnum(c); }), n.end());
                           return n;
                         });

TEST(OiioAdapters, SyntheticDeepBufferRoundTrips) {
  const OIIO::ImageBuf buf = synthetic(13, 7, 5, 3, -4, 2);
  OIIO::ImageBuf back;
  deepcut::oiio::to_imagebuf(back, deepcut::oiio::image(buf), buf.spec());
  expect_same_deep(buf, back);
}

// --- drop-ins against the C API on the real files ------------------------------------------

class DropIns : public ::testing::TestWithParam<const char*> {};

TEST_P(DropIns, FlattenEqualsTheCApi) {
  const std::string path = scene(GetParam());
  REQUIRE_DATA(path);
  const OIIO::ImageBuf src = read_deep(path);
  OIIO::ImageBuf dst;
  ASSERT_TRUE(deepcut::oiio::flatten(dst, src)) << dst.geterror();
  EXPECT_FALSE(dst.deep());
  // ImageBufAlgo::flatten's layout: src's channels, src's format.
  EXPECT_EQ(dst.spec().channelnames, src.spec().channelnames);
  EXPECT_EQ(dst.spec().format, src.spec().format);
  const deepcut::Flat flat = deepcut::flatten(loaders::load_openexr(path));
  for (const std::string& name : flat.channel_names()) {
    const int c = dst.spec().channelindex(name);
    ASSERT_GE(c, 0) << name;
    expect_flat_channel(dst, c, flat, name);
  }
}

INSTANTIATE_TEST_SUITE_P(RealFiles, DropIns,
                         ::testing::Values("Balls.exr", "Leaves.exr", "Trunks.exr", "64.deep.exr"),
                         [](const auto& info) {
                           std::string n = info.param;
                           n.erase(std::remove_if(n.begin(), n.end(), [](char c) { return !std::isalnum(c); }), n.end());
                           return n;
                         });

struct Scene {
  std::string balls = test_data::lowres("Balls.exr"), leaves = test_data::lowres("Leaves.exr"),
              trunks = test_data::lowres("Trunks.exr");
};

TEST(OiioDropIns, MergesAndCutoutsEqualTheCApi) {
  const Scene s;
  REQUIRE_DATA(s.balls, s.leaves, s.trunks);
  const OIIO::ImageBuf balls = read_deep(s.balls), leaves = read_deep(s.leaves),
                       trunks = read_deep(s.trunks);
  const deepcut::Image cb = loaders::load_openexr(s.balls), cl = loaders::load_openexr(s.leaves),
                       ct = loaders::load_openexr(s.trunks);

  OIIO::ImageBuf dst;
  ASSERT_TRUE(deepcut::oiio::deep_merge(dst, balls, leaves)) << dst.geterror();
  expect_same_image(deepcut::oiio::image(dst), deepcut::cull(deepcut::merge({cb, cl}), 1.0).image);
  ASSERT_TRUE(deepcut::oiio::deep_merge(dst, balls, leaves, false)) << dst.geterror();
  expect_same_image(deepcut::oiio::image(dst), deepcut::merge({cb, cl}));

  ASSERT_TRUE(deepcut::oiio::merge(dst, {&balls, &leaves, &trunks})) << dst.geterror();
  expect_same_image(deepcut::oiio::image(dst), deepcut::merge({cb, cl, ct}));

  const auto same_flat = [](const OIIO::ImageBuf& buf, const deepcut::Flat& flat) {
    // The same set: the OpenEXR loader lists channels alphabetically, OpenImageIO as R, G, B.
    std::vector<std::string> a = buf.spec().channelnames, b = flat.channel_names();
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
    for (const std::string& name : flat.channel_names())
      expect_flat_channel(buf, buf.spec().channelindex(name), flat, name);
  };
  ASSERT_TRUE(deepcut::oiio::merge_flat(dst, {&balls, &leaves, &trunks})) << dst.geterror();
  same_flat(dst, deepcut::merge_flat({cb, cl, ct}));
  ASSERT_TRUE(deepcut::oiio::cutout(dst, balls, {&leaves, &trunks})) << dst.geterror();
  same_flat(dst, deepcut::cutout(cb, {cl, ct}));

  ASSERT_TRUE(deepcut::oiio::cutout_deep(dst, balls, {&leaves, &trunks})) << dst.geterror();
  expect_same_image(deepcut::oiio::image(dst), deepcut::cutout_deep(cb, {cl, ct}));
  // deep_holdout keeps src's window (as ImageBufAlgo does); the C API's cutout covers the
  // holdout's too: compare over src's pixels.
  ASSERT_TRUE(deepcut::oiio::deep_holdout(dst, balls, leaves)) << dst.geterror();
  EXPECT_TRUE(same_xy(dst.roi(), balls.roi()));
  OIIO::ImageBuf reference;
  deepcut::oiio::to_imagebuf(reference, deepcut::cutout_deep(cb, {cl}), balls.spec());
  expect_same_deep(dst, reference, balls.roi());
}

TEST(OiioDropIns, RoiAndThreadsGiveTheSamePixels) {
  const Scene s;
  REQUIRE_DATA(s.balls, s.leaves);
  const OIIO::ImageBuf balls = read_deep(s.balls), leaves = read_deep(s.leaves);
  OIIO::ImageBuf one, many;
  ASSERT_TRUE(deepcut::oiio::deep_merge(one, balls, leaves, true, {}, 1)) << one.geterror();
  ASSERT_TRUE(deepcut::oiio::deep_merge(many, balls, leaves, true, {}, 2)) << many.geterror();
  expect_same_deep(one, many);

  const OIIO::ROI roi(100, 400, 50, 200);
  OIIO::ImageBuf part;
  ASSERT_TRUE(deepcut::oiio::deep_merge(part, balls, leaves, true, roi)) << part.geterror();
  EXPECT_TRUE(same_xy(part.roi(), roi));
  expect_same_deep(one, part, roi);

  // Flatten into an initialized flat image writes inside the ROI only.
  OIIO::ImageBuf whole, into;
  ASSERT_TRUE(deepcut::oiio::flatten(whole, balls)) << whole.geterror();
  ASSERT_TRUE(deepcut::oiio::flatten(into, balls)) << into.geterror();
  OIIO::ImageBufAlgo::zero(into);
  ASSERT_TRUE(deepcut::oiio::flatten(into, balls, roi)) << into.geterror();
  EXPECT_TRUE(same_xy(into.roi(), whole.roi()));
  std::size_t inside_diff = 0, outside_nonzero = 0;
  for (int y = into.ybegin(); y < into.yend(); ++y) {
    for (int x = into.xbegin(); x < into.xend(); ++x) {
      const bool in = roi.contains(x, y);
      for (int c = 0; c < into.nchannels(); ++c) {
        const float v = into.getchannel(x, y, 0, c), w = whole.getchannel(x, y, 0, c);
        if (in) inside_diff += std::memcmp(&v, &w, sizeof v) != 0;
        else outside_nonzero += v != 0.0f;
      }
    }
  }
  EXPECT_EQ(inside_diff, 0u);
  EXPECT_EQ(outside_nonzero, 0u);
}

TEST(OiioDropIns, ValueReturningFormsAsImageBufAlgos) {
  // The forms `ImageBuf r = ImageBufAlgo::deep_merge(a, b)` switch by namespace too.
  const OIIO::ImageBuf a = synthetic(12, 9, 4, 2), b = synthetic(12, 9, 4, 3);
  OIIO::ImageBuf merged, flat, held;
  ASSERT_TRUE(deepcut::oiio::deep_merge(merged, a, b)) << merged.geterror();
  ASSERT_TRUE(deepcut::oiio::flatten(flat, merged)) << flat.geterror();
  ASSERT_TRUE(deepcut::oiio::deep_holdout(held, a, b)) << held.geterror();
  const OIIO::ImageBuf m = deepcut::oiio::deep_merge(a, b), f = deepcut::oiio::flatten(m),
                       h = deepcut::oiio::deep_holdout(a, b);
  ASSERT_FALSE(m.has_error() || f.has_error() || h.has_error());
  expect_same_deep(merged, m);
  expect_same_deep(held, h);
  EXPECT_EQ(OIIO::ImageBufAlgo::compare(flat, f, 0.0f, 0.0f).nfail, 0u);
  const OIIO::ImageBuf bad = deepcut::oiio::flatten(OIIO::ImageBuf(OIIO::ImageSpec(2, 2, 4, OIIO::TypeDesc::FLOAT)));
  EXPECT_TRUE(bad.has_error());
  EXPECT_NE(bad.geterror().find("not deep"), std::string::npos);
}

// --- drop-ins against ImageBufAlgo where both mean the same --------------------------------

TEST(OiioDropInsVsImageBufAlgo, FlattenOfSortedDistinctPoints) {
  const OIIO::ImageBuf src = synthetic(40, 30, 8, 11, 5, -3);
  OIIO::ImageBuf ours, theirs;
  ASSERT_TRUE(deepcut::oiio::flatten(ours, src)) << ours.geterror();
  ASSERT_TRUE(OIIO::ImageBufAlgo::flatten(theirs, src)) << theirs.geterror();
  EXPECT_EQ(ours.spec().channelnames, theirs.spec().channelnames);
  EXPECT_EQ(ours.spec().format, theirs.spec().format);
  expect_rgba_near(ours, theirs, src);
}

TEST(OiioDropInsVsImageBufAlgo, DeepMergeOfDistinctPoints) {
  // Different windows, interleaved depths, opaque samples for the occlusion cull.
  const OIIO::ImageBuf a = synthetic(30, 20, 6, 21, 0, 0, 5), b = synthetic(25, 24, 6, 34, 4, -3, 7);
  for (const bool cull : {true, false}) {
    OIIO::ImageBuf ours, theirs;
    ASSERT_TRUE(deepcut::oiio::deep_merge(ours, a, b, cull)) << ours.geterror();
    ASSERT_TRUE(OIIO::ImageBufAlgo::deep_merge(theirs, a, b, cull)) << theirs.geterror();
    ASSERT_TRUE(same_xy(ours.roi(), theirs.roi()));
    // The same samples survive the cull: counts per pixel from ImageBufAlgo.
    std::size_t count_diff = 0;
    for (int64_t p = 0; p < theirs.deepdata()->pixels(); ++p)
      count_diff += ours.deepdata()->samples(p) != theirs.deepdata()->samples(p);
    EXPECT_EQ(count_diff, 0u) << "cull " << cull;
    OIIO::ImageBuf fo, ft;
    ASSERT_TRUE(OIIO::ImageBufAlgo::flatten(fo, ours));
    ASSERT_TRUE(OIIO::ImageBufAlgo::flatten(ft, theirs));
    expect_rgba_near(fo, ft, theirs);
  }
}

TEST(OiioDropInsVsImageBufAlgo, DeepHoldoutBehindAnOpaqueHoldout) {
  // ImageBufAlgo's holdout truncates behind the holdout's first opaque sample: a true cutout
  // where the holdout is one opaque point per pixel.
  const OIIO::ImageBuf src = synthetic(20, 10, 8, 5);
  OIIO::ImageSpec spec(20, 10, 5, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B", "A", "Z"};
  spec.alpha_channel = 3;
  spec.z_channel = 4;
  spec.deep = true;
  OIIO::ImageBuf holdout(spec);
  OIIO::DeepData& dd = *holdout.deepdata();
  std::vector<unsigned int> ones(200, 1);
  dd.set_all_samples(ones);
  for (int64_t p = 0; p < 200; ++p) {
    dd.set_deep_value(p, 3, 0, 1.0f);
    dd.set_deep_value(p, 4, 0, float(2.05 + (p % 9) * 0.8));
  }
  OIIO::ImageBuf ours, theirs, fo, ft;
  ASSERT_TRUE(deepcut::oiio::deep_holdout(ours, src, holdout)) << ours.geterror();
  ASSERT_TRUE(OIIO::ImageBufAlgo::deep_holdout(theirs, src, holdout)) << theirs.geterror();
  ASSERT_TRUE(OIIO::ImageBufAlgo::flatten(fo, ours));
  ASSERT_TRUE(OIIO::ImageBufAlgo::flatten(ft, theirs));
  expect_rgba_near(fo, ft, src);
  // And something was held out, so the comparison means something.
  OIIO::ImageBuf plain;
  ASSERT_TRUE(OIIO::ImageBufAlgo::flatten(plain, src));
  EXPECT_GT(OIIO::ImageBufAlgo::compare(plain, ft, 1e-6f, 1e-6f).nfail, 0u);
}

// --- bad input -------------------------------------------------------------------------------

/// Runs `call`, which must return false without throwing and leave a message containing `want`.
template <class Call>
void expect_refused(OIIO::ImageBuf& dst, const std::string& want, Call&& call) {
  bool ok = true;
  EXPECT_NO_THROW(ok = call());
  EXPECT_FALSE(ok);
  ASSERT_TRUE(dst.has_error());
  const std::string message = dst.geterror();
  EXPECT_NE(message.find(want), std::string::npos) << message;
}

TEST(OiioDropIns, BadInputReturnsFalseWithTheMessage) {
  OIIO::ImageBuf dst;
  OIIO::ImageBuf flat(OIIO::ImageSpec(4, 4, 4, OIIO::TypeDesc::FLOAT));
  expect_refused(dst, "not deep", [&] { return deepcut::oiio::flatten(dst, flat); });
  const OIIO::ImageBuf deep = synthetic(4, 4, 3, 1);
  expect_refused(dst, "not deep", [&] { return deepcut::oiio::deep_merge(dst, deep, flat); });
  const OIIO::ImageBuf none;
  expect_refused(dst, "deep_holdout", [&] { return deepcut::oiio::deep_holdout(dst, deep, none); });

  // No Z.
  OIIO::ImageSpec spec(2, 1, 4, OIIO::TypeDesc::FLOAT);
  spec.deep = true;
  OIIO::ImageBuf noz(spec);
  std::vector<unsigned int> counts{1, 0};
  noz.deepdata()->set_all_samples(counts);
  noz.deepdata()->set_deep_value(0, 3, 0, 0.5f);
  expect_refused(dst, "Z", [&] { return deepcut::oiio::flatten(dst, noz); });

  // NaN alpha.
  OIIO::ImageBuf nan = synthetic(3, 3, 2, 9);
  int64_t p = 0;
  while (nan.deepdata()->samples(p) == 0) ++p;
  nan.deepdata()->set_deep_value(p, 3, 0, std::numeric_limits<float>::quiet_NaN());
  expect_refused(dst, "NaN", [&] { return deepcut::oiio::merge(dst, {&nan, &deep}); });

  // A channel type deepcut does not take.
  OIIO::ImageSpec bytes(1, 1, 5, OIIO::TypeDesc::FLOAT);
  bytes.channelnames = {"R", "G", "B", "A", "Z"};
  bytes.channelformats = {OIIO::TypeDesc::UINT8, OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::FLOAT,
                          OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::FLOAT};
  bytes.deep = true;
  const OIIO::ImageBuf u8(bytes);
  expect_refused(dst, "uint8", [&] { return deepcut::oiio::cutout(dst, u8, {}); });

  // The adapters throw deepcut::Error instead.
  EXPECT_THROW(deepcut::oiio::image(flat), deepcut::Error);
}

}  // namespace
