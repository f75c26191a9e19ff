// The toolkit's operations on the real files, each timed and reported with the error of the
// identity that defines it: slices of a partition merge back to the image, a recolour
// flattens to its flat image, a resize commutes with flatten, the mattes of a partition of
// ids add up to the flatten. OpenImageIO's deep resample would stand beside resize, but it
// aborts on the real file (see its row).
#include "cases.hpp"
#include "image_set.hpp"
#include "../loaders.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>

namespace bench {

namespace {

const char* const kRgba[4] = {"R", "G", "B", "A"};

/// The largest |a - b| over R, G, B, A, pixels matched by their offset from each window's
/// origin (the two windows have the same size).
double max_difference(const Flat4& a, const Flat4& b) {
  double worst = 0;
  const int w = deepcut::width(a.window), h = deepcut::height(a.window);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int k = 0; k < 4; ++k) {
        const double d = double(a.at(k, a.window.x_min + x, a.window.y_min + y)) -
                         double(b.at(k, b.window.x_min + x, b.window.y_min + y));
        worst = std::max(worst, std::fabs(d));
      }
    }
  }
  return worst;
}

/// `a` + `b` against `c`, pixel by pixel over `c`'s window: the ADD identity's error.
double sum_difference(const Flat4& a, const Flat4& b, const Flat4& c) {
  double worst = 0;
  for (int y = c.window.y_min; y <= c.window.y_max; ++y) {
    for (int x = c.window.x_min; x <= c.window.x_max; ++x) {
      for (int k = 0; k < 4; ++k) {
        const double d = double(a.at(k, x, y)) + double(b.at(k, x, y)) - double(c.at(k, x, y));
        worst = std::max(worst, std::fabs(d));
      }
    }
  }
  return worst;
}

/// A flat image as a deep one of one point per pixel (none where it is all 0): its deep
/// resize is the flat image's resize by the same weights.
deepcut::Image as_points(const deepcut::Flat& flat) {
  const DeepcutWindow w = flat.window();
  const std::size_t n = deepcut::pixel_count(w);
  std::vector<std::vector<float>> in(4);
  for (int k = 0; k < 4; ++k) in[k] = flat.read(kRgba[k]);
  std::vector<uint32_t> counts(n, 0);
  std::vector<std::vector<float>> cols(5);  // Z, R, G, B, A
  for (std::size_t p = 0; p < n; ++p) {
    if (in[0][p] == 0 && in[1][p] == 0 && in[2][p] == 0 && in[3][p] == 0) continue;
    counts[p] = 1;
    cols[0].push_back(1.0f);
    for (int k = 0; k < 4; ++k) cols[k + 1].push_back(in[k][p]);
  }
  static const float none = 0;
  const char* names[5] = {"Z", "R", "G", "B", "A"};
  std::vector<DeepcutChannel> channels;
  for (int c = 0; c < 5; ++c) {
    const void* data = cols[c].empty() ? static_cast<const void*>(&none) : cols[c].data();
    channels.push_back(deepcut::contiguous_channel(names[c], DEEPCUT_TYPE_FLOAT, data));
  }
  DeepcutImageDesc d{};
  d.window = w;
  d.counts = counts.data();
  d.channels = channels.data();
  d.channel_count = channels.size();
  d.value_policy = DEEPCUT_VALUES_REJECT;
  return deepcut::Image::create(d);
}

/// A row of the toolkit group for `op` by `tool` on `scene`.
Row toolkit_row(const std::string& scene, const std::string& kind, const std::string& op,
                const std::string& tool, const DeepcutWindow& window, uint64_t samples) {
  Row r;
  r.group = "toolkit";
  r.scene = scene;
  r.kind = kind;
  r.op = op;
  r.tool = tool;
  r.width = uint32_t(deepcut::width(window));
  r.height = uint32_t(deepcut::height(window));
  r.pixels = deepcut::pixel_count(window);
  r.samples = samples;
  return r;
}

void timed(Row& r, const Timing& t, double error, const std::string& note) {
  r.time_s = t.median_s;
  r.cpu_s = t.cpu_s;
  r.reps = t.reps;
  r.peak_bytes = t.peak_bytes;
  r.max_error = error;
  r.note = note;
}

