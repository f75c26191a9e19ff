// deepcut's own EXR reader and writer against OpenEXR 3.1 and OpenImageIO, bit for bit:
//  - every deep file of the data folder (Damaged/ aside) that OpenEXR reads, deepcut reads to
//    the same window, counts and samples of every channel;
//  - synthetic files OpenEXR writes (deep tiled with mip levels, multipart) likewise;
//  - what deepcut writes (NONE, RLE, ZIPS) reads back identically through OpenEXR and
//    OpenImageIO, and its flat files through Imf::InputFile;
//  - every damaged file is refused, with a message, in under a second, with bounded memory.
#include "test_data.hpp"

#include <deepcut.hpp>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputPart.h>
#include <OpenEXR/ImfDeepScanLineOutputPart.h>
#include <OpenEXR/ImfDeepTiledInputPart.h>
#include <OpenEXR/ImfDeepTiledOutputPart.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfOutputPart.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfTileDescription.h>
// OpenImageIO: imageio.h before deepdata.h.
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/deepdata.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// --- one deep part in memory, whoever read it -------------------------------------------------

struct Chan {
  std::string name;
  DeepcutSampleType type;
  std::vector<unsigned char> data;  // every sample in pixel order, little-endian, file type
};

struct Deep {
  DeepcutWindow window{};
  std::vector<uint32_t> counts;  // row-major
  std::vector<Chan> channels;    // sorted by name

  std::size_t width() const { return std::size_t(window.x_max - window.x_min + 1); }
  std::size_t height() const { return std::size_t(window.y_max - window.y_min + 1); }
  uint64_t total() const {
    uint64_t n = 0;
    for (uint32_t c : counts) n += c;
    return n;
  }
};

std::size_t type_size(DeepcutSampleType t) { return t == DEEPCUT_TYPE_HALF ? 2 : 4; }

DeepcutSampleType from_exr(Imf::PixelType t) {
  switch (t) {
    case Imf::UINT: return DEEPCUT_TYPE_UINT;
    case Imf::HALF: return DEEPCUT_TYPE_HALF;
    case Imf::FLOAT: return DEEPCUT_TYPE_FLOAT;
    default: throw std::runtime_error("unknown OpenEXR pixel type");
  }
}

Imf::PixelType to_exr(DeepcutSampleType t) {
  return t == DEEPCUT_TYPE_UINT ? Imf::UINT : t == DEEPCUT_TYPE_HALF ? Imf::HALF : Imf::FLOAT;
}

const char* type_name(DeepcutSampleType t) {
  return t == DEEPCUT_TYPE_UINT ? "UINT" : t == DEEPCUT_TYPE_HALF ? "HALF" : "FLOAT";
}

void sort_channels(Deep& d) {
  std::sort(d.channels.begin(), d.channels.end(),
            [](const Chan& a, const Chan& b) { return a.name < b.name; });
}

// OpenEXR's per-pixel pointer tables into one allocation per channel.
struct PointerTables {
  std::vector<std::vector<char*>> tables;
};

// Points every entry of `pt` at its pixel's first sample in `d`'s channel buffers.
void fill_pointers(Deep& d, PointerTables& pt) {
  for (std::size_t c = 0; c < d.channels.size(); ++c) {
    Chan& ch = d.channels[c];
    const std::size_t ts = type_size(ch.type);
    std::size_t at = 0;
    for (std::size_t p = 0; p < d.counts.size(); ++p) {
      pt.tables[c][p] = d.counts[p] ? reinterpret_cast<char*>(ch.data.data()) + at * ts : nullptr;
      at += d.counts[p];
    }
  }
}

// Sets `fb` up to address `d`: its counts and, through `pt`, the per-pixel pointers of every
// channel (filled now when `point_samples`, else later by fill_pointers: OpenEXR forgets the
// counts it read when it is given a new frame buffer).
void frame_buffer(Deep& d, Imf::DeepFrameBuffer& fb, PointerTables& pt, bool point_samples) {
  const std::size_t width = d.width(), pixels = d.counts.size();
  const std::ptrdiff_t origin =
      std::ptrdiff_t(d.window.x_min) + std::ptrdiff_t(d.window.y_min) * std::ptrdiff_t(width);
  fb.insertSampleCountSlice(Imf::Slice(
      Imf::UINT, reinterpret_cast<char*>(d.counts.data()) - origin * std::ptrdiff_t(sizeof(uint32_t)),
      sizeof(uint32_t), sizeof(uint32_t) * width));
  pt.tables.assign(d.channels.size(), std::vector<char*>(pixels, nullptr));
  if (point_samples) fill_pointers(d, pt);
  for (std::size_t c = 0; c < d.channels.size(); ++c) {
    Chan& ch = d.channels[c];
    fb.insert(ch.name,
              Imf::DeepSlice(to_exr(ch.type),
                             reinterpret_cast<char*>(pt.tables[c].data()) -
                                 origin * std::ptrdiff_t(sizeof(char*)),
                             sizeof(char*), sizeof(char*) * width, type_size(ch.type)));
  }
}

void allocate_samples(Deep& d) {
  const uint64_t total = d.total();
  for (Chan& c : d.channels) c.data.assign(std::size_t(total) * type_size(c.type), 0);
}

// Level 0 of part `index` through OpenEXR: DeepScanLineInputPart or DeepTiledInputPart.
Deep read_openexr(Imf::MultiPartInputFile& file, int index) {
  const Imf::Header& h = file.header(index);
  const Imath::Box2i dw = h.dataWindow();
  Deep d;
  d.window = DeepcutWindow{dw.min.x, dw.min.y, dw.max.x, dw.max.y};
  d.counts.assign(d.width() * d.height(), 0);
  for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
    d.channels.push_back({it.name(), from_exr(it.channel().type), {}});
  }
  sort_channels(d);
  Imf::DeepFrameBuffer fb;
  PointerTables pt;
  frame_buffer(d, fb, pt, false);
  if (h.type() == Imf::DEEPSCANLINE) {
    Imf::DeepScanLineInputPart part(file, index);
    part.setFrameBuffer(fb);
    part.readPixelSampleCounts(dw.min.y, dw.max.y);
    allocate_samples(d);
    fill_pointers(d, pt);
    part.readPixels(dw.min.y, dw.max.y);
  } else if (h.type() == Imf::DEEPTILE) {
    Imf::DeepTiledInputPart part(file, index);
    part.setFrameBuffer(fb);
    const int nx = part.numXTiles(0), ny = part.numYTiles(0);
    part.readPixelSampleCounts(0, nx - 1, 0, ny - 1, 0, 0);
    allocate_samples(d);
    fill_pointers(d, pt);
    part.readTiles(0, nx - 1, 0, ny - 1, 0, 0);
  } else {
    throw std::runtime_error("part " + std::to_string(index) + " is not deep");
  }
  return d;
}

