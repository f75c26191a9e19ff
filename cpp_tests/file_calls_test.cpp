// The file calls through deepcut::files and the C ABI: the LowRes scene merged file to file
// equals the in-memory merge written the same way (read back by OpenEXR, bit for bit),
// progress reaches the callback, a stop or an exception in it leaves no output and every
// existing file as it was; flat files read back; the object manifests of a file.
#include "file_merge_c.h"
#include "test_data.hpp"

#include <deepcut.hpp>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfStringVectorAttribute.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

/// A folder of its own for each test, removed afterwards.
struct TempDir {
  fs::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::temp_directory_path() /
           ("deepcut_file_calls_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
    return out;
  }
};

std::vector<std::string> lowres_scene() {
  return {test_data::lowres("Balls.exr"), test_data::lowres("Leaves.exr"),
          test_data::lowres("Trunks.exr")};
}

deepcut::Image read_deep(const std::string& path) {
  DeepcutImage* p = nullptr;
  deepcut::check(deepcut_read_exr(path.c_str(), nullptr, -1, DEEPCUT_VALUES_REJECT, nullptr, &p));
  return deepcut::Image(p);
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// A flat file as OpenEXR reads it: its data window, and per channel its stored type and
/// the bits of every value (read as FLOAT, which a FLOAT channel gives unchanged).
struct ExrFlat {
  Imath::Box2i window;
  std::map<std::string, Imf::PixelType> types;
  std::map<std::string, std::vector<uint32_t>> bits;
};

ExrFlat read_with_openexr(const std::string& path) {
  Imf::InputFile file(path.c_str());
  ExrFlat out;
  out.window = file.header().dataWindow();
  const std::size_t width = std::size_t(out.window.max.x - out.window.min.x + 1);
  const std::size_t height = std::size_t(out.window.max.y - out.window.min.y + 1);
  std::map<std::string, std::vector<float>> values;
  Imf::FrameBuffer fb;
  for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
    out.types[it.name()] = it.channel().type;
    std::vector<float>& v = values[it.name()];
    v.assign(width * height, 0.0f);
    char* base = reinterpret_cast<char*>(v.data()) -
                 (std::ptrdiff_t(out.window.min.x) + std::ptrdiff_t(out.window.min.y) * std::ptrdiff_t(width)) *
                     std::ptrdiff_t(sizeof(float));
    fb.insert(it.name(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * width));
  }
  file.setFrameBuffer(fb);
  file.readPixels(out.window.min.y, out.window.max.y);
  for (const auto& [name, v] : values) {
    std::vector<uint32_t>& b = out.bits[name];
    b.resize(v.size());
    std::memcpy(b.data(), v.data(), v.size() * sizeof(float));
  }
  return out;
}

std::vector<uint32_t> bits_of(const std::vector<float>& v) {
  std::vector<uint32_t> b(v.size());
  std::memcpy(b.data(), v.data(), v.size() * sizeof(float));
  return b;
}

DeepcutFileOptions float_flat_options() {
  DeepcutFileOptions o = deepcut::files::default_options();
  o.flat_type = DEEPCUT_FLAT_TYPE_FLOAT;
  return o;
}