void balls_rows(Results& res, const Config& config, const std::string& path) {
  const deepcut::Image balls = loaders::load_openexr(path);
  DeepcutOptions o = deepcut::default_options();
  o.threads = config.threads;
  const uint64_t samples = balls.total_samples();
  const DeepcutWindow w = balls.window();
  const std::string scene = "LowRes (Balls)";
  const deepcut::Flat flat = deepcut::flatten(balls, o);
  const Flat4 whole = from_deepcut(flat);

  // Slices at the median depth: the two halves merged back flatten to the image.
  std::vector<float> z = balls.read_float("Z");
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  const float mid = z.empty() ? 0.0f : z[z.size() / 2];
  const float inf = std::numeric_limits<float>::infinity();
  {
    std::optional<deepcut::Image> front, back;
    const Timing t = measure([&] {
      front.reset();
      back.reset();
      front = deepcut::slice(balls, -inf, mid, o);
      back = deepcut::slice(balls, mid, inf, o);
    }, config.reps, config.budget_s);
    const double e = max_difference(from_deepcut(deepcut::flatten(deepcut::merge({*front, *back}, o), o)), whole);
    Row r = toolkit_row(scene, "Balls", "slice at the median depth (both halves)", "deepcut", w, samples);
    timed(r, t, e, "error: flatten(merge(front, back)) against flatten(Balls), over R, G, B, A");
    res.rows.push_back(r);
  }
  // Recolour by its own flatten: the result flattens back to it.
  {
    std::optional<deepcut::Image> out;
    const Timing t = measure([&] {
      out.reset();
      out = deepcut::recolour(balls, flat, false, o);
    }, config.reps, config.budget_s);
    const double e = max_difference(from_deepcut(deepcut::flatten(*out, o)), whole);
    Row r = toolkit_row(scene, "Balls", "recolour from a flat image", "deepcut", w, samples);
    timed(r, t, e, "error: flatten(recolour(Balls, F)) against F = flatten(Balls)");
    res.rows.push_back(r);
  }
  // Half-size resize (box), against the same filter on the flatten; OpenImageIO's deep
  // resample (nearest: the only deep mode it has) beside it.
  const uint32_t rw = uint32_t(std::max<std::size_t>(1, deepcut::width(w) / 2));
  const uint32_t rh = uint32_t(std::max<std::size_t>(1, deepcut::height(w) / 2));
  const Flat4 truth = from_deepcut(deepcut::flatten(deepcut::resize(as_points(flat), rw, rh, DEEPCUT_FILTER_BOX, o), o));
  {
    std::optional<deepcut::Image> out;
    const Timing dt = measure([&] {
      out.reset();
      out = deepcut::resize(balls, rw, rh, DEEPCUT_FILTER_BOX, o);
    }, config.reps, config.budget_s);
    const double e = max_difference(from_deepcut(deepcut::flatten(*out, o)), truth);
    Row r = toolkit_row(scene, "Balls", "resize to half size (box)", "deepcut", w, samples);
    timed(r, dt, e, "error: flatten(resize(Balls)) against the box resize of flatten(Balls)");
    res.rows.push_back(r);
  }
  if (config.peers) {
    // Not called: in OpenImageIO 2.4 ImageBufAlgo::resample of this deep image stops the
    // process (an assertion, "pos_xincr: m_exists && m_valid", imagebuf.h:1374), whether the
    // destination is made by resample or given; its docs offer nearest only for deep images.
    Row r = toolkit_row(scene, "Balls", "resize to half size (box)", "OpenImageIO", w, samples);
    r.run = false;
    r.note = "not run: ImageBufAlgo::resample(interpolate = false) on deep Balls.exr aborts in OpenImageIO "
             "2.4 (assertion pos_xincr: m_exists && m_valid, imagebuf.h:1374)";
    res.rows.push_back(r);
  }
  {
    std::optional<deepcut::Flat> counts;
    const Timing t = measure([&] {
      counts.reset();
      counts = deepcut::sample_counts(balls);
    }, config.reps, config.budget_s);
    Row r = toolkit_row(scene, "Balls", "sample-count map", "deepcut", w, samples);
    timed(r, t, 0, "exact (integer counts)");
    res.rows.push_back(r);
  }
}

void objectid_rows(Results& res, const Config& config, const std::string& path) {
  const deepcut::Image img = loaders::load_openexr(path);
  DeepcutOptions o = deepcut::default_options();
  o.threads = config.threads;
  std::vector<uint32_t> ids = img.read_uint("id");
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (ids.size() < 2) return;
  const uint32_t split = ids[ids.size() / 2];
  const deepcut::IdRanges low{{0u, split - 1}}, high{{split, std::numeric_limits<uint32_t>::max()}};
  std::optional<deepcut::Flat> a, b;
  const Timing t = measure([&] {
    a.reset();
    b.reset();
    a = deepcut::select(img, "id", low, {}, o);
    b = deepcut::select(img, "id", high, {}, o);
  }, config.reps, config.budget_s);
  const double e = sum_difference(from_deepcut(*a), from_deepcut(*b), from_deepcut(deepcut::flatten(img, o)));
  Row r = toolkit_row("objectid.deep.exr", "id", "select: mattes of two halves of the ids", "deepcut",
                      img.window(), img.total_samples());
  timed(r, t, e, "error: matte(ids below " + std::to_string(split) + ") + matte(the rest) against the flatten");
  res.rows.push_back(r);
}

}  // namespace

void toolkit_cases(Results& res, const Config& config) {
  const std::string balls = config.data_dir + "/openexr-images/v2/LowResLeftView/Balls.exr";
  const std::string objectid = config.data_dir + "/openexr-test-images/objectid.deep.exr";
  for (const std::string& p : {balls, objectid}) {
    if (!std::filesystem::is_regular_file(p)) {
      Row r;
      r.group = "toolkit";
      r.scene = p;
      r.op = "all";
      r.tool = "all";
      r.run = false;
      r.note = "not run: " + p + " is missing (set DEEPCUT_DATA)";
      res.rows.push_back(r);
      return;
    }
  }
  balls_rows(res, config, balls);
  objectid_rows(res, config, objectid);
  std::cerr << "toolkit done\n";
}

}  // namespace bench