Deep read_openexr(const std::string& path, int index = 0) {
  Imf::MultiPartInputFile file(path.c_str());
  return read_openexr(file, index);
}

// ImageInput::read_native_deep_image of subimage 0.
Deep read_oiio(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error("OpenImageIO cannot open " + path + ": " + OIIO::geterror());
  const OIIO::ImageSpec spec = in->spec();
  if (!spec.deep) throw std::runtime_error(path + " is not deep for OpenImageIO");
  OIIO::DeepData dd;
  if (!in->read_native_deep_image(0, 0, dd)) {
    throw std::runtime_error("OpenImageIO cannot read " + path + ": " + in->geterror());
  }
  Deep d;
  d.window = DeepcutWindow{spec.x, spec.y, spec.x + spec.width - 1, spec.y + spec.height - 1};
  const int64_t pixels = dd.pixels();
  if (uint64_t(pixels) != d.width() * d.height()) throw std::runtime_error("DeepData size");
  d.counts.resize(std::size_t(pixels));
  for (int64_t p = 0; p < pixels; ++p) d.counts[std::size_t(p)] = uint32_t(dd.samples(p));
  for (int c = 0; c < dd.channels(); ++c) {
    const OIIO::TypeDesc t = dd.channeltype(c);
    const DeepcutSampleType type = t == OIIO::TypeDesc::UINT   ? DEEPCUT_TYPE_UINT
                                   : t == OIIO::TypeDesc::HALF ? DEEPCUT_TYPE_HALF
                                   : t == OIIO::TypeDesc::FLOAT
                                       ? DEEPCUT_TYPE_FLOAT
                                       : throw std::runtime_error("OpenImageIO channel type " +
                                                                  std::string(t.c_str()));
    Chan ch{spec.channelnames[std::size_t(c)], type, {}};
    const std::size_t ts = type_size(type);
    ch.data.reserve(std::size_t(d.total()) * ts);
    for (int64_t p = 0; p < pixels; ++p) {
      for (uint32_t s = 0; s < d.counts[std::size_t(p)]; ++s) {
        const auto* at = static_cast<const unsigned char*>(dd.data_ptr(p, c, int(s)));
        ch.data.insert(ch.data.end(), at, at + ts);
      }
    }
    d.channels.push_back(std::move(ch));
  }
  sort_channels(d);
  return d;
}

// A deepcut image, every channel read back as its stored type.
Deep from_deepcut(const deepcut::Image& img) {
  Deep d;
  d.window = img.window();
  d.counts = img.sample_counts();
  for (const deepcut::ChannelInfo& c : img.channels()) {
    Chan ch{c.name, c.type, {}};
    auto bytes = [&ch](const auto& v) {
      const auto* p = reinterpret_cast<const unsigned char*>(v.data());
      ch.data.assign(p, p + v.size() * sizeof(v[0]));
    };
    if (c.type == DEEPCUT_TYPE_UINT) {
      bytes(img.read_uint(c.name));
    } else if (c.type == DEEPCUT_TYPE_HALF) {
      bytes(img.read_half(c.name));
    } else {
      bytes(img.read_float(c.name));
    }
    d.channels.push_back(std::move(ch));
  }
  sort_channels(d);
  return d;
}

// A deepcut image of `d`'s buffers (each channel created as its type), values refused if bad.
deepcut::Image to_deepcut(const Deep& d) {
  std::vector<DeepcutChannel> descs;
  for (const Chan& c : d.channels) {
    descs.push_back(deepcut::contiguous_channel(c.name.c_str(), c.type, c.data.data()));
  }
  DeepcutImageDesc desc{};
  desc.window = d.window;
  desc.counts = d.counts.data();
  desc.channels = descs.data();
  desc.channel_count = descs.size();
  desc.value_policy = DEEPCUT_VALUES_REJECT;
  return deepcut::Image::create(desc);
}

// How `b` differs from `a`: "" when identical; `*mismatches` gains one per differing window,
// channel list, pixel count and sample value.
std::string compare(const Deep& a, const Deep& b, uint64_t* mismatches) {
  std::ostringstream first;
  uint64_t n = 0;
  auto note = [&](const std::string& s) {
    if (first.tellp() == 0) first << s;
    ++n;
  };
  if (std::memcmp(&a.window, &b.window, sizeof a.window) != 0) {
    std::ostringstream s;
    s << "window (" << a.window.x_min << "," << a.window.y_min << ")-(" << a.window.x_max << ","
      << a.window.y_max << ") vs (" << b.window.x_min << "," << b.window.y_min << ")-("
      << b.window.x_max << "," << b.window.y_max << ")";
    note(s.str());
    *mismatches += n;
    return first.str();
  }
  for (std::size_t p = 0; p < a.counts.size(); ++p) {
    if (a.counts[p] != b.counts[p]) {
      note("count of pixel (" + std::to_string(a.window.x_min + int(p % a.width())) + ", " +
           std::to_string(a.window.y_min + int(p / a.width())) + "): " +
           std::to_string(a.counts[p]) + " vs " + std::to_string(b.counts[p]));
    }
  }
  if (n) {
    *mismatches += n;
    return first.str();
  }
  std::ostringstream names_a, names_b;
  for (const Chan& c : a.channels) names_a << c.name << ":" << type_name(c.type) << " ";
  for (const Chan& c : b.channels) names_b << c.name << ":" << type_name(c.type) << " ";
  if (names_a.str() != names_b.str()) {
    note("channels " + names_a.str() + "vs " + names_b.str());
    *mismatches += n;
    return first.str();
  }
  for (std::size_t c = 0; c < a.channels.size(); ++c) {
    const Chan &ca = a.channels[c], &cb = b.channels[c];
    const std::size_t ts = type_size(ca.type);
    if (ca.data.size() != cb.data.size()) {
      note(ca.name + ": " + std::to_string(ca.data.size()) + " vs " +
           std::to_string(cb.data.size()) + " bytes");
      continue;
    }
    for (std::size_t i = 0; i < ca.data.size(); i += ts) {
      if (std::memcmp(&ca.data[i], &cb.data[i], ts) != 0) {
        uint32_t va = 0, vb = 0;
        std::memcpy(&va, &ca.data[i], ts);
        std::memcpy(&vb, &cb.data[i], ts);
        std::ostringstream s;
        s << ca.name << " sample " << i / ts << ": bits 0x" << std::hex << va << " vs 0x" << vb;
        note(s.str());
      }
    }
  }
  *mismatches += n;
  return first.str();
}

