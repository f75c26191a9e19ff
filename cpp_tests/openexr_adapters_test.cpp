// deepcut/openexr.hpp: the adapters between OpenEXR's deep frame buffers / DeepImage and
// deepcut images, and deepcut::openexr::Compositing inside CompositeDeepScanLine.
//
// References and tolerances, by check:
// - adapters: the OpenImageIO and OpenEXR loaders of cpp_tests/loaders.cpp; 0 (every sample's
//   bits, every channel);
// - Compositing against CompositeDeepScanLine without it, on the real scene where OpenEXR is
//   exact (point samples; a pixel fed by one source only if that source stores it front to
//   back, since OpenEXR sorts only when several sources meet; the ORDERED coincidence policy,
//   which is OpenEXR's): n float ulps of max(1, |value|) for a pixel of n samples (OpenEXR's
//   float over steps round at most twice each, deepcut rounds once from double);
// - Compositing on the conformance vectors: the oracle's answer within each case's own
//   tolerance (Case::allowed) widened by the rounding of the result to float (half an ulp,
//   2^-24 relative, plus FLT_MIN for subnormals: conformance_test.cpp's f32 bound), where
//   OpenEXR alone is not exact.
#include <deepcut/openexr.hpp>

#include "deep_view.hpp"
#include "loaders.hpp"
#include "test_data.hpp"
#include "vectors.hpp"

#include <OpenEXR/ImfCompositeDeepScanLine.h>
#include <OpenEXR/ImfDeepImageIO.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfPartType.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("deepcut_openexr_adapters_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

std::string scene(const std::string& n) {
  return n.find(".deep.") != std::string::npos ? test_data::file("openexr-test-images/" + n)
                                               : test_data::lowres(n);
}

/// Same window, counts, channel set and types, and bits of every sample of every channel.
void expect_same(const deepcut::Image& a, const deepcut::Image& b) {
  const DeepcutWindow wa = a.window(), wb = b.window();
  ASSERT_EQ(std::memcmp(&wa, &wb, sizeof wa), 0);
  ASSERT_EQ(a.sample_counts(), b.sample_counts());
  const std::vector<deepcut::ChannelInfo> ca = a.channels(), cb = b.channels();
  ASSERT_EQ(ca.size(), cb.size());
  for (const deepcut::ChannelInfo& c : ca) {
    const auto other = std::find_if(cb.begin(), cb.end(), [&](const auto& x) { return x.name == c.name; });
    ASSERT_NE(other, cb.end()) << c.name;
    ASSERT_EQ(other->type, c.type) << c.name;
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

class OpenExrAdapters : public ::testing::TestWithParam<const char*> {};

TEST_P(OpenExrAdapters, DeepImageAndFrameBufferRoundTripLosslessly) {
  const std::string path = scene(GetParam());
  REQUIRE_DATA(path);
  const deepcut::Image reference = loaders::load_oiio(path);

  Imf::DeepImage deep;
  Imf::loadDeepImage(path, deep);
  const deepcut::Image from_deep = deepcut::openexr::image(deep);
  expect_same(from_deep, reference);

  Imf::DeepImage again;
  deepcut::openexr::to_deep_image(again, from_deep);
  expect_same(deepcut::openexr::image(again), reference);

  // Out through FrameBuffer to a file, back through the OpenEXR loader.
  const deepcut::openexr::FrameBuffer buffers(from_deep);
  expect_same(deepcut::openexr::image(buffers.frame_buffer(), buffers.data_window()), reference);
  const TempDir dir;
  const std::string out = dir.file("round_trip.exr");
  {
    Imf::Header header(buffers.data_window(), buffers.data_window());
    header.setType(Imf::DEEPSCANLINE);
    header.compression() = Imf::ZIPS_COMPRESSION;
    header.channels() = buffers.channel_list();
    Imf::DeepScanLineOutputFile file(out.c_str(), header);
    file.setFrameBuffer(buffers.frame_buffer());
    file.writePixels(buffers.data_window().max.y - buffers.data_window().min.y + 1);
  }
  expect_same(loaders::load_openexr(out), reference);
}

TEST_P(OpenExrAdapters, StridedFrameBufferIsReadAtItsStrides) {
  // Column-major pointer tables and counts interleaved with padding: the adapter must follow
  // the slices' strides, not assume OpenEXR's usual layout.
  const std::string path = scene(GetParam());
  REQUIRE_DATA(path);
  Imf::DeepScanLineInputFile file(path.c_str());
  const Imath::Box2i dw = file.header().dataWindow();
  const std::size_t w = std::size_t(dw.max.x - dw.min.x + 1), h = std::size_t(dw.max.y - dw.min.y + 1);
  std::vector<unsigned int> counts(w * h * 2, 0xdeadbeef);  // every other slot used
  const std::ptrdiff_t cx = 2 * sizeof(unsigned int), cy = std::ptrdiff_t(w) * cx;
  char* cbase = reinterpret_cast<char*>(counts.data()) - dw.min.x * cx - dw.min.y * cy;
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, cbase, cx, cy));
  struct Channel {
    std::string name;
    Imf::PixelType type;
    std::vector<char*> table;
    std::vector<std::vector<char>> samples;
  };
  std::vector<Channel> channels;
  for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it)
    channels.push_back({it.name(), it.channel().type, std::vector<char*>(w * h), {}});
  const std::ptrdiff_t px = std::ptrdiff_t(h * sizeof(char*)), py = sizeof(char*);
  for (Channel& c : channels) {
    char* base = reinterpret_cast<char*>(c.table.data()) - dw.min.x * px - dw.min.y * py;
    fb.insert(c.name, Imf::DeepSlice(c.type, base, px, py, c.type == Imf::HALF ? 2 : 4));
  }
  file.setFrameBuffer(fb);
  file.readPixelSampleCounts(dw.min.y, dw.max.y);
  for (Channel& c : channels) {
    c.samples.resize(w * h);
    for (std::size_t x = 0; x < w; ++x) {
      for (std::size_t y = 0; y < h; ++y) {
        c.samples[x * h + y].resize(counts[(y * w + x) * 2] * (c.type == Imf::HALF ? 2 : 4) + 1);
        c.table[x * h + y] = c.samples[x * h + y].data();
      }
    }
  }
  file.readPixels(dw.min.y, dw.max.y);
  expect_same(deepcut::openexr::image(fb, dw), loaders::load_oiio(path));
}

