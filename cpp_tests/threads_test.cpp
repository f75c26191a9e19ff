// Many threads sharing handles: every read-only call of the C ABI, made at once from several
// threads on the same images, flat images, shadow maps and compositor, gives the bytes the
// same call gives on one thread; each thread's deepcut_last_error() is its own; and the
// compositor, the one mutable handle, may be fed from several threads at once (its calls take
// a lock) with the result of feeding it from one.
#include <deepcut.h>

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace {

constexpr int kThreads = 8;
constexpr int kRounds = 3;

struct ImageFree {
  void operator()(DeepcutImage* p) const { deepcut_image_free(p); }
};
struct FlatFree {
  void operator()(DeepcutFlat* p) const { deepcut_flat_free(p); }
};
struct MapFree {
  void operator()(DeepcutShadowMap* p) const { deepcut_shadow_free(p); }
};
struct CompositorFree {
  void operator()(DeepcutCompositor* p) const { deepcut_compositor_free(p); }
};
using Image = std::unique_ptr<DeepcutImage, ImageFree>;
using Flat = std::unique_ptr<DeepcutFlat, FlatFree>;
using Map = std::unique_ptr<DeepcutShadowMap, MapFree>;
using Compositor = std::unique_ptr<DeepcutCompositor, CompositorFree>;

// Everything a thread saw, as bytes, and the first failed call (empty when none failed).
struct Digest {
  std::vector<unsigned char> bytes;
  std::string failure;

  template <typename T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void put_text(const char* s) {
    bytes.insert(bytes.end(), s, s + std::strlen(s) + 1);
  }
  // Records a failed status once; true when the call succeeded.
  bool ok(DeepcutStatus s, const char* what) {
    if (s != DEEPCUT_STATUS_OK && failure.empty()) {
      failure = std::string(what) + ": " + deepcut_status_name(s) + " (" + deepcut_last_error() + ")";
    }
    return s == DEEPCUT_STATUS_OK;
  }
};

// A two-fold barrier for the threads of one test.
class Barrier {
 public:
  explicit Barrier(int n) : n_(n) {}
  void wait() {
    std::unique_lock<std::mutex> lock(m_);
    const int gen = gen_;
    if (++count_ == n_) {
      count_ = 0;
      ++gen_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return gen != gen_; });
    }
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  int n_, count_ = 0, gen_ = 0;
};

// A deep image of w x h pixels with 0 to 3 samples each (points and volumes, alpha below 1),
// varied by `seed`.
Image make_image(int w, int h, unsigned seed) {
  std::vector<uint32_t> counts;
  std::vector<float> R, G, B, A, Z, ZB;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const unsigned n = (x * 7u + y * 3u + seed) % 4u;
      counts.push_back(n);
      for (unsigned k = 0; k < n; ++k) {
        const float v = float((x * 13 + y * 5 + k * 11 + seed) % 17) / 17.0f;
        const float z = 1.0f + float(k) * 2.0f + v;
        A.push_back(0.1f + 0.8f * v);
        R.push_back(A.back() * v);
        G.push_back(A.back() * (1.0f - v));
        B.push_back(A.back() * 0.5f);
        Z.push_back(z);
        ZB.push_back((k + seed) % 2 ? z + 0.5f + v : z);
      }
    }
  }
  auto channel = [](const char* name, const std::vector<float>& v) {
    DeepcutChannel c{};
    c.name = name;
    c.sample_type = DEEPCUT_TYPE_FLOAT;
    c.layout = DEEPCUT_LAYOUT_CONTIGUOUS;
    c.data = v.data();
    c.sample_stride = sizeof(float);
    return c;
  };
  const std::vector<DeepcutChannel> chans{channel("R", R), channel("G", G), channel("B", B),
                                          channel("A", A), channel("Z", Z), channel("ZBack", ZB)};
  DeepcutImageDesc d{};
  d.window = DeepcutWindow{-2, 1, -2 + w - 1, 1 + h - 1};
  d.counts = counts.data();
  d.channels = chans.data();
  d.channel_count = chans.size();
  d.value_policy = DEEPCUT_VALUES_REJECT;
  DeepcutImage* out = nullptr;
  const DeepcutStatus s = deepcut_image_new(&d, nullptr, &out);
  EXPECT_EQ(s, DEEPCUT_STATUS_OK) << deepcut_last_error();
  return Image(out);
}