// Samples compared by compare(): every value of every channel.
uint64_t values(const Deep& d) { return d.total() * d.channels.size(); }

// Rows [y0, y1) (absolute, within the window) of `d`.
Deep rows_of(const Deep& d, int32_t y0, int32_t y1) {
  Deep r;
  r.window = {d.window.x_min, y0, d.window.x_max, y1 - 1};
  const std::size_t p0 = std::size_t(y0 - d.window.y_min) * d.width();
  const std::size_t p1 = std::size_t(y1 - d.window.y_min) * d.width();
  uint64_t s0 = 0, s1 = 0;
  for (std::size_t p = 0; p < p1; ++p) (p < p0 ? s0 : s1) += d.counts[p];
  s1 += s0;
  r.counts.assign(d.counts.begin() + std::ptrdiff_t(p0), d.counts.begin() + std::ptrdiff_t(p1));
  for (const Chan& c : d.channels) {
    const std::size_t ts = type_size(c.type);
    r.channels.push_back({c.name, c.type,
                          std::vector<unsigned char>(c.data.begin() + std::ptrdiff_t(s0 * ts),
                                                     c.data.begin() + std::ptrdiff_t(s1 * ts))});
  }
  return r;
}

// Reads `path` by blocks of `rows` rows through deepcut::Reader and compares each block with
// the same rows of `whole`; returns the mismatches.
uint64_t compare_by_rows(const std::string& path, const Deep& whole, int32_t rows,
                         int64_t part = -1) {
  uint64_t m = 0;
  deepcut::Reader reader = deepcut::Reader::open(path, part);
  const DeepcutWindow w = reader.window();
  EXPECT_EQ(std::memcmp(&w, &whole.window, sizeof w), 0);
  for (int32_t y = w.y_min; y <= w.y_max; y += rows) {
    const int32_t end = std::min(y + rows, w.y_max + 1);
    const std::string diff = compare(rows_of(whole, y, end), from_deepcut(reader.read_rows(y, end)), &m);
    EXPECT_EQ(diff, "") << path << " rows " << y << ".." << end;
  }
  return m;
}

struct ReadResult {
  DeepcutStatus status;
  std::string error;
  deepcut::Image image;
};

ReadResult deepcut_read(const std::string& path, int64_t part) {
  DeepcutImage* out = nullptr;
  const DeepcutStatus s =
      deepcut_read_exr(path.c_str(), nullptr, part, DEEPCUT_VALUES_REJECT, nullptr, &out);
  ReadResult r{s, s == DEEPCUT_STATUS_OK ? "" : deepcut_last_error(), deepcut::Image(out)};
  return r;
}

bool has_channel(const Deep& d, const std::string& name) {
  return std::any_of(d.channels.begin(), d.channels.end(),
                     [&](const Chan& c) { return c.name == name; });
}
bool has_alpha(const Deep& d) {
  return has_channel(d, "A") || (has_channel(d, "AR") && has_channel(d, "AG") && has_channel(d, "AB")) ||
         (has_channel(d, "RA") && has_channel(d, "GA") && has_channel(d, "BA"));
}

struct Tally {
  uint64_t files = 0, parts = 0, samples = 0, values = 0, mismatches = 0, refused = 0;
};

// Every deep part of `path` that OpenEXR reads, through deepcut; refusals of parts that
// cannot be deep images (no Z or no alpha) are counted, any other difference fails.
void crosscheck_file(const std::string& path, const std::string& label, Tally& t) {
  std::unique_ptr<Imf::MultiPartInputFile> file;
  try {
    file = std::make_unique<Imf::MultiPartInputFile>(path.c_str());
  } catch (const std::exception& e) {
    std::cout << "  " << label << ": OpenEXR does not read it (" << e.what() << "), skipped\n";
    return;
  }
  bool any_deep = false;
  for (int i = 0; i < file->parts(); ++i) {
    if (!Imf::isDeepData(file->header(i).type())) continue;
    any_deep = true;
    Deep exr;
    try {
      exr = read_openexr(*file, i);
    } catch (const std::exception& e) {
      std::cout << "  " << label << " part " << i << ": OpenEXR cannot read its pixels ("
                << e.what() << "), skipped\n";
      continue;
    }
    ++t.parts;
    ReadResult r = deepcut_read(path, i);
    if (r.status != DEEPCUT_STATUS_OK) {
      const bool can_be_image = has_channel(exr, "Z") && has_alpha(exr);
      std::cout << "  " << label << " part " << i << ": deepcut refuses it ("
                << deepcut_status_name(r.status) << ": " << r.error << ")"
                << (can_be_image ? "" : " -- no Z or no alpha, so not a deep image") << "\n";
      EXPECT_FALSE(can_be_image) << label << " part " << i << " has Z and alpha and OpenEXR reads it, "
                                 << "but deepcut refuses it: " << r.error;
      EXPECT_FALSE(r.error.empty()) << label;
      ++t.refused;
      continue;
    }
    const Deep dc = from_deepcut(r.image);
    uint64_t mismatches = 0;
    const std::string diff = compare(exr, dc, &mismatches);
    EXPECT_EQ(diff, "") << label << " part " << i << ": OpenEXR vs deepcut, " << mismatches
                        << " mismatches";
    t.samples += exr.total();
    t.values += values(exr);
    t.mismatches += mismatches;
    std::cout << "  " << label << " part " << i << " (" << file->header(i).type() << "): "
              << exr.total() << " samples x " << exr.channels.size() << " channels, "
              << mismatches << " mismatches\n";
  }
  if (any_deep) ++t.files;
}

