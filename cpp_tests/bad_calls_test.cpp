// Bad calls through the C API return the documented status with a message, leave
// out-parameters alone, and never crash.
#include "tiny_image.hpp"

#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace {

// The status is `expected` and deepcut_last_error() explains it.
#define EXPECT_FAILS(call, expected)                                                   \
  do {                                                                                 \
    const DeepcutStatus status_ = (call);                                              \
    EXPECT_EQ(status_, (expected)) << #call << ": " << deepcut_status_name(status_)     \
                                   << " (" << deepcut_last_error() << ")";             \
    EXPECT_STRNE(deepcut_last_error(), "") << #call;                                   \
  } while (0)

DeepcutImage* const kSentinel = reinterpret_cast<DeepcutImage*>(uintptr_t(0x1234));
DeepcutFlat* const kFlatSentinel = reinterpret_cast<DeepcutFlat*>(uintptr_t(0x5678));

TEST(BadCalls, VersionMatchesTheHeader) {
  EXPECT_STREQ(deepcut_version(), DEEPCUT_VERSION_STRING);
  EXPECT_EQ(deepcut::version(), std::to_string(DEEPCUT_VERSION_MAJOR) + "." +
                                    std::to_string(DEEPCUT_VERSION_MINOR) + "." +
                                    std::to_string(DEEPCUT_VERSION_PATCH));
  EXPECT_STREQ(deepcut_status_name(DEEPCUT_STATUS_OK), "DEEPCUT_STATUS_OK");
  EXPECT_STREQ(deepcut_status_name(1000), "unknown status");
}

TEST(BadCalls, FreeingNullIsANoOp) {
  deepcut_image_free(nullptr);
  deepcut_flat_free(nullptr);
  deepcut_reader_free(nullptr);
  deepcut_deep_writer_free(nullptr);
  deepcut_flat_writer_free(nullptr);
}