// Window, counts, channel names and types, and every value of an image.
void digest_image(Digest& d, const DeepcutImage* img) {
  DeepcutWindow w{};
  uint64_t total = 0;
  size_t nch = 0;
  if (!d.ok(deepcut_image_window(img, &w), "image_window") ||
      !d.ok(deepcut_image_total_samples(img, &total), "image_total_samples") ||
      !d.ok(deepcut_image_channel_count(img, &nch), "image_channel_count"))
    return;
  d.put(w);
  d.put(total);
  std::vector<uint32_t> counts(size_t(w.x_max - w.x_min + 1) * size_t(w.y_max - w.y_min + 1));
  if (!d.ok(deepcut_image_sample_counts(img, counts.data(), counts.size()), "image_sample_counts"))
    return;
  d.bytes.insert(d.bytes.end(), reinterpret_cast<unsigned char*>(counts.data()),
                 reinterpret_cast<unsigned char*>(counts.data() + counts.size()));
  std::vector<std::vector<uint32_t>> data(nch, std::vector<uint32_t>(total + 1));
  std::vector<DeepcutChannel> chans(nch);
  for (size_t i = 0; i < nch; ++i) {
    const char* name = nullptr;
    uint32_t type = 0;
    if (!d.ok(deepcut_image_channel_info(img, i, &name, &type), "image_channel_info")) return;
    d.put_text(name);
    d.put(type);
    chans[i] = DeepcutChannel{};
    chans[i].name = name;
    chans[i].sample_type = type == DEEPCUT_TYPE_UINT ? DEEPCUT_TYPE_UINT : DEEPCUT_TYPE_FLOAT;
    chans[i].layout = DEEPCUT_LAYOUT_CONTIGUOUS;
    chans[i].data = data[i].data();
    chans[i].sample_stride = 4;
  }
  if (!d.ok(deepcut_image_read(img, chans.data(), nch), "image_read")) return;
  for (auto& v : data)
    d.bytes.insert(d.bytes.end(), reinterpret_cast<unsigned char*>(v.data()),
                   reinterpret_cast<unsigned char*>(v.data() + total));
}

void digest_flat(Digest& d, const DeepcutFlat* flat) {
  DeepcutWindow w{};
  size_t nch = 0;
  if (!d.ok(deepcut_flat_window(flat, &w), "flat_window") ||
      !d.ok(deepcut_flat_channel_count(flat, &nch), "flat_channel_count"))
    return;
  d.put(w);
  std::vector<float> v(size_t(w.x_max - w.x_min + 1) * size_t(w.y_max - w.y_min + 1));
  for (size_t i = 0; i < nch; ++i) {
    const char* name = nullptr;
    if (!d.ok(deepcut_flat_channel_name(flat, i, &name), "flat_channel_name")) return;
    d.put_text(name);
    if (!d.ok(deepcut_flat_read(flat, name, v.data(), 0, 0), "flat_read")) return;
    d.bytes.insert(d.bytes.end(), reinterpret_cast<unsigned char*>(v.data()),
                   reinterpret_cast<unsigned char*>(v.data() + v.size()));
  }
}