bool is_exr(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  unsigned char magic[4] = {};
  f.read(reinterpret_cast<char*>(magic), 4);
  return f && magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01;
}

// A temporary folder, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::temp_directory_path() /
           ("deepcut_crosscheck_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

// --- synthetic images -------------------------------------------------------------------------

uint16_t half_bits(float f) { return Imath::half(f).bits(); }

template <class T>
void push(Chan& c, T v) {
  const auto* p = reinterpret_cast<const unsigned char*>(&v);
  c.data.insert(c.data.end(), p, p + sizeof v);
}

// Random valid deep pixels: HALF R, G, B, A (alpha in [0, 1], colour ≤ alpha), FLOAT Z and
// ZBack ≥ Z, UINT ids; up to `max_samples` per pixel, some pixels empty.
Deep synthetic(DeepcutWindow w, uint32_t max_samples, uint32_t seed, bool with_zback = true) {
  std::mt19937 rng(seed);
  Deep d;
  d.window = w;
  const std::size_t pixels = d.width() * d.height();
  d.counts.resize(pixels);
  std::uniform_int_distribution<uint32_t> count(0, max_samples);
  for (std::size_t p = 0; p < pixels; ++p) d.counts[p] = (rng() % 7 == 0) ? 0 : count(rng);
  const char* colours[] = {"R", "G", "B"};
  Chan a{"A", DEEPCUT_TYPE_HALF, {}}, z{"Z", DEEPCUT_TYPE_FLOAT, {}}, zb{"ZBack", DEEPCUT_TYPE_FLOAT, {}};
  Chan rgb[3] = {{colours[0], DEEPCUT_TYPE_HALF, {}}, {colours[1], DEEPCUT_TYPE_HALF, {}},
                 {colours[2], DEEPCUT_TYPE_HALF, {}}};
  Chan id{"id", DEEPCUT_TYPE_UINT, {}}, obj{"objectid", DEEPCUT_TYPE_UINT, {}};
  std::uniform_real_distribution<float> unit(0.f, 1.f), depth(-10.f, 1000.f);
  for (std::size_t p = 0; p < pixels; ++p) {
    for (uint32_t s = 0; s < d.counts[p]; ++s) {
      const float alpha = float(Imath::half(unit(rng)));
      push(a, half_bits(alpha));
      for (Chan& c : rgb) push(c, half_bits(alpha * unit(rng)));
      const float front = depth(rng);
      push(z, front);
      push(zb, rng() % 3 == 0 ? front : front + unit(rng) * 5.f);
      push(id, uint32_t(rng()));
      push(obj, uint32_t(p * 131 + s));
    }
  }
  d.channels = {std::move(a), std::move(rgb[0]), std::move(rgb[1]), std::move(rgb[2]), std::move(z),
                std::move(id), std::move(obj)};
  if (with_zback) d.channels.push_back(std::move(zb));
  sort_channels(d);
  return d;
}

// Parts of one file share their display window.
const Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(63, 47));

Imf::Header deep_header(const Deep& d, const std::string& name, const std::string& type,
                        Imf::Compression compression) {
  const Imath::Box2i dw(Imath::V2i(d.window.x_min, d.window.y_min),
                        Imath::V2i(d.window.x_max, d.window.y_max));
  Imf::Header h(display, dw);
  h.setName(name);
  h.setType(type);
  h.compression() = compression;
  for (const Chan& c : d.channels) h.channels().insert(c.name, Imf::Channel(to_exr(c.type)));
  return h;
}

// The size of mip level `l` (OpenEXR's ROUND_DOWN).
DeepcutWindow mip_window(const DeepcutWindow& w, int l) {
  const int width = std::max(1, (w.x_max - w.x_min + 1) >> l);
  const int height = std::max(1, (w.y_max - w.y_min + 1) >> l);
  return DeepcutWindow{w.x_min, w.y_min, w.x_min + width - 1, w.y_min + height - 1};
}

// --- the tests --------------------------------------------------------------------------------

TEST(ExrCrosscheck, EveryDeepFileOfTheDataFolderReadsAsOpenExrReadsIt) {
  const fs::path root = test_data::dir();
  if (!fs::is_directory(root)) GTEST_SKIP() << "missing test data folder " << root;
  std::vector<fs::path> paths;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), root).string();
    if (rel.find("Damaged/") != std::string::npos) continue;
    if (is_exr(e.path())) paths.push_back(e.path());
  }
  std::sort(paths.begin(), paths.end());
  if (paths.empty()) GTEST_SKIP() << "no EXR file under " << root;
  Tally t;
  for (const fs::path& p : paths) {
    crosscheck_file(p.string(), fs::relative(p, root).string(), t);
  }
  EXPECT_GT(t.files, 0u) << "no deep file under " << root;
  EXPECT_EQ(t.mismatches, 0u);
  std::cout << "[figures] data folder crosscheck: " << t.files << " deep files (" << t.parts
            << " deep parts) checked, " << t.refused << " refused as not deep images, "
            << t.samples << " samples (" << t.values << " channel values) compared, "
            << t.mismatches << " mismatches" << std::endl;
}

