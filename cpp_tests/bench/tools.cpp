#include "tools.hpp"

#include "peer_calls.hpp"

#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <optional>

namespace bench {

const char* name(Op op) {
  switch (op) {
    case Op::Flatten: return "flatten";
    case Op::MergeFlat: return "merge+flatten";
    default: return "merge (deep)";
  }
}

const char* name(Tool tool) {
  switch (tool) {
    case Tool::Deepcut: return "deepcut";
    case Tool::Oiio: return "OpenImageIO";
    default: return "OpenEXR";
  }
}

bool has(Tool tool, Op op) { return !(tool == Tool::OpenExr && op == Op::Merge); }

void Inputs::expect(Op op, std::vector<reference::Rgba> want) {
  if (op == Op::Flatten) {
    first_ = std::move(want);
    has_first_ = true;
  } else {
    merged_ = std::move(want);
    has_merged_ = true;
  }
}

const std::vector<reference::Rgba>& Inputs::want(Op op) {
  if (op == Op::Flatten) {
    if (!has_first_) first_ = reference::expected({deep[0]}, pixels, reference::Policy::Symmetric);
    has_first_ = true;
    return first_;
  }
  if (!has_merged_) merged_ = reference::expected(deep, pixels, reference::Policy::Symmetric);
  has_merged_ = true;
  return merged_;
}

uint64_t Inputs::samples(Op op) const {
  if (op == Op::Flatten) return deep[0]->samples();
  uint64_t n = 0;
  for (const Deep* d : deep) n += d->samples();
  return n;
}

double Inputs::bytes(Op op) const {
  if (op == Op::Flatten) return double(deep[0]->sample_bytes());
  double n = 0;
  for (const Deep* d : deep) n += double(d->sample_bytes());
  return n;
}

Deep sparse_from_deepcut(const deepcut::Image& image, const std::vector<reference::Pixel>& pixels) {
  Deep full;
  full.window = image.window();
  full.counts = image.sample_counts();
  full.index_counts();
  Deep out;
  out.window = full.window;
  out.counts.assign(full.counts.size(), 0);
  std::vector<int64_t> at;
  for (const reference::Pixel& p : pixels) {
    const int64_t i = full.index(p.x, p.y);
    if (i >= 0) at.push_back(i);
  }
  std::sort(at.begin(), at.end());
  at.erase(std::unique(at.begin(), at.end()), at.end());
  for (int64_t i : at) out.counts[std::size_t(i)] = full.counts[std::size_t(i)];
  out.index_counts();
  bool zback = false;
  for (const deepcut::ChannelInfo& c : image.channels()) zback |= c.name == "ZBack";
  const char* names[6] = {"R", "G", "B", "A", "Z", "ZBack"};
  std::vector<float>* dst[6] = {&out.r, &out.g, &out.b, &out.a, &out.z, &out.zback};
  for (int k = 0; k < (zback ? 6 : 5); ++k) {
    const std::vector<float> all = image.read_float(names[k]);
    dst[k]->resize(out.samples());
    for (int64_t i : at) {
      std::copy(all.begin() + std::ptrdiff_t(full.first[std::size_t(i)]),
                all.begin() + std::ptrdiff_t(full.first[std::size_t(i) + 1]),
                dst[k]->begin() + std::ptrdiff_t(out.first[std::size_t(i)]));
    }
  }
  return out;
}

namespace {

Outcome run_deepcut(Op op, Inputs& in, const Config& config, int reps, bool score) {
  const deepcut::Image a = to_deepcut(*in.deep[0]);
  const deepcut::Image b = op == Op::Flatten ? deepcut::Image() : to_deepcut(*in.deep[1]);
  DeepcutOptions o = deepcut::default_options();
  o.threads = config.threads;
  Outcome out;
  std::optional<deepcut::Flat> flat;
  std::optional<deepcut::Image> deep;
  out.timing = measure(
      [&] {
        flat.reset();
        deep.reset();
        switch (op) {
          case Op::Flatten: flat = deepcut::flatten(a, o); break;
          case Op::MergeFlat: flat = deepcut::merge_flat({a, b}, o); break;
          case Op::Merge: deep = deepcut::merge({a, b}, o); break;
        }
      },
      reps, config.budget_s);
  if (flat) {
    out.out_bytes = double(deepcut::pixel_count(flat->window()) * flat->channel_names().size() * 4);
    if (score) out.error = reference::flat_error(from_deepcut(*flat), in.pixels, in.want(op));
  } else {
    out.out_bytes = double(deep->total_samples() * deep->channels().size() * 4);
    if (score) {
      out.error = reference::deep_error(sparse_from_deepcut(*deep, in.pixels), in.pixels, in.want(op),
                                        reference::Policy::Symmetric);
    }
  }
  return out;
}

Outcome run_oiio(Op op, Inputs& in, const Config& config, int reps, bool score) {
  const OIIO::ImageBuf a = peer::to_oiio(*in.deep[0]);
  const OIIO::ImageBuf b = op == Op::Flatten ? OIIO::ImageBuf() : peer::to_oiio(*in.deep[1]);
  const int nt = int(config.threads);
  Outcome out;
  OIIO::ImageBuf result;
  out.timing = measure(
      [&] {
        result.clear();
        switch (op) {
          case Op::Flatten: result = peer::checked(OIIO::ImageBufAlgo::flatten(a, {}, nt), "flatten"); break;
          case Op::MergeFlat:
            result = peer::checked(
                OIIO::ImageBufAlgo::flatten(peer::checked(OIIO::ImageBufAlgo::deep_merge(a, b, true, {}, nt), "deep_merge"),
                                            {}, nt),
                "flatten");
            break;
          case Op::Merge: result = peer::checked(OIIO::ImageBufAlgo::deep_merge(a, b, true, {}, nt), "deep_merge"); break;
        }
      },
      reps, config.budget_s);
  if (op == Op::Merge) {
    const OIIO::DeepData& dd = *result.deepdata();
    double samples = 0;
    for (int64_t p = 0; p < dd.pixels(); ++p) samples += dd.samples(p);
    out.out_bytes = samples * double(dd.samplesize());
    if (score) {
      out.error = reference::deep_error(peer::oiio_deep(result, in.pixels), in.pixels, in.want(op),
                                        reference::Policy::Symmetric);
    }
  } else {
    out.out_bytes = double(result.spec().image_bytes());
    if (score) out.error = reference::flat_error(peer::oiio_flat(result), in.pixels, in.want(op));
  }
  return out;
}

Outcome run_openexr(Op op, Inputs& in, const Config& config, int reps, bool score) {
  const std::string a = peer::exr_memory(*in.deep[0]);
  const std::string b = op == Op::Flatten ? std::string() : peer::exr_memory(*in.deep[1]);
  std::vector<const std::string*> files{&a};
  if (op != Op::Flatten) files.push_back(&b);
  Outcome out;
  Flat4 result;
  out.timing = measure([&] { result = peer::exr_composite(files, int(config.threads)); }, reps, config.budget_s);
  out.out_bytes = double(deepcut::pixel_count(result.window) * 16);
  if (score) out.error = reference::flat_error(result, in.pixels, in.want(op));
  return out;
}

}  // namespace

Outcome run(Tool tool, Op op, Inputs& in, const Config& config, int reps, bool score) {
  switch (tool) {
    case Tool::Deepcut: return run_deepcut(op, in, config, reps, score);
    case Tool::Oiio: return run_oiio(op, in, config, reps, score);
    default: return run_openexr(op, in, config, reps, score);
  }
}

}  // namespace bench
