#include "cases.hpp"
#include "synthetic.hpp"
#include "tools.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>

namespace bench {

namespace {

constexpr uint64_t kPixelSeed = 0x5eed;

/// A case's inputs, and crops of their first pixels (crop()) made on demand, keyed by the
/// number of pixels they keep.
struct Scene {
  std::vector<Deep> full;
  Inputs all;
  std::map<std::size_t, std::unique_ptr<Inputs>> crops;
  std::size_t oracle_pixels;

  std::size_t pixels() const { return full[0].pixels(); }
  /// The crop of about `pixels` pixels; returns it and sets `pixels` to what it keeps.
  Inputs& first(std::size_t& pixels) {
    pixels = deepcut::pixel_count(crop_window(full[0].window, pixels));
    if (pixels >= this->pixels()) return all;
    std::unique_ptr<Inputs>& c = crops[pixels];
    if (!c) {
      c = std::make_unique<Inputs>();
      for (const Deep& d : full) c->owned.push_back(crop(d, pixels));
      for (const Deep& d : c->owned) c->deep.push_back(&d);
      c->pixels = reference::pick_pixels(c->owned[0].window, oracle_pixels, kPixelSeed);
    }
    return *c;
  }
};

/// Pixels a slow tool is timed on: all of them when a warm-up and the repetitions fit the
/// budget, else as many as fit (at least 1), estimated from probe runs on 1, 16, 256, ...
/// pixels (each probe stops growing once one takes 50 ms).
std::size_t plan_pixels(Tool tool, Op op, Scene& scene, const Config& config) {
  const std::size_t all = scene.pixels();
  std::size_t pixels = 1;
  double seconds = 0;
  for (;;) {
    seconds = run(tool, op, scene.first(pixels), config, 0, false).timing.first_s;
    if (seconds > 0.05 || pixels >= all) break;
    pixels = std::min(all, pixels * 16);
  }
  const double fit = config.budget_s / double(config.reps + 1) / (seconds / double(pixels));
  return fit >= double(all) ? all : std::max<std::size_t>(1, std::size_t(fit));
}

Row base_row(const Scene& scene, synthetic::Kind kind, uint32_t n, Op op, Tool tool) {
  Row r;
  r.group = "synthetic";
  r.kind = synthetic::name(kind);
  r.spp = n;
  r.width = uint32_t(scene.full[0].width());
  r.height = uint32_t(scene.full[0].height());
  char label[96];
  std::snprintf(label, sizeof label, "%s %ux%u n=%u", r.kind.c_str(), r.width, r.height, n);
  r.scene = label;
  r.op = name(op);
  r.tool = name(tool);
  return r;
}

void fill(Row& r, const Outcome& o, const Inputs& in, Op op, std::size_t pixels) {
  r.pixels = pixels;
  r.samples = in.samples(op);
  r.time_s = o.timing.median_s;
  r.cpu_s = o.timing.cpu_s;
  r.reps = o.timing.reps;
  r.max_error = o.error.max;
  r.rms_error = o.error.rms;
  r.peak_bytes = o.timing.peak_bytes;
  r.in_bytes = in.bytes(op);
  r.out_bytes = o.out_bytes;
}

void one_case(Results& res, const Config& config, synthetic::Kind kind, uint32_t n, uint32_t width,
              uint32_t height) {
  const Op ops[3] = {Op::Merge, Op::MergeFlat, Op::Flatten};
  const uint64_t total = 2ull * n * width * height;
  if (total > config.max_samples) {
    const double gb = double(total) * (kind == synthetic::Kind::Points ? 20 : 24) / 1e9;
    Scene empty;
    empty.full.resize(1);
    empty.full[0].window = DeepcutWindow{0, 0, int32_t(width) - 1, int32_t(height) - 1};
    for (Op op : ops) {
      Row r = base_row(empty, kind, n, op, Tool::Deepcut);
      r.tool = "all";
      r.run = false;
      char note[96];
      std::snprintf(note, sizeof note, "not run (%.1f GB of input samples; cap %.0f M samples)", gb,
                    double(config.max_samples) / 1e6);
      r.note = note;
      res.rows.push_back(r);
    }
    return;
  }
  Scene scene;
  scene.oracle_pixels = config.oracle_pixels;
  scene.full.push_back(synthetic::generate(kind, n, width, height, 0, config.threads));
  scene.full.push_back(synthetic::generate(kind, n, width, height, 1, config.threads));
  for (const Deep& d : scene.full) scene.all.deep.push_back(&d);
  scene.all.pixels = reference::pick_pixels(scene.full[0].window, config.oracle_pixels, kPixelSeed);

  for (Op op : ops) {
    const Outcome dc = run(Tool::Deepcut, op, scene.all, config, config.reps, true);
    Row d = base_row(scene, kind, n, op, Tool::Deepcut);
    fill(d, dc, scene.all, op, scene.pixels());
    d.bandwidth_fraction = (d.in_bytes + d.out_bytes) / d.time_s / res.bandwidth.triad_bytes_per_s;
    res.rows.push_back(d);
    std::cerr << d.scene << " " << d.op << " deepcut " << d.time_s * 1e3 << " ms\n";
    std::map<std::size_t, double> deepcut_on;  // deepcut's time on a crop
    deepcut_on[scene.pixels()] = dc.timing.median_s;
    for (Tool peer : {Tool::Oiio, Tool::OpenExr}) {
      if (!has(peer, op) || !config.peers) continue;
      std::size_t pixels = plan_pixels(peer, op, scene, config);
      Inputs& in = scene.first(pixels);
      const Outcome po = run(peer, op, in, config, config.reps, true);
      if (!deepcut_on.count(pixels)) {
        deepcut_on[pixels] = run(Tool::Deepcut, op, in, config, config.reps, false).timing.median_s;
      }
      Row p = base_row(scene, kind, n, op, peer);
      fill(p, po, in, op, pixels);
      p.speedup = p.time_s / deepcut_on[pixels];
      if (pixels < scene.pixels()) {
        const DeepcutWindow w = in.deep[0]->window;
        char note[160];
        std::snprintf(note, sizeof note, "crop %zux%zu (full case over budget); deepcut %.3f ms on the same crop",
                      deepcut::width(w), deepcut::height(w), deepcut_on[pixels] * 1e3);
        p.note = note;
      }
      res.rows.push_back(p);
      std::cerr << p.scene << " " << p.op << " " << p.tool << " " << p.time_s * 1e3 << " ms, pixels " << pixels
                << "\n";
    }
  }
}

}  // namespace

void synthetic_cases(Results& res, const Config& config) {
  const std::vector<std::pair<uint32_t, uint32_t>> sizes =
      config.quick ? std::vector<std::pair<uint32_t, uint32_t>>{{128, 128}, {480, 270}}
                   : std::vector<std::pair<uint32_t, uint32_t>>{{512, 512}, {1920, 1080}};
  const std::vector<uint32_t> ns = config.quick ? std::vector<uint32_t>{1, 4, 16, 64}
                                                : std::vector<uint32_t>{1, 4, 16, 64, 256, 1024};
  for (const auto& [w, h] : sizes) {
    for (synthetic::Kind kind :
         {synthetic::Kind::Points, synthetic::Kind::Interleaved, synthetic::Kind::Overlapping}) {
      for (uint32_t n : ns) one_case(res, config, kind, n, w, h);
    }
  }
}

}  // namespace bench