// What the data folder lacks: deep tiled parts (partial tiles, mip levels deepcut must skip),
// multipart files mixing flat and deep parts, decreasing line order, and a part that is not a
// deep image (no alpha), all written by OpenEXR.
TEST(ExrCrosscheck, OpenExrWrittenTiledAndMultipartFilesReadAsOpenExrReadsThem) {
  TempDir tmp;
  const std::string path = tmp.file("multipart.exr");
  Deep scan = synthetic({-7, 3, 52, 40}, 9, 1);
  Deep tiled = synthetic({5, -9, 41, 13}, 6, 2);
  Deep no_alpha = synthetic({0, 0, 9, 9}, 3, 3, false);
  no_alpha.channels.erase(std::remove_if(no_alpha.channels.begin(), no_alpha.channels.end(),
                                         [](const Chan& c) { return c.name != "Z" && c.name != "id"; }),
                          no_alpha.channels.end());
  std::vector<Deep> mips;  // level l of the tiled part
  for (int l = 0; l < 6; ++l) {
    mips.push_back(l == 0 ? tiled : synthetic(mip_window(tiled.window, l), 4, 10 + uint32_t(l)));
  }
  {
    std::vector<Imf::Header> headers;
    // Part 0: flat RGBA half, which deepcut skips when counting deep parts but indexes.
    const Imath::Box2i fw(Imath::V2i(0, 0), Imath::V2i(15, 7));
    Imf::Header flat(display, fw);
    flat.setName("flat");
    flat.setType(Imf::SCANLINEIMAGE);
    flat.channels().insert("R", Imf::Channel(Imf::HALF));
    headers.push_back(flat);
    Imf::Header h1 = deep_header(scan, "scan", Imf::DEEPSCANLINE, Imf::RLE_COMPRESSION);
    h1.lineOrder() = Imf::DECREASING_Y;
    headers.push_back(h1);
    Imf::Header h2 = deep_header(tiled, "tiled", Imf::DEEPTILE, Imf::ZIPS_COMPRESSION);
    h2.setTileDescription(Imf::TileDescription(16, 8, Imf::MIPMAP_LEVELS, Imf::ROUND_DOWN));
    headers.push_back(h2);
    headers.push_back(deep_header(no_alpha, "ids", Imf::DEEPSCANLINE, Imf::NO_COMPRESSION));
    Imf::MultiPartOutputFile out(path.c_str(), headers.data(), int(headers.size()));
    {
      std::vector<Imath::half> r(16 * 8, Imath::half(0.5f));
      Imf::FrameBuffer fb;
      fb.insert("R", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(r.data()), 2, 32));
      Imf::OutputPart part(out, 0);
      part.setFrameBuffer(fb);
      part.writePixels(8);
    }
    for (int index : {1, 3}) {
      Deep& d = index == 1 ? scan : no_alpha;
      Imf::DeepScanLineOutputPart part(out, index);
      Imf::DeepFrameBuffer fb;
      PointerTables pt;
      frame_buffer(d, fb, pt, true);
      part.setFrameBuffer(fb);
      part.writePixels(int(d.height()));
    }
    Imf::DeepTiledOutputPart part(out, 2);
    ASSERT_EQ(part.numLevels(), int(mips.size()));
    for (int l = 0; l < part.numLevels(); ++l) {
      Imf::DeepFrameBuffer fb;
      PointerTables pt;
      frame_buffer(mips[std::size_t(l)], fb, pt, true);
      part.setFrameBuffer(fb);
      part.writeTiles(0, part.numXTiles(l) - 1, 0, part.numYTiles(l) - 1, l);
    }
  }
  // OpenEXR reads back what it wrote.
  uint64_t m = 0;
  ASSERT_EQ(compare(scan, read_openexr(path, 1), &m), "");
  ASSERT_EQ(compare(tiled, read_openexr(path, 2), &m), "");

  Tally t;
  crosscheck_file(path, "multipart.exr", t);
  EXPECT_EQ(t.parts, 3u);
  EXPECT_EQ(t.refused, 1u) << "the part without alpha is not a deep image";
  EXPECT_EQ(t.mismatches, 0u);
  // The deep parts by index, and the flat one refused.
  for (int index : {1, 2}) {
    ReadResult r = deepcut_read(path, index);
    ASSERT_EQ(r.status, DEEPCUT_STATUS_OK) << r.error;
    EXPECT_EQ(compare(index == 1 ? scan : tiled, from_deepcut(r.image), &m), "") << index;
  }
  // By rows: the DECREASING_Y scanline part and the mipmapped tiled part (tiles 8 rows high).
  EXPECT_EQ(compare_by_rows(path, scan, 4), 0u);
  EXPECT_EQ(compare_by_rows(path, tiled, 3, 2), 0u);
  EXPECT_EQ(compare_by_rows(path, tiled, 8, 2), 0u);
  ReadResult flat = deepcut_read(path, 0);
  EXPECT_NE(flat.status, DEEPCUT_STATUS_OK);
  EXPECT_FALSE(flat.error.empty());
  std::cout << "  part 0 (flat): " << flat.error << "\n";

  EXPECT_EQ(t.mismatches, 0u);
  std::cout << "[figures] OpenEXR-written multipart crosscheck (flat, deep scanline, deep tiled "
               "with mip levels, no-alpha parts): " << t.files << " files ("
            << t.parts << " deep parts) checked, " << t.refused << " refused as not deep images, "
            << t.samples << " samples (" << t.values << " channel values) compared, "
            << t.mismatches << " mismatches" << std::endl;
}

// Single-part deep tiled files, one level, 7x5 tiles over 37x23 pixels: the last column and
// row of tiles are partial. Uncompressed, OpenEXR 3.1 stores the sample-count table of every
// tile at the full tile size (35 entries; a partial tile's own entries first, then stale
// values) and reads such files; a reader must accept that table and use its first entries.
class TiledCompression : public ::testing::TestWithParam<Imf::Compression> {};

TEST_P(TiledCompression, OpenExrWrittenTiledFileWithPartialTilesReadsAsOpenExrReadsIt) {
  TempDir tmp;
  const std::string path = tmp.file("tiled.exr");
  Deep tiled = synthetic({5, -9, 41, 13}, 6, 2);
  {
    Imf::Header h = deep_header(tiled, "tiled", Imf::DEEPTILE, GetParam());
    h.setTileDescription(Imf::TileDescription(7, 5, Imf::ONE_LEVEL));
    Imf::MultiPartOutputFile out(path.c_str(), &h, 1);
    Imf::DeepTiledOutputPart part(out, 0);
    Imf::DeepFrameBuffer fb;
    PointerTables pt;
    frame_buffer(tiled, fb, pt, true);
    part.setFrameBuffer(fb);
    part.writeTiles(0, part.numXTiles(0) - 1, 0, part.numYTiles(0) - 1, 0);
  }
  uint64_t m = 0;
  ASSERT_EQ(compare(tiled, read_openexr(path, 0), &m), "") << "OpenEXR reads back what it wrote";
  Tally t;
  crosscheck_file(path, "tiled.exr", t);
  EXPECT_EQ(t.parts, 1u);
  EXPECT_EQ(t.refused, 0u);
  EXPECT_EQ(t.mismatches, 0u);
  // Read by rows: blocks within a row of tiles, across two, and not aligned to them.
  for (int32_t rows : {1, 3, 5, 7}) {
    EXPECT_EQ(compare_by_rows(path, tiled, rows), 0u) << "blocks of " << rows << " rows";
  }
  std::cout << "[figures] OpenEXR-written single-part tiled file (partial tiles, compression "
            << int(GetParam()) << "): " << t.parts - t.refused << " of " << t.parts
            << " parts read by deepcut, " << t.samples << " samples compared, " << t.mismatches
            << " mismatches" << std::endl;
}

