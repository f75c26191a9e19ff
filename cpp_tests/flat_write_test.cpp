// deepcut's flat EXR writer read back by OpenEXR (Imf::InputFile) and OpenImageIO: every value
// of every channel bit for bit, HALF and FLOAT, on windows away from the origin whose heights
// are and are not multiples of the 16 scanlines of a ZIP block; the header as written.
#include <deepcut.hpp>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfLineOrder.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cfloat>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("deepcut_flat_write_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// Values that test the writer's rounding and bytes: signed zeros, half's largest finite and
// the first value rounding past it, half and float subnormals, ties rounding to even.
const float kEdges[] = {0.0f,    -0.0f,   1.0f,     -1.0f,     0.1f,    1.0f / 3.0f, 65504.0f, 65519.0f,
                        65520.0f, 1e5f,   -7e4f,    6e-8f,     3e-5f,   1e-10f,      1e-40f,   FLT_MAX,
                        -FLT_MAX, 2049.0f, 2051.0f, -1025.5f,  0.5f + 0x1p-12f, 123456.78f};

// A deep image with one opaque sample per pixel (a few pixels empty), so the flat colours are
// the sample colours: R, G, B, A, Z, a colour with a long name (over 31 bytes: the long-names
// flag) and one whose name sorts first, given out of name order.
struct Scene {
  DeepcutWindow window;
  std::vector<uint32_t> counts;
  std::vector<std::string> names{"Z", "R", "diffuse.colour.of.the.first.bounce", "A", "G", "B", "0mask"};
  std::vector<std::vector<float>> values;

  Scene(DeepcutWindow w, uint32_t seed) : window(w), values(names.size()) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(-2.f, 2.f);
    const std::size_t pixels = deepcut::pixel_count(w);
    std::size_t edge = 0;
    for (std::size_t p = 0; p < pixels; ++p) {
      counts.push_back(rng() % 11 == 0 ? 0 : 1);
      if (!counts.back()) continue;
      for (std::size_t c = 0; c < names.size(); ++c) {
        float v = rng() % 3 == 0 ? kEdges[edge++ % std::size(kEdges)] : unit(rng) * 100.f;
        if (names[c] == "A") v = 1.0f;
        if (names[c] == "Z") v = std::abs(v) + 1.0f;
        values[c].push_back(v);
      }
    }
  }

  deepcut::Image image() const {
    std::vector<DeepcutChannel> channels;
    for (std::size_t c = 0; c < names.size(); ++c) {
      channels.push_back(deepcut::contiguous_channel(names[c].c_str(), DEEPCUT_TYPE_FLOAT, values[c].data()));
    }
    DeepcutImageDesc d{};
    d.window = window;
    d.counts = counts.data();
    d.channels = channels.data();
    d.channel_count = channels.size();
    d.value_policy = DEEPCUT_VALUES_REJECT;
    return deepcut::Image::create(d);
  }
};

// The bits the file should hold for `v`: the half rounding of OpenEXR's Imath, or the float's.
uint32_t want_bits(float v, bool as_half) {
  if (as_half) return Imath::half(v).bits();
  uint32_t b = 0;
  std::memcpy(&b, &v, 4);
  return b;
}

// Each channel of `path` as stored, through Imf::InputFile, indexed like `names`.
std::vector<std::vector<uint32_t>> read_openexr(const std::string& path, const std::vector<std::string>& names,
                                                bool as_half) {
  Imf::InputFile file(path.c_str());
  const Imath::Box2i dw = file.header().dataWindow();
  const std::size_t width = std::size_t(dw.max.x - dw.min.x + 1);
  const std::size_t pixels = width * std::size_t(dw.max.y - dw.min.y + 1);
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);
  std::vector<std::vector<uint16_t>> halves(names.size(), std::vector<uint16_t>(pixels));
  std::vector<std::vector<uint32_t>> out(names.size(), std::vector<uint32_t>(pixels));
  Imf::FrameBuffer fb;
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (as_half) {
      fb.insert(names[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves[c].data()) - origin * 2, 2, 2 * width));
    } else {
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(out[c].data()) - origin * 4, 4, 4 * width));
    }
  }
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  if (as_half) {
    for (std::size_t c = 0; c < names.size(); ++c) std::copy(halves[c].begin(), halves[c].end(), out[c].begin());
  }
  return out;
}

