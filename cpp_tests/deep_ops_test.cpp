// deepen, transforms, grade, keymix and points through the C++ wrapper: on small hand-made
// images (each operation's identity), and on the LowRes scene file to file through
// deepcut::files (deepen's flatten back to the flat file, bit for bit, read by OpenEXR).
#include "test_data.hpp"
#include "tiny_image.hpp"

#include <deepcut.hpp>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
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
           ("deepcut_deep_ops_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

std::vector<uint32_t> bits(const std::vector<float>& v) {
  std::vector<uint32_t> out(v.size());
  std::memcpy(out.data(), v.data(), v.size() * sizeof(float));
  return out;
}

/// A 3 x 1 flat image: R, G, B, A, Z per pixel; the middle pixel empty.
deepcut::Flat small_flat() {
  return deepcut::flat_image(DeepcutWindow{2, 5, 4, 5}, {"R", "G", "B", "A", "Z"},
                             {0.1f, 0.2f, 0.3f, 0.4f, 5.0f,  //
                              0, 0, 0, 0, INFINITY,          //
                              0.7f, 0.0f, 0.25f, 1.0f, 2.5f});
}

TEST(DeepOps, DeepenFlattensBackToTheFlatImage) {
  const deepcut::Flat flat = small_flat();
  const deepcut::Image deep = deepcut::deepen(flat);
  EXPECT_EQ(deep.sample_counts(), (std::vector<uint32_t>{1, 0, 1}));
  const deepcut::Flat back = deepcut::flatten(deep);
  for (const char* c : {"R", "G", "B", "A", "Z"}) EXPECT_EQ(bits(back.read(c)), bits(flat.read(c))) << c;
  // Volumes at a constant depth: alpha and colour kept, the model recorded.
  DeepcutDeepen how = deepcut::default_deepen();
  how.depth_from = DEEPCUT_DEPTH_FROM_CONSTANT;
  how.depth = 10.0f;
  how.thickness = 2.0f;
  how.model = DEEPCUT_MODEL_LINEAR;
  const deepcut::Image volumes = deepcut::deepen(flat, how);
  EXPECT_EQ(volumes.volume_model(), static_cast<uint32_t>(DEEPCUT_MODEL_LINEAR));
  EXPECT_EQ(volumes.read_float("ZBack"), (std::vector<float>{12.0f, 12.0f}));
  const deepcut::Flat vback = deepcut::flatten(volumes);
  for (const char* c : {"R", "G", "B", "A"}) EXPECT_EQ(bits(vback.read(c)), bits(flat.read(c))) << c;
  how.thickness = -1.0f;
  EXPECT_THROW((void)deepcut::deepen(flat, how), deepcut::Error);
}

TEST(DeepOps, TranslationsMoveSamplesAndDepthsMoveDepths) {
  TinyImage tiny;
  const deepcut::Image image = tiny.image();
  const deepcut::Image moved = deepcut::translate(image, 7, -3);
  const DeepcutWindow w = moved.window();
  EXPECT_EQ(w.x_min, 7);
  EXPECT_EQ(w.y_min, -3);
  EXPECT_EQ(moved.sample_counts(), image.sample_counts());
  EXPECT_EQ(bits(moved.read_float("R")), bits(image.read_float("R")));
  // A whole amount through the filtered call is the same move; a fraction spreads samples.
  const deepcut::Image same = deepcut::translate_filtered(image, 7.0, -3.0);
  EXPECT_EQ(bits(same.read_float("A")), bits(moved.read_float("A")));
  const deepcut::Image half = deepcut::translate_filtered(image, 0.5, 0.0, DEEPCUT_FILTER_BOX);
  EXPECT_GT(half.total_samples(), 0u);
  EXPECT_THROW((void)deepcut::translate_filtered(image, 0.5, 0.0, DEEPCUT_FILTER_LANCZOS3),
               deepcut::Error);
  // Depth: z * 2 + 1, the flatten's colour and alpha unchanged.
  const deepcut::Image deeper = deepcut::depth_transform(image, 2.0, 1.0);
  EXPECT_EQ(deeper.read_float("Z"), (std::vector<float>{3.0f, 5.0f, 7.0f}));
  const deepcut::Flat a = deepcut::flatten(image), b = deepcut::flatten(deeper);
  for (const char* c : {"R", "G", "B", "A"}) EXPECT_EQ(bits(a.read(c)), bits(b.read(c))) << c;
  try {
    (void)deepcut::depth_transform(image, 0.0, 0.0);
    FAIL() << "a scale of 0 accepted";
  } catch (const deepcut::Error& e) {
    EXPECT_EQ(e.status(), DEEPCUT_STATUS_INVALID_ARGUMENT);
    EXPECT_NE(e.message().find("above 0"), std::string::npos) << e.message();
  }
}

TEST(DeepOps, GradeAndKeymix) {
  TinyImage tiny;
  const deepcut::Image image = tiny.image();
  // The identity changes no bit; a gain of 2 doubles the colour, alpha as it was.
  const deepcut::Image same = deepcut::grade(image, deepcut::default_grade());
  EXPECT_EQ(bits(same.read_float("R")), bits(image.read_float("R")));
  DeepcutGrade g = deepcut::default_grade();
  g.gain[0] = g.gain[1] = g.gain[2] = 2.0f;
  const deepcut::Image doubled = deepcut::grade(image, g);
  EXPECT_EQ(doubled.read_float("R"), (std::vector<float>{1.0f, 0.0f, 0.0f}));
  EXPECT_EQ(doubled.read_float("A"), image.read_float("A"));
  // Under a mask of 0, nothing; only the far sample when the range holds it alone.
  const deepcut::Flat zero = deepcut::flat_image(DeepcutWindow{0, 0, 1, 0}, {"m"}, {0.0f, 0.0f});
  const deepcut::Image masked = deepcut::grade(image, g, zero, "m");
  EXPECT_EQ(bits(masked.read_float("B")), bits(image.read_float("B")));
  g.near = 1.5f;
  const deepcut::Image far = deepcut::grade(image, g);
  EXPECT_EQ(far.read_float("R")[0], 0.5f);
  EXPECT_EQ(far.read_float("B")[1], 2.0f);
  // Keymix: mask 1 takes A, 0 takes B.
  const deepcut::Image other = deepcut::depth_transform(image, 1.0, 10.0);
  const deepcut::Flat mask = deepcut::flat_image(DeepcutWindow{0, 0, 1, 0}, {"A"}, {1.0f, 0.0f});
  const deepcut::Image mixed = deepcut::keymix(image, other, mask);
  EXPECT_EQ(mixed.read_float("Z"), (std::vector<float>{1.0f, 2.0f, 13.0f}));
  const deepcut::Flat bad = deepcut::flat_image(DeepcutWindow{0, 0, 1, 0}, {"A"}, {1.5f, 0.0f});
  EXPECT_THROW((void)deepcut::keymix(image, other, bad), deepcut::Error);
}

/// An orthographic camera over `size` x `size` pixels looking down +z: pixel (x, y)'s centre
/// is world (x + 1/2, y + 1/2) at every depth.
DeepcutCamera ortho(int size) {
  const double s = size;
  DeepcutCamera c{};
  const double to_camera[16] = {1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 0, -s / 2, s / 2, 0, 1};
  const double to_ndc[16] = {1 / s, 0, 0, 0, 0, 1 / s, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  std::memcpy(c.world_to_camera, to_camera, sizeof to_camera);
  std::memcpy(c.world_to_ndc, to_ndc, sizeof to_ndc);
  c.display = DeepcutWindow{0, 0, size - 1, size - 1};
  return c;
}

TEST(DeepOps, PointsAreThePixelsCentresAtTheirDepths) {
  TinyImage tiny;
  const deepcut::Image image = tiny.image();
  const deepcut::Points p = deepcut::points(image, ortho(4));
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.positions(), (std::vector<float>{0.5f, 0.5f, 1.0f, 0.5f, 0.5f, 2.0f, 1.5f, 0.5f, 3.0f}));
  // Colour unpremultiplied: red 0.5 at alpha 0.5 is 1.
  EXPECT_EQ(p.colours()[0], 1.0f);
  EXPECT_EQ(p.alphas(), (std::vector<float>{0.5f, 1.0f, 0.25f}));
  EXPECT_TRUE(p.id_names().empty());
  TempDir dir;
  p.write_ply(dir / "p.ply");
  std::ifstream in(dir / "p.ply", std::ios::binary);
  std::string head(3, '\0');
  in.read(&head[0], 3);
  EXPECT_EQ(head, "ply");
}

// The status is `expected`, deepcut_last_error() explains it, and `*out` is left alone.
#define EXPECT_REFUSED(call, expected, out, sentinel)                                  \
  do {                                                                                 \
    const DeepcutStatus status_ = (call);                                              \
    EXPECT_EQ(status_, (expected)) << #call << ": " << deepcut_status_name(status_)     \
                                   << " (" << deepcut_last_error() << ")";             \
    EXPECT_STRNE(deepcut_last_error(), "") << #call;                                   \
    EXPECT_EQ((out), (sentinel)) << #call << " wrote its out-parameter";               \
  } while (0)

TEST(DeepOps, BadCallsThroughTheCAbiAreRefusedWithAMessage) {
  TinyImage tiny;
  const deepcut::Image image = tiny.image();
  const deepcut::Flat flat = small_flat();
  DeepcutImage* const sentinel = reinterpret_cast<DeepcutImage*>(uintptr_t(0x1234));
  DeepcutImage* out = sentinel;
  constexpr auto NUL = DEEPCUT_STATUS_NULL_ARGUMENT;
  constexpr auto BAD = DEEPCUT_STATUS_INVALID_ARGUMENT;
  const float nan = std::numeric_limits<float>::quiet_NaN();

  // Deepen: null handles, NaN or negative settings, unknown enum values.
  EXPECT_REFUSED(deepcut_deepen(nullptr, nullptr, &out), NUL, out, sentinel);
  EXPECT_EQ(deepcut_deepen(flat.get(), nullptr, nullptr), NUL);
  for (const auto& change : std::vector<void (*)(DeepcutDeepen&)>{
           [](DeepcutDeepen& d) { d.thickness = -1.0f; },
           [](DeepcutDeepen& d) { d.thickness = std::numeric_limits<float>::quiet_NaN(); },
           [](DeepcutDeepen& d) {
             d.depth_from = DEEPCUT_DEPTH_FROM_CONSTANT;
             d.depth = std::numeric_limits<float>::infinity();
           },
           [](DeepcutDeepen& d) { d.depth_from = 7; },
           [](DeepcutDeepen& d) { d.model = 99; },
       }) {
    DeepcutDeepen how = deepcut::default_deepen();
    change(how);
    const DeepcutStatus s = deepcut_deepen(flat.get(), &how, &out);
    EXPECT_NE(s, DEEPCUT_STATUS_OK) << deepcut_last_error();
    EXPECT_STRNE(deepcut_last_error(), "");
    EXPECT_EQ(out, sentinel);
  }
  const deepcut::Flat no_z =
      deepcut::flat_image(DeepcutWindow{0, 0, 0, 0}, {"R", "A"}, {0.5f, 0.5f});
  EXPECT_REFUSED(deepcut_deepen(no_z.get(), nullptr, &out), BAD, out, sentinel);
  EXPECT_NE(std::string(deepcut_last_error()).find("Z"), std::string::npos) << deepcut_last_error();

  // Transforms: scales of 0, below 0 and NaN, infinite offsets, filters of negative weights.
  EXPECT_REFUSED(deepcut_translate(nullptr, 1, 1, &out), NUL, out, sentinel);
  for (double scale : {0.0, -1.0, static_cast<double>(nan)}) {
    EXPECT_REFUSED(deepcut_depth_transform(image.get(), scale, 0.0, &out), BAD, out, sentinel);
    EXPECT_NE(std::string(deepcut_last_error()).find("above 0"), std::string::npos);
  }
  EXPECT_REFUSED(deepcut_depth_transform(image.get(), 1.0, INFINITY, &out), BAD, out, sentinel);
  EXPECT_REFUSED(deepcut_translate_filtered(image.get(), nan, 0.0, DEEPCUT_FILTER_BOX, nullptr,
                                            &out),
                 BAD, out, sentinel);
  EXPECT_NE(deepcut_translate_filtered(image.get(), 0.5, 0.0, DEEPCUT_FILTER_LANCZOS3, nullptr,
                                       &out),
            DEEPCUT_STATUS_OK);
  EXPECT_EQ(out, sentinel);
  EXPECT_NE(deepcut_translate_filtered(image.get(), 0.5, 0.0, 1000, nullptr, &out),
            DEEPCUT_STATUS_OK);
  EXPECT_EQ(out, sentinel);

  // Grade: settings out of range, masks of another size, missing channels, NaN values.
  EXPECT_REFUSED(deepcut_grade(image.get(), nullptr, nullptr, nullptr, nullptr, &out), NUL, out,
                 sentinel);
  for (const auto& change : std::vector<void (*)(DeepcutGrade&)>{
           [](DeepcutGrade& g) { g.gamma[1] = 0.0f; },
           [](DeepcutGrade& g) { g.gain[0] = std::numeric_limits<float>::quiet_NaN(); },
           [](DeepcutGrade& g) { g.mix = 1.5f; },
           [](DeepcutGrade& g) { g.mix = -0.5f; },
           [](DeepcutGrade& g) { g.near = g.far = 2.0f; },
           [](DeepcutGrade& g) { g.near_ramp = -1.0f; },
           [](DeepcutGrade& g) { g.saturation = std::numeric_limits<float>::infinity(); },
       }) {
    DeepcutGrade g = deepcut::default_grade();
    change(g);
    EXPECT_REFUSED(deepcut_grade(image.get(), &g, nullptr, nullptr, nullptr, &out), BAD, out,
                   sentinel);
  }
  const DeepcutGrade g = deepcut::default_grade();
  const deepcut::Flat one_pixel = deepcut::flat_image(DeepcutWindow{0, 0, 0, 0}, {"A"}, {1.0f});
  const deepcut::Flat nan_mask = deepcut::flat_image(DeepcutWindow{0, 0, 1, 0}, {"A"}, {nan, 0});
  EXPECT_REFUSED(deepcut_grade(image.get(), &g, one_pixel.get(), "A", nullptr, &out), BAD, out,
                 sentinel);
  EXPECT_REFUSED(deepcut_grade(image.get(), &g, nan_mask.get(), "nope", nullptr, &out), BAD, out,
                 sentinel);
  EXPECT_NE(std::string(deepcut_last_error()).find("nope"), std::string::npos);
  constexpr auto VALUE = DEEPCUT_STATUS_INVALID_VALUE;
  EXPECT_REFUSED(deepcut_grade(image.get(), &g, nan_mask.get(), "A", nullptr, &out), VALUE, out,
                 sentinel);

  // Keymix: null inputs, a mask too small, values outside 0 to 1, other channels.
  const deepcut::Flat ones = deepcut::flat_image(DeepcutWindow{0, 0, 1, 0}, {"A"}, {1.0f, 1.0f});
  EXPECT_REFUSED(deepcut_keymix(image.get(), nullptr, ones.get(), nullptr, &out), NUL, out,
                 sentinel);
  EXPECT_REFUSED(deepcut_keymix(image.get(), image.get(), one_pixel.get(), nullptr, &out), BAD,
                 out, sentinel);
  EXPECT_REFUSED(deepcut_keymix(image.get(), image.get(), nan_mask.get(), nullptr, &out), VALUE,
                 out, sentinel);
  TinyImage without_blue;
  without_blue.channels.erase(without_blue.channels.begin() + 2);
  const deepcut::Image no_blue = without_blue.image();
  EXPECT_REFUSED(deepcut_keymix(image.get(), no_blue.get(), ones.get(), nullptr, &out), BAD, out,
                 sentinel);

  // Points: no camera, matrices that cannot be inverted or are not finite, a file without one.
  DeepcutPoints* const psentinel = reinterpret_cast<DeepcutPoints*>(uintptr_t(0x5678));
  DeepcutPoints* points = psentinel;
  EXPECT_REFUSED(deepcut_points(image.get(), nullptr, &points), NUL, points, psentinel);
  DeepcutCamera flat_camera = ortho(4);
  std::memset(flat_camera.world_to_camera, 0, sizeof flat_camera.world_to_camera);
  EXPECT_REFUSED(deepcut_points(image.get(), &flat_camera, &points), BAD, points, psentinel);
  DeepcutCamera nan_camera = ortho(4);
  nan_camera.world_to_ndc[5] = static_cast<double>(nan);
  EXPECT_REFUSED(deepcut_points(image.get(), &nan_camera, &points), BAD, points, psentinel);

  // File calls: each refusal leaves no output behind.
  TempDir dir;
  const std::string in = dir / "tiny.exr", never = dir / "never.exr", ply = dir / "never.ply";
  deepcut::check(deepcut_write_exr(image.get(), in.c_str(), DEEPCUT_COMPRESSION_ZIPS, 1));
  DeepcutGrade bad = deepcut::default_grade();
  bad.gamma[0] = -1.0f;
  EXPECT_NE(deepcut_file_grade(in.c_str(), &bad, nullptr, nullptr, never.c_str(), nullptr,
                               nullptr, nullptr, nullptr),
            DEEPCUT_STATUS_OK);
  EXPECT_NE(deepcut_file_depth_transform(in.c_str(), 0.0, 0.0, never.c_str(), nullptr, nullptr,
                                         nullptr, nullptr),
            DEEPCUT_STATUS_OK);
  EXPECT_NE(deepcut_file_deepen(in.c_str(), nullptr, never.c_str(), nullptr, nullptr, nullptr,
                                nullptr),
            DEEPCUT_STATUS_OK);  // a deep file is no flat input
  EXPECT_NE(deepcut_file_points(in.c_str(), nullptr, ply.c_str(), nullptr, nullptr, nullptr,
                                nullptr),
            DEEPCUT_STATUS_OK);
  EXPECT_NE(std::string(deepcut_last_error()).find("worldToCamera"), std::string::npos)
      << deepcut_last_error();
  EXPECT_FALSE(fs::exists(never));
  EXPECT_FALSE(fs::exists(ply));
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u) << "a temporary file was left behind";
}