INSTANTIATE_TEST_SUITE_P(ExrCrosscheck, TiledCompression,
                         ::testing::Values(Imf::NO_COMPRESSION, Imf::RLE_COMPRESSION,
                                           Imf::ZIPS_COMPRESSION),
                         [](const auto& info) {
                           return info.param == Imf::NO_COMPRESSION    ? std::string("NONE")
                                  : info.param == Imf::RLE_COMPRESSION ? std::string("RLE")
                                                                       : std::string("ZIPS");
                         });

// The LowRes scene merged a block of rows at a time through the C ABI (readers, merge and
// merge_flat per block, writers) gives the bytes of the whole-image merge written at once,
// and OpenEXR reads the streamed file as the whole one; misuse of the writers is an error.
TEST(ExrCrosscheck, MergingByBlocksOfRowsWritesTheWholeMergesBytes) {
  const std::vector<std::string> paths = {test_data::lowres("Balls.exr"),
                                          test_data::lowres("Leaves.exr"),
                                          test_data::lowres("Trunks.exr")};
  REQUIRE_DATA(paths[0], paths[1], paths[2]);
  TempDir tmp;
  std::vector<deepcut::Image> owned;
  for (const std::string& p : paths) owned.push_back(std::move(deepcut_read(p, -1).image));
  const deepcut::Images whole(owned.begin(), owned.end());
  const deepcut::Image merged = deepcut::merge(whole);
  const deepcut::Flat flat = deepcut::merge_flat(whole);
  const std::string want_deep = tmp.file("whole.exr"), want_flat = tmp.file("whole_flat.exr");
  deepcut::check(deepcut_write_exr(merged.get(), want_deep.c_str(), DEEPCUT_COMPRESSION_ZIPS, 0));
  deepcut::check(deepcut_write_flat_exr(flat.get(), want_flat.c_str(), 1));

  std::vector<deepcut::Reader> readers;
  for (const std::string& p : paths) readers.push_back(deepcut::Reader::open(p));
  const DeepcutWindow w = merged.window();
  const std::string got_deep = tmp.file("streamed.exr"), got_flat = tmp.file("streamed_flat.exr");
  deepcut::DeepWriter deep;
  deepcut::FlatWriter flat_out;
  for (int32_t y = w.y_min; y <= w.y_max; y += 37) {
    const int32_t end = std::min(y + 37, w.y_max + 1);
    std::vector<deepcut::Image> rows;
    for (const deepcut::Reader& r : readers) rows.push_back(r.read_rows(y, end));
    const deepcut::Images block(rows.begin(), rows.end());
    const deepcut::Image m = deepcut::merge(block);
    const deepcut::Flat f = deepcut::merge_flat(block);
    if (!deep) {
      deep = deepcut::DeepWriter::create(got_deep, w, m);
      flat_out = deepcut::FlatWriter::create(got_flat, w, f);
    }
    deep.write(m);
    flat_out.write(f);
  }
  deep.finish();
  flat_out.finish();
  auto bytes = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_TRUE(bytes(got_deep) == bytes(want_deep)) << "deep output";
  EXPECT_TRUE(bytes(got_flat) == bytes(want_flat)) << "flat output";
  uint64_t m = 0;
  EXPECT_EQ(compare(read_openexr(want_deep), read_openexr(got_deep), &m), "");

  // Misuse: rows out of order, an unfinished file, an empty row range, a finished writer.
  const std::string bad = tmp.file("bad.exr");
  deepcut::DeepWriter w2 = deepcut::DeepWriter::create(bad, w, merged);
  const deepcut::Image late = readers[0].read_rows(w.y_min + 10, w.y_min + 20);
  EXPECT_THROW(w2.write(late), deepcut::Error);
  EXPECT_THROW(w2.finish(), deepcut::Error);
  EXPECT_FALSE(fs::exists(bad)) << "nothing under the final name";
  EXPECT_THROW(w2.finish(), deepcut::Error) << "a finished writer";
  EXPECT_THROW(readers[0].read_rows(5, 5), deepcut::Error);
  EXPECT_THROW(deepcut::Reader::open(tmp.file("missing.exr")), deepcut::Error);
  std::size_t left = 0;
  for (const auto& e : fs::directory_iterator(tmp.path)) left += e.path().filename().string()[0] == '.';
  EXPECT_EQ(left, 0u) << "no temporary file is left behind";
}