void digest_map(Digest& d, const DeepcutShadowMap* map) {
  DeepcutWindow w{};
  if (!d.ok(deepcut_shadow_window(map, &w), "shadow_window")) return;
  d.put(w);
  std::vector<int32_t> xs, ys;
  std::vector<float> zs;
  for (int32_t y = w.y_min - 1; y <= w.y_max + 1; ++y)
    for (int32_t x = w.x_min - 1; x <= w.x_max + 1; ++x)
      for (float z : {0.5f, 2.0f, 3.25f, 9.0f}) {
        xs.push_back(x);
        ys.push_back(y);
        zs.push_back(z);
        double rgb[3];
        if (!d.ok(deepcut_shadow_transmittance(map, x, y, z, rgb), "shadow_transmittance")) return;
        d.put(rgb);
        if (!d.ok(deepcut_shadow_filtered(map, x + 0.25, y + 0.75, z, rgb), "shadow_filtered"))
          return;
        d.put(rgb);
      }
  std::vector<double> many(xs.size() * 3);
  if (!d.ok(deepcut_shadow_lookup_many(map, xs.data(), ys.data(), zs.data(), xs.size(),
                                       many.data()),
            "shadow_lookup_many"))
    return;
  d.bytes.insert(d.bytes.end(), reinterpret_cast<unsigned char*>(many.data()),
                 reinterpret_cast<unsigned char*>(many.data() + many.size()));
  DeepcutImage* img = nullptr;
  if (!d.ok(deepcut_shadow_image(map, &img), "shadow_image")) return;
  digest_image(d, Image(img).get());
}

struct Shared {
  Image a, b, c;
  Flat flat;
  Map map;
  std::string file;
};

