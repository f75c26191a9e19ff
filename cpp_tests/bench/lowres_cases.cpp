#include "cases.hpp"
#include "image_set.hpp"

#include <OpenImageIO/imagebufalgo.h>

#include <iostream>
#include <optional>

namespace bench {

namespace {

constexpr uint64_t kPixelSeed = 0x10e5;

}  // namespace

void lowres_cases(Results& res, const Config& config) {
  ImageSet s;
  s.group = "LowRes";
  s.scene = "LowRes";
  if (!load_lowres(s, config, res)) return;
  s.pixels = reference::pick_pixels(s.window, config.oracle_pixels, kPixelSeed);
  const int nt = int(config.threads);

  flatten_rows(res, config, s, 0);
  merge_flatten_rows(res, config, s, true);
  {
    const Timing t = measure([&] {
      for (const std::string& b : s.raw) peer::exr_read_only(b, nt);
    }, config.reps, config.budget_s);
    Row r = set_row(s, "read only", "OpenEXR");
    r.time_s = t.median_s;
    r.cpu_s = t.cpu_s;
    r.reps = t.reps;
    r.peak_bytes = t.peak_bytes;
    r.note = "DeepScanLineInputFile::readPixels of the three uncompressed in-memory files: the part of the "
             "OpenEXR composite time that is not compositing";
    res.rows.push_back(r);
  }
  std::cerr << "LowRes flatten and merge+flatten done\n";

  // Cutouts: each file held out by the other two.
  DeepcutOptions sym = deepcut::default_options();
  sym.threads = config.threads;
  const double flat_bytes = double(deepcut::pixel_count(s.window)) * 16;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t j = (i + 1) % 3, k = (i + 2) % 3;
    const std::vector<reference::Rgba> want =
        reference::expected(s.view(), s.pixels, reference::Policy::Symmetric, int(i));
    const std::string op = "cutout of " + s.names[i];
    std::optional<deepcut::Flat> flat;
    const Timing t = measure([&] {
      flat.reset();
      flat = deepcut::cutout(s.images[i], {s.images[j], s.images[k]}, sym);
    }, config.reps, config.budget_s);
    Row r = set_row(s, op, "deepcut (symmetric)");
    fill(r, t, reference::flat_error(from_deepcut(*flat), s.pixels, want), flat_bytes);
    res.rows.push_back(r);
    if (!config.peers) continue;

    OIIO::ImageBuf oflat;
    const Timing ot = measure([&] {
      oflat.clear();
      OIIO::ImageBuf holdouts =
          peer::checked(OIIO::ImageBufAlgo::deep_merge(s.oiio[j], s.oiio[k], true, {}, nt), "deep_merge");
      OIIO::ImageBuf held = peer::checked(OIIO::ImageBufAlgo::deep_holdout(s.oiio[i], holdouts, {}, nt), "deep_holdout");
      oflat = peer::checked(OIIO::ImageBufAlgo::flatten(held, {}, nt), "flatten");
    }, config.reps, config.budget_s);
    Row o = set_row(s, op, "OpenImageIO");
    fill(o, ot, reference::flat_error(peer::oiio_flat(oflat), s.pixels, want), flat_bytes);
    o.speedup = ot.median_s / t.median_s;
    o.note = "deep_merge of the holdouts, deep_holdout, flatten; deep_holdout keeps the samples in front of the "
             "holdout's first opaque sample, it does not attenuate by partial holdouts";
    res.rows.push_back(o);
  }
  std::cerr << "LowRes cutouts done\n";
}

}  // namespace bench
