// Speed against error: a reduction (cull, drop_transparent, consolidate, compress) and then
// a flatten, against deepcut's exact flatten of the unreduced image and the peers' flatten
// (and, for the LowRes files, merge+flatten) of the same input, all scored by the oracle of
// the unreduced inputs.
#include "cases.hpp"
#include "image_set.hpp"
#include "synthetic.hpp"
#include "tools.hpp"

#include <cstdio>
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

Row sweep_row(const std::string& scene, const std::string& op, const std::string& tool, uint64_t samples,
              double exact_s) {
  Row r;
  r.group = "sweep";
  r.scene = scene;
  r.op = op;
  r.tool = tool;
  r.samples = samples;
  r.baseline_s = exact_s;
  return r;
}

/// OpenImageIO's and OpenEXR's flatten of `d`, scored against `want` at `pixels`.
void peer_flattens(Results& res, const Config& config, const std::string& scene, const Deep& d,
                   const std::vector<reference::Pixel>& pixels, const std::vector<reference::Rgba>& want,
                   double exact_s) {
  if (!config.peers) return;
  Inputs in;
  in.deep = {&d};
  in.pixels = pixels;
  in.expect(Op::Flatten, want);
  for (Tool tool : {Tool::Oiio, Tool::OpenExr}) {
    const Outcome o = run(tool, Op::Flatten, in, config, config.reps, true);
    Row r = sweep_row(scene, "flatten", name(tool), d.samples(), exact_s);
    r.time_s = o.timing.median_s;
    r.cpu_s = o.timing.cpu_s;
    r.reps = o.timing.reps;
    r.max_error = o.error.max;
    r.rms_error = o.error.rms;
    r.peak_bytes = o.timing.peak_bytes;
    r.speedup = r.time_s / exact_s;
    r.note = "the unreduced input";
    res.rows.push_back(r);
  }
}

/// deepcut's exact flatten of `image` (whose samples are `d`), every reduction of it then a
/// flatten, and the peers' flatten of it; `want` is the oracle at `pixels`. Returns the exact
/// flatten's time.
double sweep(Results& res, const Config& config, const std::string& scene, const deepcut::Image& image,
             const Deep& d, const std::vector<reference::Pixel>& pixels, const std::vector<reference::Rgba>& want) {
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
  Row b = sweep_row(scene, "flatten", "deepcut", samples, base.median_s);
  b.samples_kept = samples;
  b.time_s = base.median_s;
  b.cpu_s = base.cpu_s;
  b.reps = base.reps;
  b.max_error = base_error.max;
  b.rms_error = base_error.rms;
  b.peak_bytes = base.peak_bytes;
  b.note = "exact, the unreduced input";
  res.rows.push_back(b);

  // The reduction, the flatten of its result and the exact flatten take turns, so that the
  // cost and the saving of a reduction are measured against a flatten timed beside them.
  for (const Reduction& r : reductions()) {
    std::optional<deepcut::Reduced> reduced;
    std::optional<deepcut::Flat> exact;
    const std::vector<Timing> t = measure_alternating(
        {[&] {
           reduced.reset();
           reduced = r.apply(image, o);
         },
         [&] {
           flat.reset();
           flat = deepcut::flatten(reduced->image, r.linear ? linear : o);
         },
         [&] {
           exact.reset();
           exact = deepcut::flatten(image, o);
         }},
        config.reps, config.budget_s);
    const reference::Error e = reference::flat_error(from_deepcut(*flat), pixels, want);
    Row row = sweep_row(scene, r.name, "deepcut", reduced->report.samples_in, t[2].median_s);
    row.parameter = r.parameter;
    row.samples_kept = reduced->report.samples_out;
    row.reduce_s = t[0].median_s;
    row.time_s = t[1].median_s;
    row.cpu_s = t[1].cpu_s;
    row.reps = t[1].reps;
    row.max_error = e.max;
    row.rms_error = e.rms;
    row.peak_bytes = t[0].peak_bytes;
    char note[128];
    std::snprintf(note, sizeof note, "reported error %.1e%s", reduced->report.max_error,
                  r.linear ? "; flattened with the linear model" : "");
    row.note = note;
    res.rows.push_back(row);
  }
  peer_flattens(res, config, scene, d, pixels, want, base.median_s);
  std::cerr << "sweep " << scene << " done\n";
  return base.median_s;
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
    sweep(res, config, scene, to_deepcut(d), d, pixels, want);
  }

  // The LowRes files merged by deepcut, reduced and flattened; beside them every tool's
  // merge+flatten of the files themselves.
  ImageSet s;
  s.group = "sweep";
  s.scene = "LowRes merged (deepcut_merge of the three)";
  if (!load_lowres(s, config, res)) return;
  DeepcutOptions o = deepcut::default_options();
  o.threads = config.threads;
  const deepcut::Image merged = deepcut::merge({s.images[0], s.images[1], s.images[2]}, o);
  s.pixels = reference::pick_pixels(merged.window(), config.oracle_pixels, kPixelSeed);
  const std::vector<reference::Rgba> want = reference::expected(s.view(), s.pixels, reference::Policy::Symmetric);
  const double exact_s = sweep(res, config, s.scene, merged, from_deepcut(merged), s.pixels, want);
  const std::size_t first = res.rows.size();
  merge_flatten_rows(res, config, s, false);
  for (std::size_t i = first; i < res.rows.size(); ++i) {
    res.rows[i].scene = s.scene;
    res.rows[i].baseline_s = exact_s;
  }
}

}  // namespace bench