// Every read-only call on the shared handles; `tag` names this thread's own files.
Digest every_call(const Shared& s, const std::string& tag) {
  Digest d;
  DeepcutOptions o;
  deepcut_options_default(&o);
  o.threads = 1;
  const DeepcutImage* pair[2] = {s.a.get(), s.b.get()};
  const DeepcutImage* three[3] = {s.a.get(), s.b.get(), s.c.get()};
  const uint32_t parts[3] = {DEEPCUT_PART_ELEMENT, DEEPCUT_PART_HOLDOUT, DEEPCUT_PART_ELEMENT};
  DeepcutImage* img = nullptr;
  DeepcutFlat* flat = nullptr;
  DeepcutShadowMap* map = nullptr;
  DeepcutReduction red{};
  digest_image(d, s.a.get());
  digest_flat(d, s.flat.get());
  digest_map(d, s.map.get());
  if (d.ok(deepcut_flatten(s.a.get(), &o, &flat), "flatten")) digest_flat(d, Flat(flat).get());
  if (d.ok(deepcut_merge(pair, 2, &o, &img), "merge")) digest_image(d, Image(img).get());
  if (d.ok(deepcut_merge_flat(three, 3, &o, &flat), "merge_flat")) digest_flat(d, Flat(flat).get());
  if (d.ok(deepcut_cutout(s.a.get(), &pair[1], 1, &o, &flat), "cutout"))
    digest_flat(d, Flat(flat).get());
  if (d.ok(deepcut_cutout_deep(s.a.get(), &pair[1], 1, &o, &img), "cutout_deep"))
    digest_image(d, Image(img).get());
  if (d.ok(deepcut_tidy(s.b.get(), &o, &img), "tidy")) digest_image(d, Image(img).get());
  if (d.ok(deepcut_composite(three, parts, 3, &o, &flat), "composite"))
    digest_flat(d, Flat(flat).get());
  if (d.ok(deepcut_composite_deep(three, parts, 3, &o, &img), "composite_deep"))
    digest_image(d, Image(img).get());
  double bound = 0;
  if (d.ok(deepcut_composite_deep_bounded(three, parts, 3, &o, &img, &bound),
           "composite_deep_bounded")) {
    d.put(bound);
    digest_image(d, Image(img).get());
  }
  const char* names[3] = {"R", "A", "Z"};
  double values[3];
  for (int32_t x = -2; x < 3; ++x)
    if (d.ok(deepcut_composite_pixel(three, parts, 3, x, 2, &o, names, 3, values),
             "composite_pixel"))
      d.put(values);
  if (d.ok(deepcut_cull(s.a.get(), &o, 0.5, &img, &red), "cull")) {
    d.put(red);
    digest_image(d, Image(img).get());
  }
  if (d.ok(deepcut_drop_transparent(s.a.get(), &o, 0.3, &img, &red), "drop_transparent")) {
    d.put(red);
    digest_image(d, Image(img).get());
  }
  if (d.ok(deepcut_consolidate(s.a.get(), &o, 0.5, 1.0, &img, &red), "consolidate")) {
    d.put(red);
    digest_image(d, Image(img).get());
  }
  if (d.ok(deepcut_compress(s.a.get(), &o, 1e-3, &img, &red), "compress")) {
    d.put(red);
    digest_image(d, Image(img).get());
  }
  if (d.ok(deepcut_shadow_from_image(s.a.get(), &o, &map), "shadow_from_image"))
    digest_map(d, Map(map).get());
  DeepcutImage* vis = nullptr;
  if (d.ok(deepcut_shadow_image(s.map.get(), &vis), "shadow_image")) {
    Image v(vis);
    if (d.ok(deepcut_shadow_from_visibility(v.get(), &o, &map), "shadow_from_visibility"))
      digest_map(d, Map(map).get());
  }
  const DeepcutShadowMap* maps[2] = {s.map.get(), s.map.get()};
  if (d.ok(deepcut_shadow_merge(maps, 2, &o, &map), "shadow_merge")) digest_map(d, Map(map).get());
  if (d.ok(deepcut_shadow_compress(s.map.get(), 1e-3, &map, &red), "shadow_compress")) {
    d.put(red);
    digest_map(d, Map(map).get());
  }
  DeepcutReport rep{};
  if (d.ok(deepcut_read_exr(s.file.c_str(), nullptr, -1, DEEPCUT_VALUES_REJECT, &rep, &img),
           "read_exr")) {
    d.put(rep);
    digest_image(d, Image(img).get());
  }
  // Writers read the shared handle; each thread writes its own file and reads it back.
  const std::string deep_path = s.file + "." + tag + ".exr";
  const std::string flat_path = s.file + "." + tag + ".flat.exr";
  if (d.ok(deepcut_write_exr(s.a.get(), deep_path.c_str(), DEEPCUT_COMPRESSION_ZIPS, 1),
           "write_exr") &&
      d.ok(deepcut_read_exr(deep_path.c_str(), nullptr, -1, DEEPCUT_VALUES_REJECT, nullptr, &img),
           "read_exr (written)"))
    digest_image(d, Image(img).get());
  d.ok(deepcut_write_flat_exr(s.flat.get(), flat_path.c_str(), 1), "write_flat_exr");
  std::FILE* f = std::fopen(flat_path.c_str(), "rb");
  if (f) {
    for (int ch; (ch = std::fgetc(f)) != EOF;) d.bytes.push_back(static_cast<unsigned char>(ch));
    std::fclose(f);
  }
  std::remove(deep_path.c_str());
  std::remove(flat_path.c_str());
  return d;
}

Shared make_shared_handles(const std::string& name) {
  Shared s;
  s.a = make_image(11, 7, 0);
  s.b = make_image(9, 8, 5);
  s.c = make_image(6, 5, 2);
  DeepcutFlat* flat = nullptr;
  EXPECT_EQ(deepcut_flatten(s.b.get(), nullptr, &flat), DEEPCUT_STATUS_OK) << deepcut_last_error();
  s.flat.reset(flat);
  DeepcutShadowMap* map = nullptr;
  EXPECT_EQ(deepcut_shadow_from_image(s.b.get(), nullptr, &map), DEEPCUT_STATUS_OK)
      << deepcut_last_error();
  s.map.reset(map);
  s.file = (::testing::TempDir() + "deepcut-threads-" + name + "-" + std::to_string(::getpid()));
  EXPECT_EQ(deepcut_write_exr(s.c.get(), s.file.c_str(), DEEPCUT_COMPRESSION_RLE, 1),
            DEEPCUT_STATUS_OK)
      << deepcut_last_error();
  return s;
}

