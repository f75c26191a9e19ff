#include "../loaders.hpp"
#include "cases.hpp"
#include "peer_calls.hpp"
#include "tools.hpp"

#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

namespace bench {

namespace {

constexpr uint64_t kPixelSeed = 0x10e5;
const char* const kFiles[3] = {"Balls.exr", "Leaves.exr", "Trunks.exr"};

struct LowRes {
  std::vector<deepcut::Image> images;
  std::vector<Deep> deep;
  std::vector<const Deep*> view;
  std::vector<OIIO::ImageBuf> oiio;
  std::vector<std::string> zips, raw;  // the files' bytes; uncompressed re-encodings
  std::vector<reference::Pixel> pixels;
  double bytes = 0;
  uint64_t samples = 0;
};

OIIO::ImageBuf checked(OIIO::ImageBuf buf, const char* what) {
  if (buf.has_error()) throw std::runtime_error(std::string("OpenImageIO ") + what + ": " + buf.geterror());
  return buf;
}

Row row(const std::string& op, const std::string& tool, const LowRes& s) {
  Row r;
  r.group = "LowRes";
  r.scene = "LowRes";
  r.kind = "Balls+Leaves+Trunks";
  r.op = op;
  r.tool = tool;
  r.samples = s.samples;
  r.in_bytes = s.bytes;
  return r;
}

void fill(Row& r, const Timing& t, const reference::Error& e, double out_bytes) {
  r.time_s = t.median_s;
  r.cpu_s = t.cpu_s;
  r.reps = t.reps;
  r.peak_bytes = t.peak_bytes;
  r.max_error = e.max;
  r.rms_error = e.rms;
  r.out_bytes = out_bytes;
}

}  // namespace

void lowres_cases(Results& res, const Config& config) {
  const std::string dir = config.data_dir + "/openexr-images/v2/LowResLeftView/";
  LowRes s;
  for (const char* f : kFiles) {
    const std::string path = dir + f;
    if (!std::filesystem::is_regular_file(path)) {
      Row r = row("merge+flatten", "all", s);
      r.run = false;
      r.note = "not run: " + path + " is missing (set DEEPCUT_DATA)";
      res.rows.push_back(r);
      return;
    }
    s.images.push_back(loaders::load_openexr(path));
    s.deep.push_back(from_deepcut(s.images.back()));
    s.oiio.push_back(peer::read_oiio(path));
  }
  DeepcutWindow all = s.deep[0].window;
  for (const Deep& d : s.deep) {
    s.view.push_back(&d);
    s.bytes += double(d.sample_bytes());
    s.samples += d.samples();
    all.x_min = std::min(all.x_min, d.window.x_min);
    all.y_min = std::min(all.y_min, d.window.y_min);
    all.x_max = std::max(all.x_max, d.window.x_max);
    all.y_max = std::max(all.y_max, d.window.y_max);
  }
  s.pixels = reference::pick_pixels(all, config.oracle_pixels, kPixelSeed);
  const OIIO::ImageSpec& spec = s.oiio[0].spec();
  const DeepcutWindow display{spec.full_x, spec.full_y, spec.full_x + spec.full_width - 1,
                              spec.full_y + spec.full_height - 1};
  for (const Deep& d : s.deep) {
    const Deep padded = pad_to(d, all);
    s.raw.push_back(peer::exr_memory(padded, &display, false));
    s.zips.push_back(peer::exr_memory(padded, &display, true));
  }
  using reference::Policy;
  const std::vector<reference::Rgba> symmetric = reference::expected(s.view, s.pixels, Policy::Symmetric);
  const std::vector<reference::Rgba> ordered = reference::expected(s.view, s.pixels, Policy::Ordered);
  const int nt = int(config.threads);
  const double flat_bytes = double(deepcut::pixel_count(all)) * 16;
  char note[256];

  // merge + flatten of the three.
  DeepcutOptions sym = deepcut::default_options(), ord = sym;
  sym.threads = ord.threads = config.threads;
  ord.coincidence = DEEPCUT_COINCIDENCE_ORDERED;
  double deepcut_sym = 0, deepcut_ord = 0;
  for (const DeepcutOptions* o : {&sym, &ord}) {
    std::optional<deepcut::Flat> flat;
    const Timing t = measure([&] {
      flat.reset();
      flat = deepcut::merge_flat({s.images[0], s.images[1], s.images[2]}, *o);
    }, config.reps, config.budget_s);
    const bool is_ordered = o == &ord;
    const Flat4 f = from_deepcut(*flat);
    Row r = row("merge+flatten", is_ordered ? "deepcut (ordered)" : "deepcut (symmetric)", s);
    fill(r, t, reference::flat_error(f, s.pixels, is_ordered ? ordered : symmetric), flat_bytes);
    const reference::Error other = reference::flat_error(f, s.pixels, is_ordered ? symmetric : ordered);
    std::snprintf(note, sizeof note, "against the %s oracle; against the %s one: max %.1e",
                  is_ordered ? "ordered" : "symmetric", is_ordered ? "symmetric" : "ordered", other.max);
    r.note = note;
    r.bandwidth_fraction = (r.in_bytes + r.out_bytes) / r.time_s / res.bandwidth.triad_bytes_per_s;
    (is_ordered ? deepcut_ord : deepcut_sym) = t.median_s;
    res.rows.push_back(r);
  }
  {
    OIIO::ImageBuf flat;
    const Timing t = measure([&] {
      flat.clear();
      OIIO::ImageBuf ab = checked(OIIO::ImageBufAlgo::deep_merge(s.oiio[0], s.oiio[1], true, {}, nt), "deep_merge");
      OIIO::ImageBuf abc = checked(OIIO::ImageBufAlgo::deep_merge(ab, s.oiio[2], true, {}, nt), "deep_merge");
      flat = checked(OIIO::ImageBufAlgo::flatten(abc, {}, nt), "flatten");
    }, config.reps, config.budget_s);
    const Flat4 f = peer::oiio_flat(flat);
    Row r = row("merge+flatten", "OpenImageIO", s);
    fill(r, t, reference::flat_error(f, s.pixels, symmetric), flat_bytes);
    r.speedup = t.median_s / deepcut_sym;
    std::snprintf(note, sizeof note,
                  "deep_merge ×2 + flatten, from ImageBufs read from the files (half colours); speed-up over "
                  "deepcut symmetric; against the ordered oracle: max %.1e",
                  reference::flat_error(f, s.pixels, ordered).max);
    r.note = note;
    res.rows.push_back(r);
  }
  for (int compressed = 0; compressed < 2; ++compressed) {
    const std::vector<std::string>& bytes = compressed ? s.zips : s.raw;
    const std::vector<const std::string*> files = {&bytes[0], &bytes[1], &bytes[2]};
    Flat4 f;
    const Timing t = measure([&] { f = peer::exr_composite(files, nt); }, config.reps, config.budget_s);
    Row r = row("merge+flatten", compressed ? "OpenEXR (ZIPS in memory)" : "OpenEXR", s);
    fill(r, t, reference::flat_error(f, s.pixels, ordered), flat_bytes);
    r.speedup = t.median_s / deepcut_ord;
    r.note = compressed ? "CompositeDeepScanLine over ZIPS in-memory files (the same samples, padded to one data window): includes decompression"
                        : "CompositeDeepScanLine over uncompressed in-memory files padded to one data window (its "
                          "API reads through file objects: includes unpacking samples into its buffers); against "
                          "the ordered oracle, speed-up over deepcut ordered";
    res.rows.push_back(r);
  }
  {
    const Timing t = measure([&] {
      for (const std::string& b : s.raw) peer::exr_read_only(b, nt);
    }, config.reps, config.budget_s);
    Row r = row("read only", "OpenEXR", s);
    r.time_s = t.median_s;
    r.cpu_s = t.cpu_s;
    r.reps = t.reps;
    r.peak_bytes = t.peak_bytes;
    r.note = "DeepScanLineInputFile::readPixels of the three uncompressed in-memory files: the part of the "
             "OpenEXR composite time that is not compositing";
    res.rows.push_back(r);
  }
  std::cerr << "LowRes merge+flatten done\n";

  // Cutouts: each file held out by the other two.
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const std::vector<reference::Rgba> want = reference::expected(s.view, s.pixels, Policy::Symmetric, i);
    const std::string op = std::string("cutout of ") + kFiles[i];
    std::optional<deepcut::Flat> flat;
    const Timing t = measure([&] {
      flat.reset();
      flat = deepcut::cutout(s.images[std::size_t(i)], {s.images[std::size_t(j)], s.images[std::size_t(k)]}, sym);
    }, config.reps, config.budget_s);
    Row r = row(op, "deepcut (symmetric)", s);
    fill(r, t, reference::flat_error(from_deepcut(*flat), s.pixels, want), flat_bytes);
    res.rows.push_back(r);

    OIIO::ImageBuf oflat;
    const Timing ot = measure([&] {
      oflat.clear();
      OIIO::ImageBuf holdouts =
          checked(OIIO::ImageBufAlgo::deep_merge(s.oiio[std::size_t(j)], s.oiio[std::size_t(k)], true, {}, nt),
                  "deep_merge");
      OIIO::ImageBuf held = checked(OIIO::ImageBufAlgo::deep_holdout(s.oiio[std::size_t(i)], holdouts, {}, nt),
                                    "deep_holdout");
      oflat = checked(OIIO::ImageBufAlgo::flatten(held, {}, nt), "flatten");
    }, config.reps, config.budget_s);
    Row o = row(op, "OpenImageIO", s);
    fill(o, ot, reference::flat_error(peer::oiio_flat(oflat), s.pixels, want), flat_bytes);
    o.speedup = ot.median_s / t.median_s;
    o.note = "deep_merge of the holdouts, deep_holdout, flatten; deep_holdout keeps the samples in front of the "
             "holdout's first opaque sample, it does not attenuate by partial holdouts";
    res.rows.push_back(o);
  }
  std::cerr << "LowRes cutouts done\n";
}

}  // namespace bench