INSTANTIATE_TEST_SUITE_P(RealFiles, OpenExrAdapters,
                         ::testing::Values("Balls.exr", "Trunks.exr", "11.deep.exr", "64.deep.exr"),
                         [](const auto& info) {
                           std::string n = info.param;
                           n.erase(std::remove_if(n.begin(), n.end(), [](char c) { return !std::isalnum(c); }), n.end());
                           return n;
                         });

TEST(OpenExrAdapters, BadFrameBuffersThrowDeepcutErrors) {
  Imf::DeepFrameBuffer none;
  EXPECT_THROW(deepcut::openexr::image(none, Imath::Box2i(Imath::V2i(0, 0), Imath::V2i(1, 1))), deepcut::Error);
  // Counts and an A channel, but no Z.
  unsigned int count = 1;
  float a = 0.5f;
  float* pa = &a;
  Imf::DeepFrameBuffer noz;
  noz.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(&count), 0, 0));
  noz.insert("A", Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(&pa), 0, 0, sizeof(float)));
  EXPECT_THROW(deepcut::openexr::image(noz, Imath::Box2i(Imath::V2i(0, 0), Imath::V2i(0, 0))), deepcut::Error);
}

// --- Compositing inside CompositeDeepScanLine ----------------------------------------------

const char* const kRgba[4] = {"R", "G", "B", "A"};

/// CompositeDeepScanLine over `paths`, rows [y0, y1] of `dw`, R G B A as float; with
/// `compositing` when given.
std::vector<std::vector<float>> composite(const std::vector<std::string>& paths, const Imath::Box2i& dw,
                                          int y0, int y1, Imf::DeepCompositing* compositing,
                                          const std::vector<std::string>& names = {"R", "G", "B", "A"}) {
  std::vector<std::unique_ptr<Imf::DeepScanLineInputFile>> files;
  Imf::CompositeDeepScanLine comp;
  for (const std::string& p : paths) {
    files.push_back(std::make_unique<Imf::DeepScanLineInputFile>(p.c_str()));
    comp.addSource(files.back().get());
  }
  if (compositing) comp.setCompositing(compositing);
  const std::size_t w = std::size_t(dw.max.x - dw.min.x + 1), h = std::size_t(y1 - y0 + 1);
  std::vector<std::vector<float>> out(names.size(), std::vector<float>(w * h, -1.0f));
  Imf::FrameBuffer fb;
  for (std::size_t c = 0; c < names.size(); ++c) {
    char* base = reinterpret_cast<char*>(out[c].data()) -
                 (std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(y0) * std::ptrdiff_t(w)) * std::ptrdiff_t(sizeof(float));
    fb.insert(names[c], Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * w));
  }
  comp.setFrameBuffer(fb);
  comp.readPixels(y0, y1);
  return out;
}