TEST(Threads, EveryReadOnlyCallGivesTheSingleThreadedResult) {
  const Shared s = make_shared_handles("calls");
  const Digest want = every_call(s, "main");
  ASSERT_EQ(want.failure, "");
  ASSERT_GT(want.bytes.size(), 10000u);
  std::vector<Digest> got(kThreads * kRounds);
  Barrier start(kThreads);
  std::vector<std::thread> pool;
  for (int t = 0; t < kThreads; ++t)
    pool.emplace_back([&, t] {
      start.wait();
      for (int r = 0; r < kRounds; ++r)
        got[t * kRounds + r] = every_call(s, std::to_string(t) + "-" + std::to_string(r));
    });
  for (auto& th : pool) th.join();
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].failure, "") << "thread " << i / kRounds;
    EXPECT_TRUE(got[i].bytes == want.bytes) << "thread " << i / kRounds << " round "
                                            << i % kRounds << ": " << got[i].bytes.size()
                                            << " bytes against " << want.bytes.size();
  }
  std::remove(s.file.c_str());
}

TEST(Threads, EachThreadHasItsOwnLastError) {
  std::vector<std::string> bad(kThreads);
  std::atomic<int> wrong{0};
  Barrier step(kThreads);
  std::vector<std::thread> pool;
  for (int t = 0; t < kThreads; ++t)
    pool.emplace_back([&, t] {
      const std::string path = "/nonexistent-deepcut-folder/thread-" + std::to_string(t) + ".exr";
      for (int r = 0; r < 20; ++r) {
        DeepcutImage* img = nullptr;
        const DeepcutStatus s =
            deepcut_read_exr(path.c_str(), nullptr, -1, DEEPCUT_VALUES_REJECT, nullptr, &img);
        step.wait();  // every thread has failed in its own way
        const std::string msg = deepcut_last_error();
        if (s == DEEPCUT_STATUS_OK || msg.find(path) == std::string::npos) {
          ++wrong;
          bad[t] = msg;
        }
        step.wait();
        // A success on this thread clears its message, whatever the others do.
        DeepcutOptions o;
        if (deepcut_options_default(&o) != DEEPCUT_STATUS_OK || *deepcut_last_error() != '\0')
          ++wrong;
        step.wait();
      }
    });
  for (auto& th : pool) th.join();
  EXPECT_EQ(wrong.load(), 0);
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(bad[t], "") << "thread " << t;
}

// A fragment of subpixel (sx, sy) of pixel (x, y): the k-th from the front, distinct depths.
struct Fragment {
  uint32_t x, y, sx, sy;
  float z, colour[3], alpha[3];
  uint32_t alphas, cutout;
};

std::vector<Fragment> fragments(uint32_t w, uint32_t h, uint32_t sub) {
  std::vector<Fragment> v;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x)
      for (uint32_t sy = 0; sy < sub; ++sy)
        for (uint32_t sx = 0; sx < sub; ++sx)
          for (uint32_t k = 0; k < 5; ++k) {
            const float v0 = float((x * 7 + y * 3 + sx + sy * 5 + k * 11) % 13) / 13.0f;
            Fragment f{x, y, sx, sy, 1.0f + float(k) + v0 * 0.5f, {}, {}, 1, 0};
            f.alpha[0] = 0.2f + 0.6f * v0;
            f.alpha[1] = 0.5f * v0;
            f.alpha[2] = 0.9f - 0.5f * v0;
            f.alphas = (k % 3 == 1) ? 3 : 1;
            f.cutout = (k == 2 && x % 2 == 0) ? 1 : 0;
            for (int c = 0; c < 3; ++c) f.colour[c] = f.alpha[0] * float(c + 1) * v0 / 3.0f;
            v.push_back(f);
          }
  return v;
}

DeepcutStatus add(DeepcutCompositor* c, const Fragment& f) {
  return deepcut_compositor_add(c, f.x, f.y, f.sx, f.sy, f.z, f.colour, 3, f.alpha, f.alphas,
                                f.cutout);
}

