#include "image_set.hpp"

#include "../loaders.hpp"

#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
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

/// One tool's way to the flat result: timed, then read back and scored.
struct Contender {
  std::string tool;
  std::function<void()> run;      // makes the result (timed)
  std::function<Flat4()> result;  // the last result as RGBA (untimed)
  bool ordered = false;           // scored against the ordered oracle (else the symmetric one)
  std::string note;
  int speedup_over = -1;  // the contender (0: deepcut symmetric, 1: ordered) whose time divides this one's
};

/// Times `contenders` alternately (measure_alternating), scores each against the oracle of its
/// policy (the other's error in the note) and adds their rows; returns deepcut's times, which
/// are contenders 0 (symmetric) and 1 (ordered).
DeepcutTimes contest(Results& res, const Config& config, const ImageSet& set, const std::string& op,
                     const std::vector<std::size_t>& inputs, const std::vector<Contender>& contenders,
                     const std::vector<reference::Rgba>& symmetric, const std::vector<reference::Rgba>& ordered) {
  std::vector<std::function<void()>> runs;
  for (const Contender& c : contenders) runs.push_back(c.run);
  const std::vector<Timing> t = measure_alternating(runs, config.reps, config.budget_s);
  for (std::size_t i = 0; i < contenders.size(); ++i) {
    const Contender& c = contenders[i];
    const Flat4 f = c.result();
    Row r = set_row(set, op, c.tool, inputs);
    fill(r, t[i], reference::flat_error(f, set.pixels, c.ordered ? ordered : symmetric), flat_bytes(f.window));
    char note[120];
    std::snprintf(note, sizeof note, "against the %s oracle (the %s one: max %.1e)", c.ordered ? "ordered" : "symmetric",
                  c.ordered ? "symmetric" : "ordered",
                  reference::flat_error(f, set.pixels, c.ordered ? symmetric : ordered).max);
    r.note = c.note.empty() ? note : c.note + "; " + note;
    if (c.speedup_over >= 0) {
      r.speedup = r.time_s / t[std::size_t(c.speedup_over)].median_s;
      r.note += c.speedup_over == 0 ? "; speed-up over deepcut symmetric" : "; speed-up over deepcut ordered";
    }
    if (c.tool.rfind("deepcut", 0) == 0) {
      r.bandwidth_fraction = (r.in_bytes + r.out_bytes) / r.time_s / res.bandwidth.triad_bytes_per_s;
    }
    res.rows.push_back(r);
  }
  return DeepcutTimes{t.at(0).median_s, t.at(1).median_s};
}

/// deepcut's two contenders: `op_of(options)` with the symmetric and the ordered policy.
std::vector<Contender> deepcut_contenders(const Config& config,
                                          std::function<deepcut::Flat(const DeepcutOptions&)> op_of) {
  std::vector<Contender> c;
  for (const bool is_ordered : {false, true}) {
    auto flat = std::make_shared<std::optional<deepcut::Flat>>();
    const DeepcutOptions o = options(config, is_ordered);
    Contender d;
    d.tool = is_ordered ? "deepcut (ordered)" : "deepcut (symmetric)";
    d.run = [flat, o, op_of] {
      flat->reset();
      *flat = op_of(o);
    };
    d.result = [flat] { return from_deepcut(**flat); };
    d.ordered = is_ordered;
    c.push_back(d);
  }
  return c;
}

/// OpenEXR's CompositeDeepScanLine over `files` (borrowed).
Contender openexr_contender(const Config& config, std::vector<const std::string*> files, bool zips) {
  auto out = std::make_shared<Flat4>();
  Contender c;
  c.tool = zips ? "OpenEXR (ZIPS in memory)" : "OpenEXR";
  const int nt = int(config.threads);
  c.run = [files, nt, out] { *out = peer::exr_composite(files, nt); };
  c.result = [out] { return *out; };
  c.ordered = true;
  c.speedup_over = 1;
  c.note = std::string("CompositeDeepScanLine over ") + (zips ? "ZIPS" : "uncompressed") + " in-memory file" +
           (files.size() > 1 ? "s padded to one data window" : "") +
           " (its API reads through file objects: includes unpacking" + (zips ? " and decompressing" : "") +
           " the samples)";
  return c;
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
  std::vector<Contender> c =
      deepcut_contenders(config, [&image](const DeepcutOptions& o) { return deepcut::flatten(image, o); });
  const std::string alone = peer::exr_memory(set.deep[which], &set.display, false);
  if (config.peers) {
    auto flat = std::make_shared<OIIO::ImageBuf>();
    const OIIO::ImageBuf& in = set.oiio[which];
    const int nt = int(config.threads);
    Contender o;
    o.tool = "OpenImageIO";
    o.run = [flat, &in, nt] {
      flat->clear();
      *flat = peer::checked(OIIO::ImageBufAlgo::flatten(in, {}, nt), "flatten");
    };
    o.result = [flat] { return peer::oiio_flat(*flat); };
    o.note = "ImageBufAlgo::flatten";
    o.speedup_over = 0;
    c.push_back(o);
    c.push_back(openexr_contender(config, {&alone}, false));
  }
  return contest(res, config, set, "flatten", inputs, c, symmetric, ordered);
}

DeepcutTimes merge_flatten_rows(Results& res, const Config& config, ImageSet& set, bool zips) {
  std::vector<std::size_t> inputs;
  for (std::size_t i = 0; i < set.deep.size(); ++i) inputs.push_back(i);
  const std::vector<reference::Rgba> symmetric = reference::expected(set.view(), set.pixels, Policy::Symmetric);
  const std::vector<reference::Rgba> ordered = reference::expected(set.view(), set.pixels, Policy::Ordered);
  deepcut::Images images;
  for (const deepcut::Image& i : set.images) images.push_back(std::cref(i));
  std::vector<Contender> c =
      deepcut_contenders(config, [&images](const DeepcutOptions& o) { return deepcut::merge_flat(images, o); });
  if (config.peers) {
    auto flat = std::make_shared<OIIO::ImageBuf>();
    const std::vector<OIIO::ImageBuf>& in = set.oiio;
    const int nt = int(config.threads);
    Contender o;
    o.tool = "OpenImageIO";
    o.run = [flat, &in, nt] {
      flat->clear();
      OIIO::ImageBuf merged = peer::checked(OIIO::ImageBufAlgo::deep_merge(in[0], in[1], true, {}, nt), "deep_merge");
      for (std::size_t i = 2; i < in.size(); ++i) {
        merged = peer::checked(OIIO::ImageBufAlgo::deep_merge(merged, in[i], true, {}, nt), "deep_merge");
      }
      *flat = peer::checked(OIIO::ImageBufAlgo::flatten(merged, {}, nt), "flatten");
    };
    o.result = [flat] { return peer::oiio_flat(*flat); };
    o.note = "deep_merge ×" + std::to_string(in.size() - 1) + " + flatten";
    o.speedup_over = 0;
    c.push_back(o);
    for (const bool compressed : {false, true}) {
      if (compressed && !zips) break;
      std::vector<const std::string*> files;
      for (const std::string& f : compressed ? set.zips : set.raw) files.push_back(&f);
      c.push_back(openexr_contender(config, files, compressed));
    }
  }
  return contest(res, config, set, "merge+flatten", inputs, c, symmetric, ordered);
}

}  // namespace bench