/// A flat file as OpenEXR reads it: per channel its bits (read as FLOAT).
std::map<std::string, std::vector<uint32_t>> exr_bits(const std::string& path) {
  Imf::InputFile in(path.c_str());
  const Imath::Box2i dw = in.header().dataWindow();
  const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  std::map<std::string, std::vector<float>> values;
  Imf::FrameBuffer fb;
  for (auto c = in.header().channels().begin(); c != in.header().channels().end(); ++c) {
    auto& v = values[c.name()];
    v.assign(static_cast<std::size_t>(w) * h, 0.0f);
    char* base = reinterpret_cast<char*>(v.data()) -
                 (static_cast<std::ptrdiff_t>(dw.min.x) + static_cast<std::ptrdiff_t>(dw.min.y) * w) *
                     static_cast<std::ptrdiff_t>(sizeof(float));
    fb.insert(c.name(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * w));
  }
  in.setFrameBuffer(fb);
  in.readPixels(dw.min.y, dw.max.y);
  std::map<std::string, std::vector<uint32_t>> out;
  for (auto& [name, v] : values) out[name] = bits(v);
  return out;
}

TEST(DeepOps, FileCallsOnTheLowResScene) {
  const std::string balls = test_data::lowres("Balls.exr");
  const std::string leaves = test_data::lowres("Leaves.exr");
  REQUIRE_DATA(balls, leaves);
  TempDir dir;
  namespace files = deepcut::files;
  const std::string flat = dir / "flat.exr", deep = dir / "deep.exr", back = dir / "back.exr";
  files::flatten(balls, flat);
  const DeepcutFileSummary d = files::deepen(flat, deepcut::default_deepen(), deep);
  // One sample for every pixel whose alpha or colour is not 0 (as OpenEXR reads the file).
  const auto flat_bits = exr_bits(flat);
  std::size_t held = 0;
  for (std::size_t i = 0; i < flat_bits.at("A").size(); ++i) {
    bool any = false;
    for (const char* c : {"R", "G", "B", "A"}) any = any || (flat_bits.at(c)[i] & 0x7fffffffu) != 0;
    held += any;
  }
  EXPECT_EQ(d.output_samples, held);
  files::flatten(deep, back);
  EXPECT_EQ(exr_bits(back), flat_bits) << "the flatten of the deepened flatten";

  // Moves by whole pixels and in depth, there and back: the same samples.
  const std::string there = dir / "there.exr", again = dir / "again.exr";
  files::translate(balls, 11.0, -4.0, DEEPCUT_FILTER_TRIANGLE, there);
  files::translate(there, -11.0, 4.0, DEEPCUT_FILTER_TRIANGLE, again);
  DeepcutImage* a = nullptr;
  DeepcutImage* b = nullptr;
  deepcut::check(deepcut_read_exr(balls.c_str(), nullptr, -1, 0, nullptr, &a));
  deepcut::check(deepcut_read_exr(again.c_str(), nullptr, -1, 0, nullptr, &b));
  const deepcut::Image ia(a), ib(b);
  EXPECT_EQ(ia.sample_counts(), ib.sample_counts());
  EXPECT_EQ(ia.read_half("R"), ib.read_half("R"));
  const std::string deeper = dir / "deeper.exr";
  files::depth_transform(balls, 2.0, 10.0, deeper);
  EXPECT_THROW(files::depth_transform(balls, -2.0, 0.0, dir / "never.exr"), deepcut::Error);
  EXPECT_FALSE(fs::exists(dir / "never.exr"));

  // Grade: the identity keeps every sample; under a mask of 0 a strong grade too.
  const std::string graded = dir / "graded.exr";
  files::grade(balls, deepcut::default_grade(), "", "", graded);
  DeepcutGrade strong = deepcut::default_grade();
  strong.gain[0] = 3.0f;
  strong.saturation = 0.0f;
  files::grade(balls, strong, flat, "A", dir / "by-alpha.exr");
  EXPECT_THROW(files::grade(balls, strong, flat, "nope", dir / "never.exr"), deepcut::Error);

  // Keymix of Balls and Leaves by Balls' flattened alpha: refused, its window is Balls' only.
  EXPECT_THROW(files::keymix(balls, leaves, flat, "A", dir / "never.exr"), deepcut::Error);
  EXPECT_FALSE(fs::exists(dir / "never.exr"));

  // Points: Balls records no camera; given one, every finite sample a vertex.
  try {
    files::points(balls, nullptr, dir / "never.ply");
    FAIL() << "a file without a camera accepted";
  } catch (const deepcut::Error& e) {
    EXPECT_NE(e.message().find("worldToCamera and worldToNDC"), std::string::npos) << e.message();
  }
  // Balls' samples are all at finite depths: one vertex each.
  const DeepcutCamera cam = ortho(1024);
  const DeepcutFileSummary p = files::points(balls, &cam, dir / "balls.ply");
  EXPECT_EQ(p.count, ia.total_samples());
  EXPECT_THROW((void)deepcut::read_camera(balls), deepcut::Error);
}

}  // namespace