// What deepcut writes reads back through OpenEXR and OpenImageIO as the image it wrote.
TEST(ExrCrosscheck, DeepcutWrittenFilesReadBackIdenticallyInOpenExrAndOpenImageIo) {
  TempDir tmp;
  struct Case {
    std::string name;
    deepcut::Image image;
  };
  std::vector<Case> cases;
  for (const char* name : {"Balls.exr", "Leaves.exr", "Trunks.exr"}) {
    const std::string path = test_data::lowres(name);
    if (!test_data::missing({path}).empty()) {
      std::cout << "  " << test_data::missing({path}) << "\n";
      continue;
    }
    ReadResult r = deepcut_read(path, -1);
    ASSERT_EQ(r.status, DEEPCUT_STATUS_OK) << name << ": " << r.error;
    cases.push_back({name, std::move(r.image)});
  }
  // Many samples per pixel (up to 400), UINT ids, a window with a negative origin.
  cases.push_back({"synthetic", to_deepcut(synthetic({-13, -4, 50, 27}, 400, 7))});

  const std::pair<DeepcutCompression, const char*> compressions[] = {
      {DEEPCUT_COMPRESSION_NONE, "NONE"}, {DEEPCUT_COMPRESSION_RLE, "RLE"}, {DEEPCUT_COMPRESSION_ZIPS, "ZIPS"}};
  uint64_t files = 0, samples = 0, vals = 0, mismatches = 0;
  for (const Case& c : cases) {
    const Deep expected = from_deepcut(c.image);
    for (const auto& [compression, cname] : compressions) {
      const std::string path = tmp.file(c.name + "." + cname + ".exr");
      ASSERT_EQ(deepcut_write_exr(c.image.get(), path.c_str(), compression, 0), DEEPCUT_STATUS_OK)
          << deepcut_last_error();
      const std::string label = c.name + " " + cname;
      {
        Imf::MultiPartInputFile file(path.c_str());
        ASSERT_EQ(file.parts(), 1);
        EXPECT_EQ(file.header(0).type(), Imf::DEEPSCANLINE) << label;
        EXPECT_EQ(int(file.header(0).compression()),
                  compression == DEEPCUT_COMPRESSION_NONE ? int(Imf::NO_COMPRESSION)
                  : compression == DEEPCUT_COMPRESSION_RLE ? int(Imf::RLE_COMPRESSION)
                                                           : int(Imf::ZIPS_COMPRESSION))
            << label;
      }
      uint64_t m = 0;
      EXPECT_EQ(compare(expected, read_openexr(path, 0), &m), "") << label << " through OpenEXR";
      EXPECT_EQ(compare(expected, read_oiio(path), &m), "") << label << " through OpenImageIO";
      // And deepcut reads its own file back.
      ReadResult again = deepcut_read(path, 0);
      ASSERT_EQ(again.status, DEEPCUT_STATUS_OK) << label << ": " << again.error;
      EXPECT_EQ(compare(expected, from_deepcut(again.image), &m), "") << label << " through deepcut";
      // Tiled: partial tiles in both directions, and tiles larger than the image.
      for (const auto& [tw, th] : {std::pair<uint32_t, uint32_t>{16, 8}, {7, 5}, {4096, 4096}}) {
        const std::string tiled = tmp.file(c.name + "." + cname + ".tiled.exr");
        ASSERT_EQ(deepcut_write_exr_tiled(c.image.get(), tiled.c_str(), compression, tw, th, 0),
                  DEEPCUT_STATUS_OK)
            << deepcut_last_error();
        const std::string tlabel = label + " tiles " + std::to_string(tw) + "x" + std::to_string(th);
        {
          Imf::MultiPartInputFile file(tiled.c_str());
          EXPECT_EQ(file.header(0).type(), Imf::DEEPTILE) << tlabel;
          EXPECT_EQ(file.header(0).tileDescription().xSize, tw) << tlabel;
        }
        EXPECT_EQ(compare(expected, read_openexr(tiled, 0), &m), "") << tlabel << " through OpenEXR";
        EXPECT_EQ(compare(expected, read_oiio(tiled), &m), "") << tlabel << " through OpenImageIO";
        ++files;
      }
      ++files;
      samples += 6 * expected.total();
      vals += 6 * values(expected);
      mismatches += m;
    }
    std::cout << "  " << c.name << ": " << expected.total() << " samples x "
              << expected.channels.size() << " channels, NONE/RLE/ZIPS read back\n";
  }
  EXPECT_EQ(mismatches, 0u);
  std::cout << "[figures] deepcut-written deep files: " << files
            << " files (NONE/RLE/ZIPS, scanlines and three tilings) read back through OpenEXR, "
               "OpenImageIO and deepcut, "
            << samples << " samples (" << vals << " channel values) compared, " << mismatches
            << " mismatches" << std::endl;
}

