// Speed against error: a reduction (cull, drop_transparent, consolidate, compress) and then
// a flatten, against the flatten of the unreduced image, both scored by the oracle of the
// unreduced inputs.
#include "../loaders.hpp"
#include "cases.hpp"
#include "synthetic.hpp"
#include "tools.hpp"

#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>

namespace bench {

namespace {

constexpr uint64_t kPixelSeed = 0x5e1ec7;

struct Reduction {
  const char* name;
  double parameter;
  std::function<deepcut::Reduced(const deepcut::Image&, const DeepcutOptions&)> apply;
  bool linear;  // the result is read with the linear model (compress)
};

std::vector<Reduction> reductions() {
  std::vector<Reduction> r;
  for (double t : {1.0, 0.999, 0.99, 0.9}) {
    r.push_back({"cull (alpha threshold)", t,
                 [t](const deepcut::Image& i, const DeepcutOptions& o) { return deepcut::cull(i, t, o); }, false});
  }
  for (double t : {1e-4, 1e-3, 1e-2}) {
    r.push_back({"drop_transparent (alpha threshold)", t,
                 [t](const deepcut::Image& i, const DeepcutOptions& o) { return deepcut::drop_transparent(i, t, o); },
                 false});
  }
  for (double t : {0.01, 0.1, 1.0, 10.0}) {
    r.push_back({"consolidate (depth tolerance; alpha tolerance 1)", t,
                 [t](const deepcut::Image& i, const DeepcutOptions& o) { return deepcut::consolidate(i, t, 1.0, o); },
                 false});
  }
  for (double t : {1e-4, 1e-3, 1e-2, 1e-1}) {
    r.push_back({"compress (tolerance)", t,
                 [t](const deepcut::Image& i, const DeepcutOptions& o) {
                   DeepcutReduction report{};
                   deepcut::Image out = deepcut::compress(i, t, o, &report);
                   return deepcut::Reduced{std::move(out), report};
                 },
                 true});
  }
  return r;
}

/// Every reduction of `image`, whose exact flatten is `want` at `pixels`.
void sweep(Results& res, const Config& config, const std::string& scene, const deepcut::Image& image,
           const std::vector<reference::Pixel>& pixels, const std::vector<reference::Rgba>& want) {
  DeepcutOptions o = deepcut::default_options();
  o.threads = config.threads;
  DeepcutOptions linear = o;
  linear.model = DEEPCUT_MODEL_LINEAR;
  const uint64_t samples = image.total_samples();

  std::optional<deepcut::Flat> flat;
  const Timing base = measure([&] {
    flat.reset();
    flat = deepcut::flatten(image, o);
  }, config.reps, config.budget_s);
  const reference::Error base_error = reference::flat_error(from_deepcut(*flat), pixels, want);
  Row b;
  b.group = "sweep";
  b.scene = scene;
  b.op = "none";
  b.tool = "deepcut";
  b.samples = b.samples_kept = samples;
  b.reduce_s = 0;
  b.time_s = b.baseline_s = base.median_s;
  b.cpu_s = base.cpu_s;
  b.reps = base.reps;
  b.max_error = base_error.max;
  b.rms_error = base_error.rms;
  res.rows.push_back(b);

  for (const Reduction& r : reductions()) {
    std::optional<deepcut::Reduced> reduced;
    const Timing rt = measure([&] {
      reduced.reset();
      reduced = r.apply(image, o);
    }, config.reps, config.budget_s);
    const Timing ft = measure([&] {
      flat.reset();
      flat = deepcut::flatten(reduced->image, r.linear ? linear : o);
    }, config.reps, config.budget_s);
    const reference::Error e = reference::flat_error(from_deepcut(*flat), pixels, want);
    Row row;
    row.group = "sweep";
    row.scene = scene;
    row.op = r.name;
    row.tool = "deepcut";
    row.parameter = r.parameter;
    row.samples = reduced->report.samples_in;
    row.samples_kept = reduced->report.samples_out;
    row.reduce_s = rt.median_s;
    row.time_s = ft.median_s;
    row.cpu_s = ft.cpu_s;
    row.reps = ft.reps;
    row.baseline_s = base.median_s;
    row.max_error = e.max;
    row.rms_error = e.rms;
    row.peak_bytes = rt.peak_bytes;
    char note[128];
    std::snprintf(note, sizeof note, "reported error %.1e%s", reduced->report.max_error,
                  r.linear ? "; flattened with the linear model" : "");
    row.note = note;
    res.rows.push_back(row);
  }
  std::cerr << "sweep " << scene << " done\n";
}

}  // namespace

void sweep_cases(Results& res, const Config& config) {
  const uint32_t width = config.quick ? 128 : 256, height = 16, n = 256;
  for (synthetic::Kind kind : {synthetic::Kind::Overlapping, synthetic::Kind::Points}) {
    const Deep d = synthetic::generate(kind, n, width, height, 0, config.threads);
    const std::vector<reference::Pixel> pixels = reference::pick_pixels(d.window, config.oracle_pixels, kPixelSeed);
    const std::vector<reference::Rgba> want = reference::expected({&d}, pixels, reference::Policy::Symmetric);
    char scene[96];
    std::snprintf(scene, sizeof scene, "%s %ux%u n=%u (one image)", synthetic::name(kind), width, height, n);
    sweep(res, config, scene, to_deepcut(d), pixels, want);
  }

  const std::string dir = config.data_dir + "/openexr-images/v2/LowResLeftView/";
  std::vector<deepcut::Image> images;
  std::vector<Deep> deep;
  for (const char* f : {"Balls.exr", "Leaves.exr", "Trunks.exr"}) {
    if (!std::filesystem::is_regular_file(dir + f)) return;
    images.push_back(loaders::load_openexr(dir + f));
    deep.push_back(from_deepcut(images.back()));
  }
  DeepcutOptions o = deepcut::default_options();
  o.threads = config.threads;
  const deepcut::Image merged = deepcut::merge({images[0], images[1], images[2]}, o);
  const std::vector<reference::Pixel> pixels =
      reference::pick_pixels(merged.window(), config.oracle_pixels, kPixelSeed);
  const std::vector<reference::Rgba> want =
      reference::expected({&deep[0], &deep[1], &deep[2]}, pixels, reference::Policy::Symmetric);
  sweep(res, config, "LowRes merged (deepcut_merge of the three)", merged, pixels, want);
}

}  // namespace bench