TEST(OpenExrCompositing, EqualsCompositeDeepScanLineWhereOpenExrIsExact) {
  const std::vector<std::string> names = {"Balls.exr", "Leaves.exr", "Trunks.exr"};
  std::vector<std::string> paths;
  for (const std::string& n : names) paths.push_back(test_data::lowres(n));
  REQUIRE_DATA(paths[0], paths[1], paths[2]);
  std::vector<deepcut::Image> images;
  std::vector<DeepView> views;
  for (const std::string& p : paths) images.push_back(loaders::load_openexr(p));
  for (const deepcut::Image& i : images) views.emplace_back(i);
  // CompositeDeepScanLine throws when sources' windows differ vertically: the common rows,
  // over the union of the columns.
  Imath::Box2i dw = Imf::DeepScanLineInputFile(paths[0].c_str()).header().dataWindow();
  int y0 = dw.min.y, y1 = dw.max.y;
  for (const std::string& p : paths) {
    const Imath::Box2i d = Imf::DeepScanLineInputFile(p.c_str()).header().dataWindow();
    dw.extendBy(d);
    y0 = std::max(y0, d.min.y);
    y1 = std::min(y1, d.max.y);
  }
  ASSERT_LE(y0, y1);

  DeepcutOptions ordered = deepcut::default_options();
  ordered.coincidence = DEEPCUT_COINCIDENCE_ORDERED;
  deepcut::openexr::Compositing plug_in(&ordered);
  const auto ours = composite(paths, dw, y0, y1, &plug_in);
  const auto theirs = composite(paths, dw, y0, y1, nullptr);
  EXPECT_EQ(plug_in.failures(), 0u) << plug_in.error();

  const std::size_t w = std::size_t(dw.max.x - dw.min.x + 1);
  std::size_t compared = 0, excluded = 0, failures = 0, nonempty = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = dw.min.x; x <= dw.max.x; ++x) {
      uint32_t n = 0;
      int sources = 0;
      const DeepView* only = nullptr;
      for (const DeepView& v : views) {
        n += v.count(x, y);
        if (v.count(x, y)) {
          ++sources;
          only = &v;
        }
      }
      if (sources == 1 && !sorted_z(*only, x, y)) {
        ++excluded;
        continue;
      }
      nonempty += n > 0;
      const std::size_t i = std::size_t(y - y0) * w + std::size_t(x - dw.min.x);
      for (int c = 0; c < 4; ++c) {
        const float a = ours[std::size_t(c)][i], b = theirs[std::size_t(c)][i];
        const double ulp = FLT_EPSILON * std::max({1.0f, std::fabs(a), std::fabs(b)});
        ++compared;
        if (!(std::fabs(double(a) - b) <= std::max(1u, n) * ulp) && ++failures <= 10)
          ADD_FAILURE() << "pixel " << x << "," << y << " " << kRgba[c] << ": deepcut " << a
                        << ", OpenEXR " << b << " (" << n << " samples)";
      }
    }
  }
  EXPECT_GT(nonempty, 1000u);
  std::cout << "[figures] Compositing vs CompositeDeepScanLine: " << compared / 4 << " pixels compared ("
            << nonempty << " non-empty), " << excluded << " excluded (one unsorted source)" << std::endl;
}

/// A one-pixel deep scanline file of FLOAT channels `names` holding `in` (missing colours 0,
/// missing ZBack = Z, missing AR/AG/AB = A).
void write_case_input(const std::string& path, const vectors::Input& in, const std::vector<std::string>& names) {
  std::vector<std::vector<float>> cols;
  for (const std::string& n : names) {
    const std::vector<float>* col = in.column(n);
    if (!col && n == "ZBack") col = in.column("Z");
    if (!col && (n == "AR" || n == "AG" || n == "AB")) col = in.column("A");
    cols.push_back(col ? *col : std::vector<float>(in.count, 0.0f));
  }
  Imf::Header header(1, 1);
  header.setType(Imf::DEEPSCANLINE);
  header.compression() = Imf::NO_COMPRESSION;
  for (const std::string& n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
  Imf::DeepScanLineOutputFile file(path.c_str(), header);
  Imf::DeepFrameBuffer fb;
  unsigned int count = in.count;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(&count), 0, 0));
  std::vector<float*> pointers(names.size());
  for (std::size_t c = 0; c < names.size(); ++c) {
    pointers[c] = cols[c].data();
    fb.insert(names[c], Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(&pointers[c]), 0, 0, sizeof(float)));
  }
  file.setFrameBuffer(fb);
  file.writePixels(1);
}