TEST(BadCalls, SuccessClearsTheLastError) {
  DeepcutOptions o;
  EXPECT_FAILS(deepcut_options_default(nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_EQ(deepcut_options_default(&o), DEEPCUT_STATUS_OK);
  EXPECT_STREQ(deepcut_last_error(), "");
}

TEST(BadCalls, NullArguments) {
  TinyImage tiny;
  const deepcut::Image img = tiny.image();
  const DeepcutImageDesc desc = tiny.desc();
  DeepcutImage* out = kSentinel;
  DeepcutFlat* flat = kFlatSentinel;

  EXPECT_FAILS(deepcut_image_new(nullptr, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_image_new(&desc, nullptr, nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  DeepcutImageDesc no_counts = desc;
  no_counts.counts = nullptr;
  EXPECT_FAILS(deepcut_image_new(&no_counts, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  DeepcutImageDesc no_channels = desc;
  no_channels.channels = nullptr;
  EXPECT_FAILS(deepcut_image_new(&no_channels, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  std::vector<DeepcutChannel> chans = tiny.channels;
  chans[0].data = nullptr;
  DeepcutImageDesc null_data = desc;
  null_data.channels = chans.data();
  EXPECT_FAILS(deepcut_image_new(&null_data, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  chans = tiny.channels;
  chans[1].name = nullptr;
  null_data.channels = chans.data();
  EXPECT_FAILS(deepcut_image_new(&null_data, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  // A per-pixel table whose pointer for a pixel with samples is NULL.
  const void* table[2] = {tiny.R.data(), nullptr};
  chans = tiny.channels;
  chans[0] = deepcut::per_pixel_channel("R", DEEPCUT_TYPE_FLOAT, table);
  null_data.channels = chans.data();
  EXPECT_FAILS(deepcut_image_new(&null_data, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_EQ(out, kSentinel);

  DeepcutWindow w{};
  uint64_t n = 0;
  std::size_t k = 0;
  EXPECT_FAILS(deepcut_image_window(nullptr, &w), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_image_window(img.get(), nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_image_total_samples(nullptr, &n), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_image_channel_count(img.get(), nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_image_sample_counts(img.get(), nullptr, 2), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_image_read(img.get(), nullptr, 1), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_flat_channel_count(nullptr, &k), DEEPCUT_STATUS_NULL_ARGUMENT);

  EXPECT_FAILS(deepcut_flatten(nullptr, nullptr, &flat), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_flatten(img.get(), nullptr, nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_merge(nullptr, 2, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  const DeepcutImage* with_null[2] = {img.get(), nullptr};
  EXPECT_FAILS(deepcut_merge(with_null, 2, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_merge_flat(with_null, 2, nullptr, &flat), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_cutout(img.get(), with_null, 2, nullptr, &flat), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_cutout_deep(nullptr, with_null, 1, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_tidy(img.get(), nullptr, nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_composite(with_null, nullptr, 1, nullptr, &flat), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_composite_deep(with_null, nullptr, 1, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  const DeepcutWindow cw{0, 0, 1, 1};
  EXPECT_FAILS(deepcut_crop(nullptr, &cw, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_crop(img.get(), nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_crop(img.get(), &cw, nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_flat_crop(nullptr, &cw, &flat), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_resize_with_error(nullptr, 1, 1, DEEPCUT_FILTER_LANCZOS3, nullptr, &out, nullptr),
               DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_resize_with_error(img.get(), 1, 1, DEEPCUT_FILTER_LANCZOS3, nullptr, nullptr, nullptr),
               DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_EQ(out, kSentinel);
  EXPECT_EQ(flat, kFlatSentinel);

  const deepcut::Flat f = deepcut::flatten(img);
  float px[2];
  EXPECT_FAILS(deepcut_flat_read(f.get(), nullptr, px, 0, 0), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_flat_read(f.get(), "R", nullptr, 0, 0), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_flat_channel_name(f.get(), 0, nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);

  // Reading and writing by rows.
  DeepcutReader* reader = nullptr;
  DeepcutDeepWriter* dw = nullptr;
  DeepcutFlatWriter* fw = nullptr;
  DeepcutWindow rw{0, 0, 3, 3};
  uint64_t bytes = 0;
  EXPECT_FAILS(deepcut_reader_open(nullptr, nullptr, -1, &reader), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_reader_open("x.exr", nullptr, -1, nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_reader_window(nullptr, &rw), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_reader_sample_bytes(nullptr, 0, 1, &bytes), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_reader_read_rows(nullptr, 0, 1, 0, 0, nullptr, &out), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_deep_writer_create(nullptr, &rw, img.get(), 2, nullptr, -1, 0, &dw), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_deep_writer_create("x.exr", nullptr, img.get(), 2, nullptr, -1, 0, &dw), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_deep_writer_create("x.exr", &rw, nullptr, 2, nullptr, -1, 0, &dw), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_deep_writer_create("x.exr", &rw, img.get(), 2, nullptr, -1, 0, nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_deep_writer_write(nullptr, img.get()), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_deep_writer_set_state(nullptr, 3), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_deep_writer_finish(nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_flat_writer_create("x.exr", &rw, nullptr, 1, nullptr, 0, &fw), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_flat_writer_write(nullptr, f.get()), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_FAILS(deepcut_flat_writer_finish(nullptr), DEEPCUT_STATUS_NULL_ARGUMENT);
  EXPECT_EQ(reader, nullptr);
  EXPECT_EQ(dw, nullptr);
  EXPECT_EQ(fw, nullptr);
}

TEST(BadCalls, ArgumentsThatDoNotFit) {
  TinyImage tiny;
  const deepcut::Image img = tiny.image();
  DeepcutImage* out = kSentinel;
  DeepcutFlat* flat = kFlatSentinel;

  // Sample counts asked for a window of another size.
  uint32_t counts[3];
  EXPECT_FAILS(deepcut_image_sample_counts(img.get(), counts, 3), DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_FAILS(deepcut_image_sample_counts(img.get(), counts, 1), DEEPCUT_STATUS_INVALID_ARGUMENT);
  // A window of negative size.
  DeepcutImageDesc d = tiny.desc();
  d.window = DeepcutWindow{5, 0, 2, 0};
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);
  // No channels at all, and no alpha.
  d = tiny.desc();
  d.channels = nullptr;
  d.channel_count = 0;
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);
  std::vector<DeepcutChannel> no_alpha = {tiny.channels[0], tiny.channels[4]};
  d = tiny.desc();
  d.channels = no_alpha.data();
  d.channel_count = no_alpha.size();
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);
  // The same channel twice.
  std::vector<DeepcutChannel> twice = tiny.channels;
  twice.push_back(tiny.channels[0]);
  d.channels = twice.data();
  d.channel_count = twice.size();
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);
  // A crop to more pixels than memory allows, an unknown filter.
  const DeepcutWindow huge{-2000000000, -2000000000, 2000000000, 2000000000};
  EXPECT_FAILS(deepcut_crop(img.get(), &huge, &out), DEEPCUT_STATUS_OUT_OF_MEMORY);
  double err = -1.0;
  EXPECT_FAILS(deepcut_resize_with_error(img.get(), 1, 1, 99, nullptr, &out, &err),
               DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_EQ(err, -1.0);
  // Channel index out of range.
  const char* name = nullptr;
  EXPECT_FAILS(deepcut_image_channel_info(img.get(), 99, &name, nullptr), DEEPCUT_STATUS_INVALID_ARGUMENT);
  // A composite without any element.
  const DeepcutImage* one[1] = {img.get()};
  const uint32_t holdout[1] = {DEEPCUT_PART_HOLDOUT};
  EXPECT_FAILS(deepcut_composite(one, holdout, 1, nullptr, &flat), DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_FAILS(deepcut_merge(one, 0, nullptr, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_EQ(out, kSentinel);
  EXPECT_EQ(flat, kFlatSentinel);
}

// Windows touching the ends of int32 are valid (found by fuzzing: the size check computed
// x_min - 1 in int32, which overflows at INT32_MIN).
TEST(BadCalls, WindowsAtTheEndsOfInt32) {
  TinyImage tiny;
  for (const DeepcutWindow w : {DeepcutWindow{INT32_MIN, INT32_MIN, INT32_MIN + 1, INT32_MIN},
                                DeepcutWindow{INT32_MAX - 1, INT32_MAX, INT32_MAX, INT32_MAX}}) {
    DeepcutImageDesc d = tiny.desc();
    d.window = w;
    DeepcutImage* out = nullptr;
    ASSERT_EQ(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_OK) << deepcut_last_error();
    DeepcutWindow got{};
    uint64_t total = 0;
    EXPECT_EQ(deepcut_image_window(out, &got), DEEPCUT_STATUS_OK);
    EXPECT_EQ(deepcut_image_total_samples(out, &total), DEEPCUT_STATUS_OK);
    EXPECT_EQ(got.x_min, w.x_min);
    EXPECT_EQ(got.y_max, w.y_max);
    EXPECT_EQ(total, 3u);
    deepcut_image_free(out);
  }
  // Below the first column by more than one: negative size, even at INT32_MIN.
  DeepcutImageDesc d = tiny.desc();
  d.window = DeepcutWindow{INT32_MIN + 2, 0, INT32_MIN, 0};
  DeepcutImage* out = kSentinel;
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_EQ(out, kSentinel);
}

TEST(BadCalls, UnknownEnumValues) {
  TinyImage tiny;
  const deepcut::Image img = tiny.image();
  DeepcutImage* out = kSentinel;
  DeepcutFlat* flat = kFlatSentinel;
  const DeepcutOptions good = deepcut::default_options();

  DeepcutOptions o = good;
  o.model = 7;
  EXPECT_FAILS(deepcut_flatten(img.get(), &o, &flat), DEEPCUT_STATUS_INVALID_ARGUMENT);
  o = good;
  o.coincidence = 4;
  EXPECT_FAILS(deepcut_tidy(img.get(), &o, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);
  o = good;
  o.depth = UINT32_MAX;
  EXPECT_FAILS(deepcut_flatten(img.get(), &o, &flat), DEEPCUT_STATUS_INVALID_ARGUMENT);

  DeepcutImageDesc d = tiny.desc();
  d.value_policy = 2;
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);
  std::vector<DeepcutChannel> chans = tiny.channels;
  chans[0].sample_type = 3;
  d = tiny.desc();
  d.channels = chans.data();
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);
  chans = tiny.channels;
  chans[2].layout = 2;
  d.channels = chans.data();
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);

  const DeepcutImage* two[2] = {img.get(), img.get()};
  const uint32_t parts[2] = {DEEPCUT_PART_ELEMENT, 2};
  EXPECT_FAILS(deepcut_composite(two, parts, 2, nullptr, &flat), DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_FAILS(deepcut_composite_deep(two, parts, 2, nullptr, &out), DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_EQ(out, kSentinel);
  EXPECT_EQ(flat, kFlatSentinel);
}

TEST(BadCalls, BadValuesAreRejectedOrRepairedAndCounted) {
  DeepcutImage* out = kSentinel;
  {
    TinyImage tiny;
    tiny.A[1] = std::numeric_limits<float>::quiet_NaN();
    DeepcutImageDesc d = tiny.desc();
    EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_INVALID_VALUE);
    EXPECT_EQ(out, kSentinel);
    d.value_policy = DEEPCUT_VALUES_SANITISE;
    DeepcutReport report{};
    ASSERT_EQ(deepcut_image_new(&d, &report, &out), DEEPCUT_STATUS_OK) << deepcut_last_error();
    deepcut::Image repaired(out);
    out = kSentinel;
    EXPECT_EQ(report.alpha_clamped, 1u);
    EXPECT_EQ(report.zback_raised, 0u);
    EXPECT_EQ(repaired.read_float("A")[1], 0.0f);  // NaN alpha is set to 0
  }
  {
    // Z > ZBack.
    TinyImage tiny;
    std::vector<float> zback = {1, 1.5f, 3};  // sample 1: Z 2 > ZBack 1.5
    tiny.channels.push_back(deepcut::contiguous_channel("ZBack", DEEPCUT_TYPE_FLOAT, zback.data()));
    DeepcutImageDesc d = tiny.desc();
    EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_INVALID_VALUE);
    EXPECT_EQ(out, kSentinel);
    d.value_policy = DEEPCUT_VALUES_SANITISE;
    DeepcutReport report{};
    ASSERT_EQ(deepcut_image_new(&d, &report, &out), DEEPCUT_STATUS_OK) << deepcut_last_error();
    deepcut::Image repaired(out);
    out = kSentinel;
    EXPECT_EQ(report.zback_raised, 1u);
    EXPECT_EQ(report.alpha_clamped, 0u);
    const std::vector<float> z = repaired.read_float("Z"), zb = repaired.read_float("ZBack");
    EXPECT_EQ(zb[1], z[1]);  // made a point at Z
  }
}

TEST(BadCalls, SampleTotalsThatOverflowByteOffsets) {
  // 2 x UINT32_MAX samples: fine as a count on 64 bits, but with a huge sample stride the byte
  // offset of the last sample overflows. Nothing is read: the check comes first.
  const uint32_t counts[2] = {UINT32_MAX, UINT32_MAX};
  static float dummy[1];
  const std::ptrdiff_t huge = std::numeric_limits<std::ptrdiff_t>::max() / 4;
  const DeepcutChannel chans[2] = {
      deepcut::contiguous_channel("A", DEEPCUT_TYPE_FLOAT, dummy, huge),
      deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, dummy, huge),
  };
  DeepcutImageDesc d{};
  d.window = DeepcutWindow{0, 0, 1, 0};
  d.counts = counts;
  d.channels = chans;
  d.channel_count = 2;
  DeepcutImage* out = kSentinel;
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_SIZE_OVERFLOW);
  // A per-pixel table whose pointer x stride puts the third pixel's pointer beyond isize.
  const uint32_t three[3] = {1, 1, 1};
  const void* table[1] = {dummy};
  const DeepcutChannel tabled[2] = {
      deepcut::per_pixel_channel("A", DEEPCUT_TYPE_FLOAT, table, 4, huge * 2),
      deepcut::per_pixel_channel("Z", DEEPCUT_TYPE_FLOAT, table, 4, huge * 2),
  };
  d.window = DeepcutWindow{0, 0, 2, 0};
  d.counts = three;
  d.channels = tabled;
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_SIZE_OVERFLOW);
  EXPECT_EQ(out, kSentinel);
}

TEST(BadCalls, SampleTotalsBeyondTheMemoryLimit) {
  // 2 x UINT32_MAX float samples are 32 GiB per channel, over the 8 GiB default limit: refused
  // before anything is allocated or read.
  const uint32_t counts[2] = {UINT32_MAX, UINT32_MAX};
  static float dummy[1];
  const DeepcutChannel chans[2] = {
      deepcut::contiguous_channel("A", DEEPCUT_TYPE_FLOAT, dummy),
      deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, dummy),
  };
  DeepcutImageDesc d{};
  d.window = DeepcutWindow{0, 0, 1, 0};
  d.counts = counts;
  d.channels = chans;
  d.channel_count = 2;
  DeepcutImage* out = kSentinel;
  EXPECT_FAILS(deepcut_image_new(&d, nullptr, &out), DEEPCUT_STATUS_OUT_OF_MEMORY);
  EXPECT_EQ(out, kSentinel);

  // A small image under a lowered limit.
  TinyImage tiny;
  const uint64_t previous = deepcut::set_memory_limit(8);
  const DeepcutImageDesc small = tiny.desc();
  EXPECT_FAILS(deepcut_image_new(&small, nullptr, &out), DEEPCUT_STATUS_OUT_OF_MEMORY);
  EXPECT_EQ(deepcut::set_memory_limit(previous), 8u);
  EXPECT_EQ(previous, uint64_t(DEEPCUT_DEFAULT_MEMORY_LIMIT));
  EXPECT_EQ(out, kSentinel);
}

TEST(BadCalls, ReadingChannelsThatDoNotExist) {
  TinyImage tiny;
  const deepcut::Image img = tiny.image();
  std::vector<float> buf(3);
  DeepcutChannel c = deepcut::contiguous_channel("nope", DEEPCUT_TYPE_FLOAT, buf.data());
  EXPECT_FAILS(deepcut_image_read(img.get(), &c, 1), DEEPCUT_STATUS_INVALID_ARGUMENT);
  // A float channel read as UINT.
  c = deepcut::contiguous_channel("R", DEEPCUT_TYPE_UINT, buf.data());
  EXPECT_FAILS(deepcut_image_read(img.get(), &c, 1), DEEPCUT_STATUS_INVALID_ARGUMENT);
  // Nothing is written when one of several requests is bad.
  std::vector<float> r(3, -7.0f);
  const DeepcutChannel two[2] = {deepcut::contiguous_channel("R", DEEPCUT_TYPE_FLOAT, r.data()),
                                 deepcut::contiguous_channel("nope", DEEPCUT_TYPE_FLOAT, buf.data())};
  EXPECT_FAILS(deepcut_image_read(img.get(), two, 2), DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_EQ(r, std::vector<float>(3, -7.0f));

  const deepcut::Flat f = deepcut::flatten(img);
  float px[2];
  EXPECT_FAILS(deepcut_flat_read(f.get(), "nope", px, 0, 0), DEEPCUT_STATUS_INVALID_ARGUMENT);
  const char* name = nullptr;
  EXPECT_FAILS(deepcut_flat_channel_name(f.get(), 5, &name), DEEPCUT_STATUS_INVALID_ARGUMENT);
  EXPECT_THROW((void)f.read("ZBack"), deepcut::Error);
}

}  // namespace