TEST(FileCalls, MergeOfTheSceneIsTheInMemoryMergeWrittenTheSameWay) {
  const std::vector<std::string> scene = lowres_scene();
  REQUIRE_DATA(scene[0], scene[1], scene[2]);
  TempDir tmp;
  const DeepcutFileSummary s =
      deepcut::files::merge(scene, tmp / "merged.exr", tmp / "merged-flat.exr", float_flat_options());

  const deepcut::Image balls = read_deep(scene[0]), leaves = read_deep(scene[1]),
                       trunks = read_deep(scene[2]);
  const deepcut::Flat flat = deepcut::merge_flat({balls, leaves, trunks});
  deepcut::check(deepcut_write_flat_exr(flat.get(), (tmp / "in-memory-flat.exr").c_str(), 0));

  const ExrFlat file = read_with_openexr(tmp / "merged-flat.exr");
  const ExrFlat memory = read_with_openexr(tmp / "in-memory-flat.exr");
  EXPECT_EQ(file.window, memory.window);
  EXPECT_EQ(file.types, memory.types);
  ASSERT_EQ(file.bits.size(), 5u);  // R, G, B, A, Z
  for (const auto& [name, b] : memory.bits) {
    ASSERT_EQ(file.types.at(name), Imf::FLOAT) << name;
    EXPECT_TRUE(file.bits.at(name) == b) << name << " differs";
    EXPECT_TRUE(bits_of(flat.read(name)) == b) << name << " is not what merge_flat gave";
  }

  // The deep output is the in-memory merge written in its channels' types (HALF colour and
  // alpha: a merged coincident sample is rounded to half when written), sample for sample.
  const deepcut::Image merged = deepcut::merge({balls, leaves, trunks});
  deepcut::check(deepcut_write_exr(merged.get(), (tmp / "in-memory.exr").c_str(),
                                   DEEPCUT_COMPRESSION_ZIPS, 0));
  const deepcut::Image back = read_deep(tmp / "merged.exr");
  const deepcut::Image memory_back = read_deep(tmp / "in-memory.exr");
  EXPECT_EQ(back.sample_counts(), merged.sample_counts());
  ASSERT_EQ(back.channels().size(), merged.channels().size());
  for (const deepcut::ChannelInfo& c : merged.channels()) {
    EXPECT_TRUE(bits_of(back.read_float(c.name)) == bits_of(memory_back.read_float(c.name))) << c.name;
  }
  EXPECT_EQ(s.input_samples, balls.total_samples() + leaves.total_samples() + trunks.total_samples());
  EXPECT_EQ(s.output_samples, merged.total_samples());
  EXPECT_EQ(s.parts, 1u);
}

TEST(FileCalls, TheCallbackSeesEveryBlock) {
  const std::vector<std::string> scene = lowres_scene();
  REQUIRE_DATA(scene[0], scene[1], scene[2]);
  TempDir tmp;
  DeepcutFileOptions o = float_flat_options();
  o.block_rows = 100;  // 576 rows: 6 blocks
  std::size_t progress = 0;
  uint64_t done = 0, total = 0;
  std::vector<std::string> texts;
  deepcut::files::merge(scene, "", tmp / "flat.exr", o, [&](const DeepcutEvent& e) {
    if (e.kind == DEEPCUT_EVENT_PROGRESS) {
      EXPECT_GE(e.done, done);
      done = e.done;
      total = e.total;
      ++progress;
    }
    texts.emplace_back(e.text);
    return true;
  });
  EXPECT_EQ(progress, 7u);  // each block, then the outputs finished
  EXPECT_EQ(total, 576u);
  EXPECT_EQ(done, 576u);  // every row, at the last event
  EXPECT_NE(texts[texts.size() - 2].find("block 6 of 6"), std::string::npos) << texts[texts.size() - 2];
  EXPECT_NE(texts.back().find("finishing"), std::string::npos) << texts.back();
  EXPECT_TRUE(fs::is_regular_file(tmp / "flat.exr"));
}

TEST(FileCalls, StoppingAtTheFirstEventCancelsAndWritesNothing) {
  const std::vector<std::string> scene = lowres_scene();
  REQUIRE_DATA(scene[0], scene[1], scene[2]);
  TempDir tmp;
  // One output new, the other already there: neither may change.
  {
    std::ofstream(tmp / "flat.exr", std::ios::binary) << "an existing file\n";
  }
  const std::string before = bytes_of(tmp / "flat.exr");
  int calls = 0;
  try {
    deepcut::files::merge(scene, tmp / "deep.exr", tmp / "flat.exr", deepcut::files::default_options(),
                          [&](const DeepcutEvent&) {
                            ++calls;
                            return false;
                          });
    FAIL() << "the call went on";
  } catch (const deepcut::Error& e) {
    EXPECT_EQ(e.status(), DEEPCUT_STATUS_CANCELLED);
    EXPECT_FALSE(e.message().empty());
  }
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(bytes_of(tmp / "flat.exr"), before);
  EXPECT_EQ(tmp.names(), std::vector<std::string>{"flat.exr"});  // no deep.exr, no temporaries
}

