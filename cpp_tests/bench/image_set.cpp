#include "image_set.hpp"

#include "../loaders.hpp"

#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>

namespace bench {

namespace {

using reference::Policy;

DeepcutOptions options(const Config& config, bool ordered) {
  DeepcutOptions o = deepcut::default_options();
  o.threads = config.threads;
  if (ordered) o.coincidence = DEEPCUT_COINCIDENCE_ORDERED;
  return o;
}

double flat_bytes(const DeepcutWindow& w) { return double(deepcut::pixel_count(w)) * 16; }

std::string joined(const ImageSet& set, const std::vector<std::size_t>& inputs) {
  std::string s;
  for (std::size_t i : inputs) s += (s.empty() ? "" : "+") + set.names[i].substr(0, set.names[i].find('.'));
  return s;
}

/// Rows of deepcut with both policies: `op_of(options)` timed, scored against the oracle of
/// its own policy, the other oracle's error in the note.
DeepcutTimes deepcut_rows(Results& res, const Config& config, const ImageSet& set, const std::string& op,
                          const std::vector<std::size_t>& inputs, const std::vector<reference::Rgba>& symmetric,
                          const std::vector<reference::Rgba>& ordered,
                          const std::function<deepcut::Flat(const DeepcutOptions&)>& op_of) {
  DeepcutTimes times;
  for (const bool is_ordered : {false, true}) {
    const DeepcutOptions o = options(config, is_ordered);
    std::optional<deepcut::Flat> flat;
    const Timing t = measure([&] {
      flat.reset();
      flat = op_of(o);
    }, config.reps, config.budget_s);
    const Flat4 f = from_deepcut(*flat);
    Row r = set_row(set, op, is_ordered ? "deepcut (ordered)" : "deepcut (symmetric)", inputs);
    fill(r, t, reference::flat_error(f, set.pixels, is_ordered ? ordered : symmetric), flat_bytes(f.window));
    char note[160];
    std::snprintf(note, sizeof note, "against the %s oracle; against the %s one: max %.1e",
                  is_ordered ? "ordered" : "symmetric", is_ordered ? "symmetric" : "ordered",
                  reference::flat_error(f, set.pixels, is_ordered ? symmetric : ordered).max);
    r.note = note;
    r.bandwidth_fraction = (r.in_bytes + r.out_bytes) / r.time_s / res.bandwidth.triad_bytes_per_s;
    (is_ordered ? times.ordered : times.symmetric) = t.median_s;
    res.rows.push_back(r);
  }
  return times;
}

/// OpenEXR's CompositeDeepScanLine over `files` (of `inputs`), scored against the ordered
/// oracle.
void openexr_row(Results& res, const Config& config, const ImageSet& set, const std::string& op,
                 const std::vector<std::size_t>& inputs, const std::vector<const std::string*>& files, bool zips,
                 const std::vector<reference::Rgba>& ordered, const std::vector<reference::Rgba>& symmetric,
                 double deepcut_ordered) {
  Flat4 f;
  const Timing t = measure([&] { f = peer::exr_composite(files, int(config.threads)); }, config.reps, config.budget_s);
  Row r = set_row(set, op, zips ? "OpenEXR (ZIPS in memory)" : "OpenEXR", inputs);
  fill(r, t, reference::flat_error(f, set.pixels, ordered), flat_bytes(f.window));
  r.speedup = t.median_s / deepcut_ordered;
  char note[320];
  std::snprintf(note, sizeof note,
                "CompositeDeepScanLine over %s in-memory file%s (its API reads through file objects: includes "
                "unpacking%s the samples); against the ordered oracle (the symmetric one: max %.1e), speed-up over "
                "deepcut ordered",
                zips ? "ZIPS" : "uncompressed", files.size() > 1 ? "s padded to one data window" : "",
                zips ? " and decompressing" : "",
                reference::flat_error(f, set.pixels, symmetric).max);
  r.note = note;
  res.rows.push_back(r);
}

}  // namespace

std::vector<const Deep*> ImageSet::view() const {
  std::vector<const Deep*> v;
  for (const Deep& d : deep) v.push_back(&d);
  return v;
}

bool load_lowres(ImageSet& set, const Config& config, Results& res) {
  const std::string dir = config.data_dir + "/openexr-images/v2/LowResLeftView/";
  const std::vector<std::string> names = {"Balls.exr", "Leaves.exr", "Trunks.exr"};
  for (const std::string& f : names) {
    if (!std::filesystem::is_regular_file(dir + f)) {
      Row r;
      r.group = set.group;
      r.scene = set.scene;
      r.op = "all";
      r.tool = "all";
      r.run = false;
      r.note = "not run: " + dir + f + " is missing (set DEEPCUT_DATA)";
      res.rows.push_back(r);
      return false;
    }
  }
  for (const std::string& f : names) {
    set.names.push_back(f);
    set.images.push_back(loaders::load_openexr(dir + f));
    set.deep.push_back(from_deepcut(set.images.back()));
    set.oiio.push_back(peer::read_oiio(dir + f));
  }
  const OIIO::ImageSpec& spec = set.oiio[0].spec();
  encode_exr(set, DeepcutWindow{spec.full_x, spec.full_y, spec.full_x + spec.full_width - 1,
                                spec.full_y + spec.full_height - 1});
  return true;
}

void adopt(ImageSet& set, std::vector<Deep> deep) {
  set.deep = std::move(deep);
  set.images.clear();
  set.oiio.clear();
  for (const Deep& d : set.deep) {
    set.images.push_back(to_deepcut(d));
    set.oiio.push_back(peer::to_oiio(d));
  }
}

void encode_exr(ImageSet& set, const DeepcutWindow& display) {
  DeepcutWindow all = set.deep.at(0).window;
  for (const Deep& d : set.deep) {
    all.x_min = std::min(all.x_min, d.window.x_min);
    all.y_min = std::min(all.y_min, d.window.y_min);
    all.x_max = std::max(all.x_max, d.window.x_max);
    all.y_max = std::max(all.y_max, d.window.y_max);
  }
  set.window = all;
  set.display = display;
  set.raw.clear();
  set.zips.clear();
  for (const Deep& d : set.deep) {
    const Deep padded = pad_to(d, all);
    set.raw.push_back(peer::exr_memory(padded, &display, false));
    set.zips.push_back(peer::exr_memory(padded, &display, true));
  }
}

Row set_row(const ImageSet& set, const std::string& op, const std::string& tool,
            const std::vector<std::size_t>& inputs) {
  std::vector<std::size_t> in = inputs;
  if (in.empty()) {
    for (std::size_t i = 0; i < set.deep.size(); ++i) in.push_back(i);
  }
  Row r;
  r.group = set.group;
  r.kind = joined(set, in);
  r.scene = set.scene + " (" + r.kind + ")";
  r.op = op;
  r.tool = tool;
  r.width = uint32_t(deepcut::width(set.window));
  r.height = uint32_t(deepcut::height(set.window));
  r.pixels = deepcut::pixel_count(set.window);
  r.in_bytes = 0;
  for (std::size_t i : in) {
    r.samples += set.deep[i].samples();
    r.in_bytes += double(set.deep[i].sample_bytes());
  }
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

DeepcutTimes flatten_rows(Results& res, const Config& config, ImageSet& set, std::size_t which) {
  const std::vector<std::size_t> inputs = {which};
  const std::vector<const Deep*> one = {&set.deep[which]};
  const std::vector<reference::Rgba> symmetric = reference::expected(one, set.pixels, Policy::Symmetric);
  const std::vector<reference::Rgba> ordered = reference::expected(one, set.pixels, Policy::Ordered);
  const deepcut::Image& image = set.images[which];
  const DeepcutTimes times = deepcut_rows(res, config, set, "flatten", inputs, symmetric, ordered,
                                          [&](const DeepcutOptions& o) { return deepcut::flatten(image, o); });
  if (!config.peers) return times;

  OIIO::ImageBuf flat;
  const int nt = int(config.threads);
  const Timing t = measure([&] {
    flat.clear();
    flat = peer::checked(OIIO::ImageBufAlgo::flatten(set.oiio[which], {}, nt), "flatten");
  }, config.reps, config.budget_s);
  const Flat4 f = peer::oiio_flat(flat);
  Row r = set_row(set, "flatten", "OpenImageIO", inputs);
  fill(r, t, reference::flat_error(f, set.pixels, symmetric), flat_bytes(f.window));
  r.speedup = t.median_s / times.symmetric;
  char note[160];
  std::snprintf(note, sizeof note, "ImageBufAlgo::flatten; speed-up over deepcut symmetric; against the ordered "
                "oracle: max %.1e", reference::flat_error(f, set.pixels, ordered).max);
  r.note = note;
  res.rows.push_back(r);

  const std::string alone = peer::exr_memory(set.deep[which], &set.display, false);
  openexr_row(res, config, set, "flatten", inputs, {&alone}, false, ordered, symmetric, times.ordered);
  return times;
}

DeepcutTimes merge_flatten_rows(Results& res, const Config& config, ImageSet& set, bool zips) {
  std::vector<std::size_t> inputs;
  for (std::size_t i = 0; i < set.deep.size(); ++i) inputs.push_back(i);
  const std::vector<reference::Rgba> symmetric = reference::expected(set.view(), set.pixels, Policy::Symmetric);
  const std::vector<reference::Rgba> ordered = reference::expected(set.view(), set.pixels, Policy::Ordered);
  deepcut::Images images;
  for (const deepcut::Image& i : set.images) images.push_back(std::cref(i));
  const DeepcutTimes times = deepcut_rows(res, config, set, "merge+flatten", inputs, symmetric, ordered,
                                          [&](const DeepcutOptions& o) { return deepcut::merge_flat(images, o); });
  if (!config.peers) return times;

  OIIO::ImageBuf flat;
  const int nt = int(config.threads);
  const Timing t = measure([&] {
    flat.clear();
    OIIO::ImageBuf merged = peer::checked(OIIO::ImageBufAlgo::deep_merge(set.oiio[0], set.oiio[1], true, {}, nt), "deep_merge");
    for (std::size_t i = 2; i < set.oiio.size(); ++i) {
      merged = peer::checked(OIIO::ImageBufAlgo::deep_merge(merged, set.oiio[i], true, {}, nt), "deep_merge");
    }
    flat = peer::checked(OIIO::ImageBufAlgo::flatten(merged, {}, nt), "flatten");
  }, config.reps, config.budget_s);
  const Flat4 f = peer::oiio_flat(flat);
  Row r = set_row(set, "merge+flatten", "OpenImageIO", inputs);
  fill(r, t, reference::flat_error(f, set.pixels, symmetric), flat_bytes(f.window));
  r.speedup = t.median_s / times.symmetric;
  char note[200];
  std::snprintf(note, sizeof note, "deep_merge ×%zu + flatten; speed-up over deepcut symmetric; against the "
                "ordered oracle: max %.1e", set.oiio.size() - 1, reference::flat_error(f, set.pixels, ordered).max);
  r.note = note;
  res.rows.push_back(r);

  for (const bool compressed : {false, true}) {
    if (compressed && !zips) break;
    std::vector<const std::string*> files;
    for (const std::string& f : compressed ? set.zips : set.raw) files.push_back(&f);
    openexr_row(res, config, set, "merge+flatten", inputs, files, compressed, ordered, symmetric, times.ordered);
  }
  return times;
}

}  // namespace bench