// Each channel of `path` as stored, through OpenImageIO (which orders channels its own way).
std::vector<std::vector<uint32_t>> read_oiio(const std::string& path, const std::vector<std::string>& names,
                                             bool as_half) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error("OpenImageIO cannot open " + path + ": " + OIIO::geterror());
  const OIIO::ImageSpec spec = in->spec();
  const std::size_t pixels = std::size_t(spec.width) * std::size_t(spec.height);
  const std::size_t n = std::size_t(spec.nchannels);
  const std::size_t size = as_half ? 2 : 4;
  std::vector<unsigned char> all(pixels * n * size);
  if (!in->read_image(0, 0, 0, spec.nchannels, as_half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT,
                      all.data())) {
    throw std::runtime_error("OpenImageIO cannot read " + path + ": " + in->geterror());
  }
  std::vector<std::vector<uint32_t>> out(names.size(), std::vector<uint32_t>(pixels, 0xdeadbeef));
  for (std::size_t c = 0; c < names.size(); ++c) {
    const auto at = std::find(spec.channelnames.begin(), spec.channelnames.end(), names[c]);
    if (at == spec.channelnames.end()) continue;  // leaves the marker: a mismatch
    const std::size_t k = std::size_t(at - spec.channelnames.begin());
    for (std::size_t p = 0; p < pixels; ++p) {
      uint32_t v = 0;
      std::memcpy(&v, &all[(p * n + k) * size], size);
      out[c][p] = v;
    }
  }
  return out;
}

struct Mismatches {
  uint64_t count = 0;
  std::string first;
  void check(const std::string& what, uint32_t want, uint32_t got) {
    if (want == got) return;
    if (count++ == 0) {
      std::ostringstream s;
      s << what << ": want 0x" << std::hex << want << ", file 0x" << got;
      first = s.str();
    }
  }
};

}  // namespace

TEST(FlatWrite, EveryValueReadsBackBitForBitInOpenExrAndOpenImageIo) {
  TempDir tmp;
  // Heights 1, 15, 16, 17, 33, 48 and 50; origins negative, positive and zero.
  const DeepcutWindow windows[] = {{-5, -3, 10, -3},   {7, 20, 39, 34},     {-40, -16, -1, -1}, {3, 100, 4, 116},
                                   {0, 0, 0, 32},      {-13, 5, 250, 52},   {1000, -77, 1030, -28}};
  uint64_t files = 0, values = 0;
  Mismatches openexr, oiio;
  uint32_t seed = 1;
  for (const DeepcutWindow& w : windows) {
    const Scene scene(w, seed++);
    const deepcut::Flat flat = deepcut::flatten(scene.image());
    const DeepcutWindow fw = flat.window();
    ASSERT_EQ(std::make_tuple(fw.x_min, fw.y_min, fw.x_max, fw.y_max),
              std::make_tuple(w.x_min, w.y_min, w.x_max, w.y_max));
    const std::vector<std::string> names = flat.channel_names();
    std::vector<std::string> sorted = names;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t width = std::size_t(w.x_max - w.x_min + 1);
    for (const bool as_half : {true, false}) {
      const std::string path = (tmp.path / ("flat_" + std::to_string(files) + ".exr")).string();
      ASSERT_EQ(deepcut_write_flat_exr(flat.get(), path.c_str(), as_half ? 1 : 0), DEEPCUT_STATUS_OK)
          << deepcut_last_error();
      ++files;
      {
        Imf::InputFile file(path.c_str());
        const Imf::Header& h = file.header();
        const Imath::Box2i dw = h.dataWindow();
        EXPECT_EQ(dw, Imath::Box2i(Imath::V2i(w.x_min, w.y_min), Imath::V2i(w.x_max, w.y_max)));
        EXPECT_EQ(h.displayWindow(), dw);
        EXPECT_EQ(h.compression(), Imf::ZIP_COMPRESSION);
        EXPECT_EQ(h.lineOrder(), Imf::INCREASING_Y);
        EXPECT_EQ(h.pixelAspectRatio(), 1.0f);
        EXPECT_EQ(h.screenWindowWidth(), 1.0f);
        EXPECT_EQ(h.screenWindowCenter(), Imath::V2f(0.0f, 0.0f));
        std::vector<std::string> file_names;
        for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
          file_names.push_back(it.name());
          EXPECT_EQ(it.channel().type, as_half ? Imf::HALF : Imf::FLOAT) << it.name();
        }
        EXPECT_EQ(file_names, sorted);
      }
      const auto by_openexr = read_openexr(path, names, as_half);
      const auto by_oiio = read_oiio(path, names, as_half);
      for (std::size_t c = 0; c < names.size(); ++c) {
        const std::vector<float> v = flat.read(names[c]);
        for (std::size_t p = 0; p < v.size(); ++p) {
          std::ostringstream what;
          what << path << " " << names[c] << " at (" << w.x_min + int(p % width) << ", " << w.y_min + int(p / width)
               << ")";
          const uint32_t want = want_bits(v[p], as_half);
          openexr.check(what.str(), want, by_openexr[c][p]);
          oiio.check(what.str(), want, by_oiio[c][p]);
        }
        values += v.size();
      }
    }
  }
  EXPECT_EQ(openexr.count, 0u) << openexr.first;
  EXPECT_EQ(oiio.count, 0u) << oiio.first;
  std::cout << "[figures] flat writer: " << files << " files (half and float, heights 1 to 50) read by OpenEXR and "
            << "OpenImageIO, " << values << " values each, mismatches " << openexr.count << " / " << oiio.count
            << std::endl;
}