TEST(OpenExrCompositing, GivesTheOraclesAnswersOnTheConformanceVectors) {
  const std::vector<vectors::Case> cases = vectors::load();
  const TempDir dir;
  std::size_t run = 0, openexr_wrong = 0;
  for (const vectors::Case& c : cases) {
    if (c.has_holdout() || !c.known_failure.empty()) continue;  // no holdouts in OpenEXR
    // OpenEXR hands a compositor samples, not the files they came from: one model per call.
    if (c.mixes_models() || c.sliced) continue;  // and no depth slices
    bool writable = true;
    std::set<std::string> present;
    for (const vectors::Input& in : c.inputs) {
      present.insert(in.channels.begin(), in.channels.end());
      writable = writable && (in.count == 0 || (in.column("A") && in.column("Z")));
    }
    if (!writable) continue;
    const vectors::Answers answers = vectors::run_deepcut(c);
    if (!answers.refused.empty()) continue;  // deepcut refuses the input: nothing to composite
    std::vector<std::string> names{"R", "G", "B", "A"};
    if (present.count("AR") || present.count("AG") || present.count("AB")) names.insert(names.end(), {"AR", "AG", "AB"});
    names.push_back("Z");
    if (present.count("ZBack")) names.push_back("ZBack");
    std::vector<std::string> paths;
    for (std::size_t i = 0; i < c.inputs.size(); ++i) {
      paths.push_back(dir.file(c.name + "_" + std::to_string(i) + ".exr"));
      write_case_input(paths.back(), c.inputs[i], names);
    }
    std::vector<std::string> wanted;
    for (const vectors::Expected& e : c.expected)
      if (e.channel != "Z" && std::find(names.begin(), names.end(), e.channel) != names.end()) wanted.push_back(e.channel);
    if (wanted.empty()) continue;
    const Imath::Box2i one(Imath::V2i(0, 0), Imath::V2i(0, 0));
    deepcut::openexr::Compositing plug_in(&c.options);
    const auto ours = composite(paths, one, 0, 0, &plug_in, wanted);
    const auto theirs = composite(paths, one, 0, 0, nullptr, wanted);
    EXPECT_EQ(plug_in.failures(), 0u) << c.name << ": " << plug_in.error();
    bool wrong = false;
    for (std::size_t k = 0; k < wanted.size(); ++k) {
      const auto e = std::find_if(c.expected.begin(), c.expected.end(), [&](const auto& x) { return x.channel == wanted[k]; });
      const double allowed = c.allowed(e->value) + std::fabs(e->value) * std::ldexp(1.0, -24) + double(FLT_MIN);
      EXPECT_LE(std::fabs(double(ours[k][0]) - e->value), allowed)
          << c.name << " " << wanted[k] << ": deepcut through OpenEXR " << ours[k][0] << ", oracle " << e->text
          << " (" << c.why << ")";
      wrong = wrong || !(std::fabs(double(theirs[k][0]) - e->value) <= allowed);
    }
    ++run;
    openexr_wrong += wrong;
  }
  // The vectors hold overlapping volumes, which OpenEXR alone composites wrongly: the check
  // above is exercised where the plug-in matters.
  EXPECT_GT(run, 10u);
  EXPECT_GT(openexr_wrong, 0u);
  std::cout << "[figures] Compositing on the conformance vectors: " << run << " cases through CompositeDeepScanLine, "
            << openexr_wrong << " of them wrong without the plug-in" << std::endl;
}

TEST(OpenExrCompositing, BadSamplesAreRecordedNotThrown) {
  const TempDir dir;
  vectors::Input in;
  in.channels = {"R", "A", "Z"};
  in.columns = {{0.5f}, {std::numeric_limits<float>::quiet_NaN()}, {1.0f}};
  in.count = 1;
  const std::string path = dir.file("nan.exr");
  write_case_input(path, in, {"R", "G", "B", "A", "Z"});
  deepcut::openexr::Compositing plug_in;
  std::vector<std::vector<float>> out;
  EXPECT_NO_THROW(out = composite({path}, Imath::Box2i(Imath::V2i(0, 0), Imath::V2i(0, 0)), 0, 0, &plug_in));
  EXPECT_EQ(plug_in.failures(), 1u);
  EXPECT_NE(plug_in.error().find("NaN"), std::string::npos) << plug_in.error();
  ASSERT_EQ(out.size(), 4u);
  for (const auto& channel : out) EXPECT_EQ(channel[0], 0.0f);
}

}  // namespace