// deepcut_write_flat_exr output read by Imf::InputFile equals deepcut_flat_read, rounded to
// half when written as half; the id channels (the synthetic scene's and objectid's) are UINT
// channels equal to deepcut_flat_read_ids.
TEST(ExrCrosscheck, DeepcutWrittenFlatFilesReadBackInOpenExr) {
  TempDir tmp;
  std::vector<std::pair<std::string, deepcut::Flat>> flats;
  const std::string balls = test_data::lowres("Balls.exr");
  if (test_data::missing({balls}).empty()) {
    ReadResult r = deepcut_read(balls, -1);
    ASSERT_EQ(r.status, DEEPCUT_STATUS_OK) << r.error;
    flats.emplace_back("Balls", deepcut::flatten(r.image));
  }
  const std::string objectid = test_data::file("openexr-test-images/objectid.deep.exr");
  if (test_data::missing({objectid}).empty()) {
    ReadResult r = deepcut_read(objectid, -1);
    ASSERT_EQ(r.status, DEEPCUT_STATUS_OK) << r.error;
    flats.emplace_back("objectid", deepcut::flatten(r.image));
    EXPECT_FALSE(flats.back().second.id_names().empty()) << "objectid has UINT channels";
  }
  flats.emplace_back("synthetic", deepcut::flatten(to_deepcut(synthetic({-3, 2, 40, 30}, 20, 9))));
  uint64_t values_compared = 0, mismatches = 0, ids_compared = 0, id_mismatches = 0;
  for (const auto& [name, flat] : flats) {
    const DeepcutWindow w = flat.window();
    const std::size_t width = std::size_t(w.x_max - w.x_min + 1);
    const std::size_t pixels = width * std::size_t(w.y_max - w.y_min + 1);
    const std::vector<std::string> names = flat.channel_names();
    const std::vector<std::string> id_names = flat.id_names();
    if (name == "synthetic") {
      std::vector<std::string> sorted_ids = id_names;
      std::sort(sorted_ids.begin(), sorted_ids.end());
      EXPECT_EQ(sorted_ids, (std::vector<std::string>{"id", "objectid"}));
    }
    // Bad calls are refused with a status: an id channel that is not there, a float channel
    // asked for as ids, an index past the end.
    uint32_t one_id = 0;
    const char* id_name = nullptr;
    EXPECT_EQ(deepcut_flat_read_ids(flat.get(), "no such id", &one_id, 0, 0), DEEPCUT_STATUS_INVALID_ARGUMENT);
    EXPECT_EQ(deepcut_flat_read_ids(flat.get(), "A", &one_id, 0, 0), DEEPCUT_STATUS_INVALID_ARGUMENT);
    EXPECT_EQ(deepcut_flat_id_name(flat.get(), id_names.size(), &id_name), DEEPCUT_STATUS_INVALID_ARGUMENT);
    for (const bool as_half : {true, false}) {
      const std::string path = tmp.file(name + (as_half ? ".half.exr" : ".float.exr"));
      ASSERT_EQ(deepcut_write_flat_exr(flat.get(), path.c_str(), as_half ? 1 : 0), DEEPCUT_STATUS_OK)
          << deepcut_last_error();
      Imf::InputFile file(path.c_str());
      const Imath::Box2i dw = file.header().dataWindow();
      ASSERT_EQ(dw.min.x, w.x_min);
      ASSERT_EQ(dw.min.y, w.y_min);
      ASSERT_EQ(dw.max.x, w.x_max);
      ASSERT_EQ(dw.max.y, w.y_max);
      std::vector<std::string> file_names;
      for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
        file_names.push_back(it.name());
        const bool is_id = std::find(id_names.begin(), id_names.end(), it.name()) != id_names.end();
        EXPECT_EQ(it.channel().type, is_id ? Imf::UINT : as_half ? Imf::HALF : Imf::FLOAT)
            << name << " " << it.name();
      }
      std::vector<std::string> sorted = names;
      sorted.insert(sorted.end(), id_names.begin(), id_names.end());
      std::sort(sorted.begin(), sorted.end());
      ASSERT_EQ(file_names, sorted) << name;
      // Read each channel as stored: half bits or float bits.
      std::vector<std::vector<uint32_t>> stored(names.size(), std::vector<uint32_t>(pixels));
      std::vector<std::vector<uint16_t>> stored_half(names.size(), std::vector<uint16_t>(pixels));
      Imf::FrameBuffer fb;
      const std::ptrdiff_t origin = std::ptrdiff_t(w.x_min) + std::ptrdiff_t(w.y_min) * std::ptrdiff_t(width);
      for (std::size_t c = 0; c < names.size(); ++c) {
        if (as_half) {
          fb.insert(names[c], Imf::Slice(Imf::HALF,
                                         reinterpret_cast<char*>(stored_half[c].data()) - origin * 2, 2,
                                         2 * width));
        } else {
          fb.insert(names[c], Imf::Slice(Imf::FLOAT,
                                         reinterpret_cast<char*>(stored[c].data()) - origin * 4, 4,
                                         4 * width));
        }
      }
      std::vector<std::vector<uint32_t>> stored_ids(id_names.size(), std::vector<uint32_t>(pixels));
      for (std::size_t c = 0; c < id_names.size(); ++c) {
        fb.insert(id_names[c], Imf::Slice(Imf::UINT, reinterpret_cast<char*>(stored_ids[c].data()) - origin * 4,
                                          4, 4 * width));
      }
      file.setFrameBuffer(fb);
      file.readPixels(dw.min.y, dw.max.y);
      for (std::size_t c = 0; c < id_names.size(); ++c) {
        const std::vector<uint32_t> want = flat.read_ids(id_names[c]);
        for (std::size_t p = 0; p < pixels; ++p) {
          if (want[p] != stored_ids[c][p]) {
            ADD_FAILURE() << name << " " << id_names[c] << " pixel " << p << ": want " << want[p] << ", file "
                          << stored_ids[c][p];
            ++id_mismatches;
            break;
          }
        }
        ids_compared += pixels;
      }
      uint64_t m = 0;
      std::string first;
      for (std::size_t c = 0; c < names.size(); ++c) {
        const std::vector<float> v = flat.read(names[c]);
        for (std::size_t p = 0; p < pixels; ++p) {
          uint32_t want = 0, got = 0;
          if (as_half) {
            want = half_bits(v[p]);
            got = stored_half[c][p];
          } else {
            std::memcpy(&want, &v[p], 4);
            got = stored[c][p];
          }
          if (want != got) {
            if (first.empty()) {
              std::ostringstream s;
              s << names[c] << " pixel " << p << ": want 0x" << std::hex << want << ", file 0x" << got;
              first = s.str();
            }
            ++m;
          }
        }
        values_compared += pixels;
      }
      EXPECT_EQ(m, 0u) << name << (as_half ? " half" : " float") << ": " << first;
      mismatches += m;
    }
  }
  std::cout << "[figures] deepcut-written flat files: " << flats.size() * 2
            << " files (half and float) read by Imf::InputFile, " << values_compared
            << " values compared, " << mismatches << " mismatches; " << ids_compared << " ids compared, "
            << id_mismatches << " mismatches" << std::endl;
}

// Restores the memory limit however the test ends.
struct MemoryLimit {
  uint64_t previous = 0;
  explicit MemoryLimit(uint64_t bytes) { deepcut_set_memory_limit(bytes, &previous); }
  ~MemoryLimit() { deepcut_set_memory_limit(previous, nullptr); }
};

TEST(ExrCrosscheck, EveryDamagedFileIsRefusedWithAMessageInUnderASecond) {
  const fs::path dir = test_data::file("openexr-images/Damaged");
  if (!fs::is_directory(dir)) GTEST_SKIP() << "missing test data folder " << dir;
  std::vector<fs::path> paths;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) paths.push_back(e.path());
  }
  std::sort(paths.begin(), paths.end());
  ASSERT_FALSE(paths.empty());
  const MemoryLimit limit(256ull << 20);
  double slowest = 0;
  std::string slowest_name;
  for (const fs::path& p : paths) {
    const auto start = std::chrono::steady_clock::now();
    DeepcutImage* out = nullptr;
    const DeepcutStatus s =
        deepcut_read_exr(p.c_str(), nullptr, -1, DEEPCUT_VALUES_REJECT, nullptr, &out);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string message = s == DEEPCUT_STATUS_OK ? "" : deepcut_last_error();
    deepcut_image_free(out);
    const std::string name = p.filename().string();
    EXPECT_NE(s, DEEPCUT_STATUS_OK) << name << " was accepted";
    EXPECT_NE(s, DEEPCUT_STATUS_PANIC) << name << ": " << message;
    EXPECT_FALSE(message.empty()) << name;
    EXPECT_LT(seconds, 1.0) << name;
    if (seconds > slowest) {
      slowest = seconds;
      slowest_name = name;
    }
    std::cout << "  " << name << ": " << deepcut_status_name(s) << " in " << seconds * 1e3
              << " ms: " << message << "\n";
  }
  std::cout << "[figures] damaged files: " << paths.size() << " refused with a message, slowest "
            << slowest * 1e3 << " ms (" << slowest_name << "), memory limit 256 MiB" << std::endl;
}

}  // namespace