Compositor make_compositor(uint32_t w, uint32_t h, uint32_t sub, bool unsorted) {
  const char* colours[3] = {"R", "G", "B"};
  DeepcutCompositor* c = nullptr;
  EXPECT_EQ(deepcut_compositor_new(w, h, sub, colours, 3, unsorted, 1, &c), DEEPCUT_STATUS_OK)
      << deepcut_last_error();
  return Compositor(c);
}

// The flat result, the tidied deep elements and holdouts, and the shadow map of a compositor.
Digest digest_compositor(DeepcutCompositor* c, bool finish) {
  Digest d;
  DeepcutFlat* flat = nullptr;
  if (finish && d.ok(deepcut_compositor_finish(c, &flat), "compositor_finish"))
    digest_flat(d, Flat(flat).get());
  DeepcutImage *e = nullptr, *h = nullptr, *t = nullptr;
  if (d.ok(deepcut_compositor_finish_deep(c, &e, &h), "compositor_finish_deep")) {
    Image elements(e), holdouts(h);
    // Fragments are recorded in the order they arrive: compare them tidied (sorted).
    if (d.ok(deepcut_tidy(elements.get(), nullptr, &t), "tidy elements"))
      digest_image(d, Image(t).get());
    if (d.ok(deepcut_tidy(holdouts.get(), nullptr, &t), "tidy holdouts"))
      digest_image(d, Image(t).get());
  }
  DeepcutShadowMap* map = nullptr;
  if (d.ok(deepcut_shadow_from_compositor(c, nullptr, &map), "shadow_from_compositor"))
    digest_map(d, Map(map).get());
  return d;
}

// Threads feed one compositor at once: front to back, each thread owning whole rows (so each
// subpixel's fragments keep their order); unsorted, the threads' fragments interleave within
// every subpixel. Both give the compositor fed from one thread.
TEST(Threads, OneCompositorFedFromManyThreads) {
  const uint32_t w = 12, h = 8, sub = 2;
  const std::vector<Fragment> all = fragments(w, h, sub);
  for (bool unsorted : {false, true}) {
    SCOPED_TRACE(unsorted ? "unsorted" : "front to back");
    Compositor one = make_compositor(w, h, sub, unsorted);
    for (const Fragment& f : all) ASSERT_EQ(add(one.get(), f), DEEPCUT_STATUS_OK);
    const Digest want = digest_compositor(one.get(), true);
    ASSERT_EQ(want.failure, "");

    Compositor shared = make_compositor(w, h, sub, unsorted);
    std::atomic<int> failed{0};
    Barrier start(kThreads);
    std::vector<std::thread> pool;
    for (int t = 0; t < kThreads; ++t)
      pool.emplace_back([&, t] {
        start.wait();
        for (size_t i = 0; i < all.size(); ++i) {
          const bool mine = unsorted ? i % kThreads == size_t(t) : all[i].y % kThreads == uint32_t(t);
          if (mine && add(shared.get(), all[i]) != DEEPCUT_STATUS_OK) ++failed;
        }
      });
    for (auto& th : pool) th.join();
    ASSERT_EQ(failed.load(), 0);
    // Read-only calls on the compositor from every thread at once, then the finish.
    std::vector<Digest> reads(kThreads);
    pool.clear();
    for (int t = 0; t < kThreads; ++t)
      pool.emplace_back([&, t] { reads[t] = digest_compositor(shared.get(), false); });
    for (auto& th : pool) th.join();
    const Digest got = digest_compositor(shared.get(), true);
    EXPECT_EQ(got.failure, "");
    EXPECT_TRUE(got.bytes == want.bytes);
    const Digest want_reads = digest_compositor(one.get(), false);
    for (int t = 0; t < kThreads; ++t) {
      EXPECT_EQ(reads[t].failure, "");
      EXPECT_TRUE(reads[t].bytes == want_reads.bytes) << "thread " << t;
    }
  }
}

}  // namespace