struct Thrown : std::runtime_error {
  using std::runtime_error::runtime_error;
};

TEST(FileCalls, AnExceptionInTheCallbackStopsTheCallAndIsRethrown) {
  const std::vector<std::string> scene = lowres_scene();
  REQUIRE_DATA(scene[0], scene[1], scene[2]);
  TempDir tmp;
  int calls = 0;
  EXPECT_THROW(deepcut::files::merge(scene, tmp / "deep.exr", "", deepcut::files::default_options(),
                                     [&](const DeepcutEvent&) -> bool {
                                       ++calls;
                                       throw Thrown("from the callback");
                                     }),
               Thrown);
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(tmp.names().empty());
  // The library's own errors are still deepcut::Error, with their status.
  try {
    deepcut::files::flatten(tmp / "no such file.exr", tmp / "out.exr");
    FAIL() << "a missing input was accepted";
  } catch (const deepcut::Error& e) {
    EXPECT_EQ(e.status(), DEEPCUT_STATUS_IO) << e.what();
  }
}

TEST(FileCalls, FromCWithACCallback) {
  const std::vector<std::string> scene = lowres_scene();
  REQUIRE_DATA(scene[0], scene[1], scene[2]);
  TempDir tmp;
  const std::string flat = tmp / "flat.exr";
  const char* inputs[3] = {scene[0].c_str(), scene[1].c_str(), scene[2].c_str()};
  CMergeEvents events{};
  uint64_t samples = 0;
  uint32_t parts = 0;
  char message[256] = "";
  ASSERT_EQ(merge_in_c(inputs, 3, nullptr, flat.c_str(), 200, &events, &samples, &parts, message,
                       sizeof message),
            uint32_t(DEEPCUT_STATUS_OK))
      << message;
  EXPECT_GE(events.progress, 3u);  // 576 rows by 200: 3 blocks
  EXPECT_EQ(events.last_total, 576u);
  EXPECT_FALSE(events.rows_went_back);
  EXPECT_EQ(parts, 1u);
  EXPECT_EQ(samples, 0u);  // no deep output
  // The C call's flat file is the C++ one's.
  DeepcutFileOptions o = float_flat_options();
  o.block_rows = 200;
  deepcut::files::merge(scene, "", tmp / "flat-cpp.exr", o);
  EXPECT_EQ(read_with_openexr(flat).bits, read_with_openexr(tmp / "flat-cpp.exr").bits);

  // Stopped at the second event: cancelled, the existing output untouched.
  const std::string before = bytes_of(flat);
  CMergeEvents stop{};
  stop.stop_after = 2;
  EXPECT_EQ(merge_in_c(inputs, 3, nullptr, flat.c_str(), 200, &stop, &samples, &parts, message,
                       sizeof message),
            uint32_t(DEEPCUT_STATUS_CANCELLED));
  EXPECT_GT(std::strlen(message), 0u);
  EXPECT_EQ(stop.progress + stop.other, 2u);
  EXPECT_EQ(bytes_of(flat), before);

  // No output at all, no input: refused before anything is read.
  EXPECT_EQ(deepcut_file_merge(inputs, 3, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr),
            DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_EQ(deepcut_file_merge(nullptr, 1, nullptr, flat.c_str(), nullptr, nullptr, nullptr, nullptr),
            DEEPCUT_STATUS_NULL_ARGUMENT);
}

TEST(FileCalls, ReadFlatExrGivesWhatWasWritten) {
  const std::vector<std::string> scene = lowres_scene();
  REQUIRE_DATA(scene[0]);
  TempDir tmp;
  const deepcut::Flat flat = deepcut::flatten(read_deep(scene[0]));
  for (const uint32_t half : {0u, 1u}) {
    const std::string path = tmp / ("balls" + std::to_string(half) + ".exr");
    deepcut::check(deepcut_write_flat_exr(flat.get(), path.c_str(), half));
    const deepcut::Flat back = deepcut::read_flat_exr(path);
    const DeepcutWindow a = back.window(), b = flat.window();
    EXPECT_EQ(std::vector<int32_t>({a.x_min, a.y_min, a.x_max, a.y_max}),
              std::vector<int32_t>({b.x_min, b.y_min, b.x_max, b.y_max}));
    const ExrFlat exr = read_with_openexr(path);
    for (const std::string& name : flat.channel_names()) {
      // What OpenEXR reads from the file, and, for FLOAT, what was written.
      EXPECT_TRUE(bits_of(back.read(name)) == exr.bits.at(name)) << name << " half " << half;
      if (!half) {
        EXPECT_TRUE(bits_of(back.read(name)) == bits_of(flat.read(name))) << name;
      }
    }
  }
  EXPECT_THROW(deepcut::read_flat_exr(scene[0]), deepcut::Error);  // a deep file
}

TEST(FileCalls, OtherCallsRunThroughTheWrapper) {
  const std::vector<std::string> scene = lowres_scene();
  REQUIRE_DATA(scene[0], scene[1], scene[2]);
  TempDir tmp;
  DeepcutFileOptions o = float_flat_options();
  // cutouts of each file by the other two, deep and flat
  const DeepcutFileSummary c =
      deepcut::files::cutout(scene[0], {scene[1], scene[2]}, tmp / "cut.exr", tmp / "cut-deep.exr", o);
  EXPECT_GT(c.output_samples, 0u);
  const deepcut::Flat cut = deepcut::read_flat_exr(tmp / "cut.exr");
  const deepcut::Image balls = read_deep(scene[0]), leaves = read_deep(scene[1]),
                       trunks = read_deep(scene[2]);
  EXPECT_EQ(bits_of(cut.read("A")), bits_of(deepcut::cutout(balls, {leaves, trunks}).read("A")));
  // reduce with one step, the summary holding it
  DeepcutReduceSteps steps = deepcut::files::no_steps();
  steps.cull = 1.0;
  const DeepcutFileSummary r = deepcut::files::reduce(tmp / "cut-deep.exr", steps, tmp / "culled.exr", o);
  EXPECT_EQ(r.step_count, 1u);
  EXPECT_EQ(r.steps[0].samples_in, c.output_samples);
  EXPECT_EQ(r.reduction.samples_out, r.output_samples);
  // crop, counts
  const DeepcutWindow w{10, 20, 109, 69};
  deepcut::files::crop(scene[0], w, tmp / "crop.exr", o);
  deepcut::files::counts(tmp / "crop.exr", tmp / "counts.exr", o);
  const deepcut::Flat counts = deepcut::read_flat_exr(tmp / "counts.exr");
  EXPECT_EQ(deepcut::pixel_count(counts.window()), 100u * 50u);
}

/// objectid.deep.exr's objectID attribute, as OpenEXR reads it: "name,...,id" strings.
std::vector<std::string> object_ids_with_openexr(const std::string& path) {
  Imf::MultiPartInputFile file(path.c_str());
  const auto* a = file.header(0).findTypedAttribute<Imf::StringVectorAttribute>("objectID");
  if (!a) throw std::runtime_error(path + " has no objectID attribute");
  return a->value();
}

TEST(Manifest, TheObjectIdStringVectorIsOneGroup) {
  const std::string path = test_data::file("openexr-test-images/objectid.deep.exr");
  REQUIRE_DATA(path);
  const deepcut::Manifest m = deepcut::Manifest::read(path);
  ASSERT_EQ(m.group_count(), 1u);
  const deepcut::Manifest::Group g = m.group(0);
  EXPECT_EQ(g.encoding_scheme, "objectID");
  EXPECT_EQ(g.hash_scheme, "none");
  EXPECT_EQ(g.components, "name");
  EXPECT_EQ(g.channels, "");
  EXPECT_EQ(g.entry_count, 100u);

  const std::vector<std::string> strings = object_ids_with_openexr(path);
  ASSERT_EQ(strings.size(), 100u);
  const std::vector<deepcut::Manifest::Entry> entries = m.entries(0);
  ASSERT_EQ(entries.size(), strings.size());
  std::vector<uint64_t> blobs;
  for (std::size_t i = 0; i < strings.size(); ++i) {
    const std::size_t comma = strings[i].rfind(',');
    EXPECT_EQ(entries[i].names, strings[i].substr(0, comma));
    EXPECT_EQ(entries[i].id, std::stoull(strings[i].substr(comma + 1))) << strings[i];
    if (strings[i].rfind("blob/", 0) == 0) blobs.push_back(entries[i].id);
  }
  EXPECT_FALSE(blobs.empty());
  EXPECT_EQ(m.lookup("blob/*"), blobs);
  EXPECT_EQ(m.lookup("*").size(), 100u);
  EXPECT_TRUE(m.lookup("no such object").empty());
  EXPECT_TRUE(m.lookup("id", "blob/*").empty());  // the group lists no channel
  EXPECT_THROW(m.group(1), deepcut::Error);
  EXPECT_THROW(deepcut::Manifest::read(path, "no such part"), deepcut::Error);
}

TEST(Manifest, OpenExrsIdManifestReadsBackEntryForEntry) {
  TempDir tmp;
  const std::string path = tmp / "manifest.exr";
  const std::string command = std::string(DEEPCUT_ID_MANIFEST_WRITER) + " '" + path + "'";
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string printed;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) printed.append(buffer, n);
  ASSERT_EQ(::pclose(pipe), 0) << command;

  // CHANNEL<TAB>ID<TAB>NAMES per entry, in the writer's order.
  std::map<std::string, std::vector<deepcut::Manifest::Entry>> want;
  std::istringstream lines(printed);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("PIXEL\t", 0) == 0) continue;
    const std::size_t a = line.find('\t'), b = line.find('\t', a + 1);
    want[line.substr(0, a)].push_back({std::stoull(line.substr(a + 1, b - a - 1)), line.substr(b + 1)});
  }
  ASSERT_EQ(want.size(), 2u);

  const deepcut::Manifest m = deepcut::Manifest::read(path);
  const std::vector<deepcut::Manifest::Group> groups = m.groups();
  ASSERT_EQ(groups.size(), 2u);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    ASSERT_EQ(want.count(groups[g].channels), 1u) << groups[g].channels;
    const auto& expected = want[groups[g].channels];
    const std::vector<deepcut::Manifest::Entry> got = m.entries(g);
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].id, expected[i].id);
      EXPECT_EQ(got[i].names, expected[i].names);
    }
    EXPECT_EQ(groups[g].encoding_scheme, "id");
  }
  EXPECT_EQ(groups[0].channels, "id");
  EXPECT_EQ(groups[0].components, "model,material");
  EXPECT_EQ(groups[0].hash_scheme, "MurmurHash3_32");
  EXPECT_EQ(groups[0].lifetime, 1u);  // shot
  EXPECT_EQ(groups[1].hash_scheme, "none");

  std::vector<uint64_t> set;
  for (const auto& e : want["id"]) {
    if (e.names.rfind("/set/", 0) == 0) set.push_back(e.id);
  }
  EXPECT_EQ(set.size(), 3u);
  EXPECT_EQ(m.lookup("id", "/set/*"), set);
  EXPECT_EQ(m.lookup("/set/*"), set);
  EXPECT_EQ(m.lookup("particleid", "/set/*"), std::vector<uint64_t>{});
  EXPECT_EQ(m.lookup("particleid", "smoke"), std::vector<uint64_t>{300});
  std::vector<uint64_t> wood;
  for (const auto& e : want["id"]) {
    if (e.names.size() > 5 && e.names.compare(e.names.size() - 5, 5, ",wood") == 0) wood.push_back(e.id);
  }
  EXPECT_EQ(wood.size(), 2u);
  EXPECT_EQ(m.lookup("wood"), wood);  // any one of an entry's names
}

}  // namespace
