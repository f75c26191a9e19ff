/* deepcut/oiio.hpp: deepcut for programs holding their pixels in OpenImageIO.
 *
 * Header-only, over deepcut.h and deepcut.hpp; needs OpenImageIO 2.4 or later.
 *
 * - deepcut::oiio::image(buf) describes the ImageBuf's DeepData buffers to deepcut in place
 *   (its sample counts and each channel's samples at DeepData's own strides, no staging
 *   copy); deepcut_image_new then copies them once into deepcut's storage.
 * - deepcut::oiio::to_imagebuf puts a deepcut result (deep or flat) into an ImageBuf.
 * - flatten_into, merge_flat_into and cutout_into write the flat result straight into the
 *   pixels of the caller's ImageBuf (float or half, at its strides, by channel name), as
 *   ImageBufAlgo::flatten(dst, src) with dst already made: no intermediate image, and with
 *   keep_empty nothing written where the inputs have no samples.
 * - The drop-ins flatten, deep_merge and deep_holdout take ImageBufAlgo's arguments and follow
 *   its conventions: they return false and leave the message in dst (dst.geterror()) rather
 *   than throw, take an optional ROI (default: every pixel of the inputs) and a thread count
 *   (0: every core). Switching from OIIO::ImageBufAlgo::deep_merge to deepcut::oiio::deep_merge
 *   is a change of namespace. merge, merge_flat, cutout and cutout_deep are what ImageBufAlgo
 *   lacks: N inputs, flat results and a true (semi-transparent, volumetric) cutout.
 *
 * Differences from ImageBufAlgo, by design:
 * - deep_holdout is a cutout: what the holdout hides is removed to the extent it is hidden,
 *   also behind semi-transparent and volumetric holdouts (ImageBufAlgo only truncates behind
 *   the holdout's first opaque sample).
 * - flatten writes the front-most visible depth to Z (and ZBack) and +inf where a pixel is
 *   empty (oiiotool writes 1e30). Channels a flat result has no meaning for (UINT ids) are 0.
 * - Inputs are checked: NaN or out-of-range alpha, Z > ZBack, a missing Z or A make the call
 *   fail with deepcut's message (deepcut::oiio::image takes DEEPCUT_VALUES_SANITISE to repair).
 */

#ifndef DEEPCUT_OIIO_HPP
#define DEEPCUT_OIIO_HPP

#include "../deepcut.hpp"

// OpenImageIO: imageio.h before deepdata.h.
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebuf.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <new>
#include <string>
#include <vector>

namespace deepcut {
namespace oiio {

namespace detail {

static_assert(sizeof(unsigned int) == sizeof(uint32_t), "DeepData counts are 32-bit");

[[noreturn]] inline void fail(const std::string& message) {
  throw Error(DEEPCUT_STATUS_INVALID_ARGUMENT, message);
}

inline DeepcutSampleType sample_type(OIIO::TypeDesc t, const std::string& channel) {
  if (t == OIIO::TypeDesc::UINT) return DEEPCUT_TYPE_UINT;
  if (t == OIIO::TypeDesc::HALF) return DEEPCUT_TYPE_HALF;
  if (t == OIIO::TypeDesc::FLOAT) return DEEPCUT_TYPE_FLOAT;
  fail("channel " + channel + " is " + t.c_str() + "; deepcut takes uint, half and float");
}

inline OIIO::TypeDesc type_desc(DeepcutSampleType t) {
  switch (t) {
    case DEEPCUT_TYPE_UINT: return OIIO::TypeDesc::UINT;
    case DEEPCUT_TYPE_HALF: return OIIO::TypeDesc::HALF;
    default: return OIIO::TypeDesc::FLOAT;
  }
}

inline DeepcutWindow window_of(const OIIO::ROI& r) {
  return DeepcutWindow{r.xbegin, r.ybegin, r.xend - 1, r.yend - 1};
}

inline OIIO::ROI roi_of(const DeepcutWindow& w) {
  return OIIO::ROI(w.x_min, w.x_max + 1, w.y_min, w.y_max + 1);
}

/// Where each channel of `dd` keeps sample `s` of pixel `p` (p indexes the spec's data
/// window row-major), described as deepcut channels over `roi`: one strided array per channel
/// when the samples of the whole window lie back to back, else a table of per-pixel pointers.
/// Works for reading (image_new) and, on a mutable DeepData, for writing (image_read).
class Layout {
 public:
  Layout(const OIIO::DeepData& dd, const OIIO::ImageSpec& spec, const OIIO::ROI& roi) {
    const int64_t width = spec.width;
    const int64_t pixels = dd.pixels();
    if (pixels != width * spec.height) fail("the DeepData does not match its ImageSpec");
    const bool whole = roi.xbegin == spec.x && roi.xend == spec.x + spec.width &&
                       roi.ybegin == spec.y && roi.yend == spec.y + spec.height;
    const OIIO::cspan<unsigned int> counts = dd.all_samples();
    if (int64_t(counts.size()) != pixels) fail("the DeepData has no sample counts");
    const auto pixel = [&](int x, int y) { return int64_t(y - spec.y) * width + (x - spec.x); };

    window_ = window_of(roi);
    counts_ = pixels ? reinterpret_cast<const uint32_t*>(counts.data()) + pixel(roi.xbegin, roi.ybegin)
                     : nullptr;
    count_y_stride_ = std::ptrdiff_t(width * sizeof(uint32_t));
    const std::ptrdiff_t stride = std::ptrdiff_t(dd.samplesize());

    names_.reserve(std::size_t(dd.channels()));
    for (int c = 0; c < dd.channels(); ++c) names_.emplace_back(dd.channelname(c));
    for (int c = 0; c < dd.channels(); ++c) {
      const DeepcutSampleType type = sample_type(dd.channeltype(c), names_[std::size_t(c)]);
      if (whole) {
        // Back to back: sample i of the image at base + i * samplesize. DeepData may keep
        // spare capacity after a pixel's samples; check rather than assume.
        const char* base = nullptr;
        bool contiguous = true;
        int64_t first = 0;
        for (int64_t p = 0; p < pixels && contiguous; ++p) {
          if (counts[p]) {
            const char* at = static_cast<const char*>(dd.data_ptr(p, c, 0));
            if (!at) fail("the DeepData holds no samples for a pixel it counts");
            if (!base) base = at - first * stride;
            contiguous = at == base + first * stride;
          }
          first += counts[p];
        }
        if (contiguous) {
          channels_.push_back(contiguous_channel(names_[std::size_t(c)].c_str(), type, base, stride));
          continue;
        }
      }
      std::vector<const void*> table(pixel_count(window_), nullptr);
      std::size_t i = 0;
      for (int y = roi.ybegin; y < roi.yend; ++y) {
        for (int x = roi.xbegin; x < roi.xend; ++x, ++i) {
          if (counts[pixel(x, y)]) {
            table[i] = dd.data_ptr(pixel(x, y), c, 0);
            if (!table[i]) fail("the DeepData holds no samples for a pixel it counts");
          }
        }
      }
      tables_.push_back(std::move(table));
      channels_.push_back(per_pixel_channel(names_[std::size_t(c)].c_str(), type,
                                            tables_.back().data(), stride));
    }
  }

  DeepcutImageDesc desc(DeepcutValuePolicy policy) const {
    DeepcutImageDesc d{};
    d.window = window_;
    d.counts = counts_;
    d.count_y_stride = count_y_stride_;
    d.channels = channels_.data();
    d.channel_count = channels_.size();
    d.value_policy = policy;
    return d;
  }

  const std::vector<DeepcutChannel>& channels() const { return channels_; }

 private:
  DeepcutWindow window_{};
  const uint32_t* counts_ = nullptr;
  std::ptrdiff_t count_y_stride_ = 0;
  std::vector<std::string> names_;
  std::vector<std::vector<const void*>> tables_;
  std::vector<DeepcutChannel> channels_;
};

/// `roi` made concrete against `spec`'s data window: undefined means all of it.
inline OIIO::ROI clip(OIIO::ROI roi, const OIIO::ImageSpec& spec) {
  const OIIO::ROI all = OIIO::get_roi(spec);
  if (!roi.defined()) return all;
  return OIIO::roi_intersection(roi, all);
}

inline int index_of(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : int(it - names.begin());
}

/// Points the spec's alpha_channel and z_channel at its A and Z.
inline void mark_roles(OIIO::ImageSpec& spec) {
  spec.alpha_channel = index_of(spec.channelnames, "A");
  spec.z_channel = index_of(spec.channelnames, "Z");
}

}  // namespace detail

/// The deep pixels of `dd` (laid out over `spec`'s data window) inside `roi` (undefined: all)
/// as a deepcut image. Throws deepcut::Error.
inline Image image(const OIIO::DeepData& dd, const OIIO::ImageSpec& spec, OIIO::ROI roi = {},
                   DeepcutValuePolicy policy = DEEPCUT_VALUES_REJECT,
                   DeepcutReport* report = nullptr) {
  if (spec.depth > 1 || spec.z != 0) detail::fail("volume images (spec.depth > 1) are not deep images");
  roi = detail::clip(roi, spec);
  if (roi.width() <= 0 || roi.height() <= 0) detail::fail("the ROI holds no pixel of the image");
  const detail::Layout layout(dd, spec, roi);
  const DeepcutImageDesc desc = layout.desc(policy);
  return Image::create(desc, report);
}

/// The deep pixels of `buf` inside `roi` (undefined: all). Throws deepcut::Error, also for a
/// flat or unreadable ImageBuf.
inline Image image(const OIIO::ImageBuf& buf, OIIO::ROI roi = {},
                   DeepcutValuePolicy policy = DEEPCUT_VALUES_REJECT,
                   DeepcutReport* report = nullptr) {
  if (!buf.initialized()) {
    const std::string why = buf.has_error() ? buf.geterror(false) : "the ImageBuf holds no image";
    detail::fail(why);
  }
  const OIIO::DeepData* dd = buf.deepdata();
  if (!buf.deep() || !dd) detail::fail("the ImageBuf is not deep (" + std::string(buf.name()) + ")");
  return image(*dd, buf.spec(), roi, policy, report);
}

/// Replaces `dst` with `image` as a deep ImageBuf; each channel keeps its deepcut type (uint,
/// half, float). Channels named in `like` come first in its order, the rest after; `like`
/// also gives the display window and metadata. Throws deepcut::Error.
inline void to_imagebuf(OIIO::ImageBuf& dst, const Image& image,
                        const OIIO::ImageSpec& like = OIIO::ImageSpec()) {
  const std::vector<ChannelInfo> info = image.channels();
  std::vector<std::size_t> order;
  for (const std::string& n : like.channelnames) {
    for (std::size_t i = 0; i < info.size(); ++i) {
      if (info[i].name == n) order.push_back(i);
    }
  }
  for (std::size_t i = 0; i < info.size(); ++i) {
    if (std::find(order.begin(), order.end(), i) == order.end()) order.push_back(i);
  }
  const DeepcutWindow w = image.window();
  OIIO::ImageSpec spec = like;
  spec.x = w.x_min;
  spec.y = w.y_min;
  spec.z = 0;
  spec.width = int(width(w));
  spec.height = int(height(w));
  spec.depth = 1;
  if (like.full_width <= 0 || like.full_height <= 0) {
    spec.full_x = spec.x;
    spec.full_y = spec.y;
    spec.full_width = spec.width;
    spec.full_height = spec.height;
  }
  spec.nchannels = int(info.size());
  spec.channelnames.clear();
  spec.channelformats.clear();
  spec.format = OIIO::TypeDesc::FLOAT;
  for (std::size_t i : order) {
    spec.channelnames.push_back(info[i].name);
    spec.channelformats.push_back(detail::type_desc(info[i].type));
  }
  detail::mark_roles(spec);
  spec.deep = true;

  OIIO::ImageBuf out(spec);
  OIIO::DeepData* dd = out.deepdata();
  if (!dd) detail::fail("OpenImageIO made no DeepData: " + out.geterror());
  const std::vector<uint32_t> counts = image.sample_counts();
  dd->set_all_samples(OIIO::cspan<unsigned int>(counts.data(), counts.size()));
  // DeepData allocates its sample storage on first mutable access.
  if (!counts.empty() && !dd->allocated()) (void)dd->data_ptr(0, 0, 0);
  // The new DeepData is tight; the layout falls back to per-pixel pointers if it were not.
  const detail::Layout layout(*dd, spec, OIIO::get_roi(spec));
  std::vector<DeepcutChannel> targets = layout.channels();
  check(deepcut_image_read(image.get(), targets.data(), targets.size()));
  dst.swap(out);
}

/// Replaces `dst` with `flat` as a flat ImageBuf of `format` (UNKNOWN: FLOAT). The channels
/// are `like`'s when it names any (its ZBack takes the flat Z; a channel the flat lacks is 0),
/// else the flat's own; `like` also gives the display window and metadata. Throws
/// deepcut::Error.
inline void to_imagebuf(OIIO::ImageBuf& dst, const Flat& flat,
                        const OIIO::ImageSpec& like = OIIO::ImageSpec(),
                        OIIO::TypeDesc format = OIIO::TypeDesc::UNKNOWN) {
  const DeepcutWindow w = flat.window();
  const std::vector<std::string> have = flat.channel_names();
  OIIO::ImageSpec spec = like;
  if (like.channelnames.empty()) spec.channelnames = have;
  spec.nchannels = int(spec.channelnames.size());
  spec.channelformats.clear();
  spec.format = format == OIIO::TypeDesc::UNKNOWN ? OIIO::TypeDesc(OIIO::TypeDesc::FLOAT) : format;
  spec.x = w.x_min;
  spec.y = w.y_min;
  spec.z = 0;
  spec.width = int(width(w));
  spec.height = int(height(w));
  spec.depth = 1;
  if (like.full_width <= 0 || like.full_height <= 0) {
    spec.full_x = spec.x;
    spec.full_y = spec.y;
    spec.full_width = spec.width;
    spec.full_height = spec.height;
  }
  spec.deep = false;
  detail::mark_roles(spec);

  const std::size_t n = std::size_t(spec.nchannels);
  const std::ptrdiff_t xs = std::ptrdiff_t(n * sizeof(float));
  std::vector<float> pixels(pixel_count(w) * n, 0.0f);
  for (std::size_t c = 0; c < n; ++c) {
    std::string from = spec.channelnames[c];
    if (from == "ZBack" && detail::index_of(have, from) < 0) from = "Z";
    if (detail::index_of(have, from) < 0 || pixels.empty()) continue;
    check(deepcut_flat_read(flat.get(), from.c_str(), pixels.data() + c, xs,
                            xs * std::ptrdiff_t(width(w))));
  }
  OIIO::ImageBuf out(spec);
  if (!pixels.empty() && !out.set_pixels(OIIO::get_roi(spec), OIIO::TypeDesc::FLOAT, pixels.data()))
    detail::fail("OpenImageIO refused the pixels: " + out.geterror());
  dst.swap(out);
}

namespace detail {

inline DeepcutOptions options(const DeepcutOptions* given, int nthreads) {
  DeepcutOptions o = given ? *given : default_options();
  if (nthreads > 0) o.threads = uint32_t(nthreads);
  return o;
}

/// Runs `body`, turning anything it throws into false and a message on `dst`.
template <class Body>
bool guarded(OIIO::ImageBuf& dst, const char* what, Body&& body) noexcept {
  try {
    body();
    return true;
  } catch (const std::bad_alloc&) {
    dst.errorfmt("deepcut::oiio::{}: out of memory", what);
  } catch (const std::exception& e) {
    dst.errorfmt("deepcut::oiio::{}: {}", what, e.what());
  } catch (...) {
    dst.errorfmt("deepcut::oiio::{}: unknown error", what);
  }
  return false;
}

/// `roi` (undefined: the union of every input's data window).
inline OIIO::ROI region(OIIO::ROI roi, OIIO::cspan<const OIIO::ImageBuf*> images) {
  if (roi.defined()) return roi;
  OIIO::ROI all;
  for (const OIIO::ImageBuf* b : images) {
    if (b) all = all.defined() ? OIIO::roi_union(all, b->roi()) : b->roi();
  }
  return all;
}

/// Each input restricted to `roi`; inputs that miss it are left out when `skip_empty`.
inline std::vector<Image> images(OIIO::cspan<const OIIO::ImageBuf*> bufs, const OIIO::ROI& roi,
                                 bool skip_empty) {
  std::vector<Image> out;
  for (const OIIO::ImageBuf* b : bufs) {
    if (!b) fail("an input ImageBuf is NULL");
    if (skip_empty && b->initialized() && b->deep()) {
      const OIIO::ROI r = OIIO::roi_intersection(roi, b->roi());
      if (r.width() <= 0 || r.height() <= 0) continue;
    }
    out.push_back(image(*b, roi));
  }
  if (out.empty()) fail("no input has a pixel in the ROI");
  return out;
}

/// `first` followed by `rest`.
inline std::vector<const OIIO::ImageBuf*> with(const OIIO::ImageBuf& first,
                                               OIIO::cspan<const OIIO::ImageBuf*> rest) {
  std::vector<const OIIO::ImageBuf*> all{&first};
  all.insert(all.end(), rest.begin(), rest.end());
  return all;
}

inline Images refs(const std::vector<Image>& v) { return Images(v.begin(), v.end()); }

inline OIIO::ImageSpec like(const OIIO::ImageBuf* first) {
  return first && first->initialized() ? first->spec() : OIIO::ImageSpec();
}

}  // namespace detail

/// ImageBufAlgo::flatten: `src` composited to a flat image of `src`'s channels and format. An
/// initialized flat `dst` with `src`'s channel count is written inside `roi` only.
inline bool flatten(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, OIIO::ROI roi = {},
                    int nthreads = 0) noexcept {
  return detail::guarded(dst, "flatten", [&] {
    const Image deep = image(src, roi);
    const DeepcutOptions o = detail::options(nullptr, nthreads);
    const Flat flat = deepcut::flatten(deep, o);
    OIIO::ImageSpec like = src.spec();
    like.deep = false;
    OIIO::ImageBuf result;
    to_imagebuf(result, flat, like, src.spec().format);
    if (dst.initialized() && !dst.deep() && dst.nchannels() == result.nchannels()) {
      // Written as float values over the windows' intersection.
      const OIIO::ROI where = OIIO::roi_intersection(result.roi(), dst.roi());
      if (where.npixels() == 0) return;
      std::vector<float> values(std::size_t(where.npixels()) * std::size_t(result.nchannels()));
      if (!result.get_pixels(where, OIIO::TypeDesc::FLOAT, values.data()) ||
          !dst.set_pixels(where, OIIO::TypeDesc::FLOAT, values.data()))
        detail::fail(dst.geterror());
    } else {
      dst.swap(result);
    }
  });
}

/// ImageBufAlgo::deep_merge: `A` and `B` merged exactly (volumes split where they overlap);
/// `occlusion_cull` drops what is entirely hidden, which changes nothing once flattened.
inline bool deep_merge(OIIO::ImageBuf& dst, const OIIO::ImageBuf& A, const OIIO::ImageBuf& B,
                       bool occlusion_cull = true, OIIO::ROI roi = {}, int nthreads = 0) noexcept {
  return detail::guarded(dst, "deep_merge", [&] {
    const OIIO::ImageBuf* in[2] = {&A, &B};
    const OIIO::ROI r = detail::region(roi, in);
    const std::vector<Image> images = detail::images(in, r, true);
    const DeepcutOptions o = detail::options(nullptr, nthreads);
    Image merged = deepcut::merge(detail::refs(images), o);
    if (occlusion_cull) merged = std::move(cull(merged, 1.0, o).image);
    to_imagebuf(dst, merged, detail::like(&A));
  });
}

/// ImageBufAlgo::deep_holdout, as a true cutout: what of `src` is seen with `holdout` in the
/// scene, unseen; a deep result that flattens to cutout().
inline bool deep_holdout(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src,
                         const OIIO::ImageBuf& holdout, OIIO::ROI roi = {},
                         int nthreads = 0) noexcept {
  return detail::guarded(dst, "deep_holdout", [&] {
    const OIIO::ImageBuf* s[1] = {&src};
    const OIIO::ImageBuf* h[1] = {&holdout};
    const OIIO::ROI r = detail::region(roi, s);
    const Image element = image(src, r);
    const OIIO::ROI hr = OIIO::roi_intersection(r, holdout.roi());
    std::vector<Image> holdouts;
    if (!holdout.initialized() || !holdout.deep() || (hr.width() > 0 && hr.height() > 0))
      holdouts = detail::images(h, r, false);
    const DeepcutOptions o = detail::options(nullptr, nthreads);
    to_imagebuf(dst, deepcut::cutout_deep(element, detail::refs(holdouts), o), src.spec());
  });
}

/// ImageBufAlgo's value-returning forms: the result, or an ImageBuf whose has_error() and
/// geterror() say why.
inline OIIO::ImageBuf flatten(const OIIO::ImageBuf& src, OIIO::ROI roi = {}, int nthreads = 0) {
  OIIO::ImageBuf dst;
  flatten(dst, src, roi, nthreads);
  return dst;
}

inline OIIO::ImageBuf deep_merge(const OIIO::ImageBuf& A, const OIIO::ImageBuf& B,
                                 bool occlusion_cull = true, OIIO::ROI roi = {},
                                 int nthreads = 0) {
  OIIO::ImageBuf dst;
  deep_merge(dst, A, B, occlusion_cull, roi, nthreads);
  return dst;
}

inline OIIO::ImageBuf deep_holdout(const OIIO::ImageBuf& src, const OIIO::ImageBuf& holdout,
                                   OIIO::ROI roi = {}, int nthreads = 0) {
  OIIO::ImageBuf dst;
  deep_holdout(dst, src, holdout, roi, nthreads);
  return dst;
}

/// Every input merged into one deep image (`opts` NULL: the defaults).
inline bool merge(OIIO::ImageBuf& dst, OIIO::cspan<const OIIO::ImageBuf*> images,
                  const DeepcutOptions* opts = nullptr, OIIO::ROI roi = {},
                  int nthreads = 0) noexcept {
  return detail::guarded(dst, "merge", [&] {
    const OIIO::ROI r = detail::region(roi, images);
    const std::vector<Image> in = detail::images(images, r, true);
    const DeepcutOptions o = detail::options(opts, nthreads);
    to_imagebuf(dst, deepcut::merge(detail::refs(in), o),
                detail::like(images.empty() ? nullptr : images[0]));
  });
}

/// Every input merged and flattened in one pass: the image `merge` then `flatten` give,
/// without the deep intermediate. Flat channels: colours, A, coloured alphas, Z, as FLOAT.
inline bool merge_flat(OIIO::ImageBuf& dst, OIIO::cspan<const OIIO::ImageBuf*> images,
                       const DeepcutOptions* opts = nullptr, OIIO::ROI roi = {},
                       int nthreads = 0) noexcept {
  return detail::guarded(dst, "merge_flat", [&] {
    const OIIO::ROI r = detail::region(roi, images);
    const std::vector<Image> in = detail::images(images, r, true);
    const DeepcutOptions o = detail::options(opts, nthreads);
    OIIO::ImageSpec like = detail::like(images.empty() ? nullptr : images[0]);
    like.channelnames.clear();
    like.deep = false;
    to_imagebuf(dst, deepcut::merge_flat(detail::refs(in), o), like);
  });
}

/// What of `src` is seen with `holdouts` in the scene, unseen, flattened (channels as
/// merge_flat).
inline bool cutout(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src,
                   OIIO::cspan<const OIIO::ImageBuf*> holdouts,
                   const DeepcutOptions* opts = nullptr, OIIO::ROI roi = {},
                   int nthreads = 0) noexcept {
  return detail::guarded(dst, "cutout", [&] {
    const OIIO::ROI r = detail::region(roi, detail::with(src, holdouts));
    const Image element = image(src, r);
    std::vector<Image> h;
    if (!holdouts.empty()) h = detail::images(holdouts, r, true);
    const DeepcutOptions o = detail::options(opts, nthreads);
    OIIO::ImageSpec like = src.spec();
    like.channelnames.clear();
    like.deep = false;
    to_imagebuf(dst, deepcut::cutout(element, detail::refs(h), o), like);
  });
}

/// The cutout as a deep image (deep_holdout with any number of holdouts).
inline bool cutout_deep(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src,
                        OIIO::cspan<const OIIO::ImageBuf*> holdouts,
                        const DeepcutOptions* opts = nullptr, OIIO::ROI roi = {},
                        int nthreads = 0) noexcept {
  return detail::guarded(dst, "cutout_deep", [&] {
    const OIIO::ROI r = detail::region(roi, detail::with(src, holdouts));
    const Image element = image(src, r);
    std::vector<Image> h;
    if (!holdouts.empty()) h = detail::images(holdouts, r, true);
    const DeepcutOptions o = detail::options(opts, nthreads);
    to_imagebuf(dst, deepcut::cutout_deep(element, detail::refs(h), o), src.spec());
  });
}

namespace detail {

/// `dst`'s own pixels as a deepcut target: its data window, FLOAT or HALF values at its
/// strides, its channels by name (ZBack takes Z, as flatten() writes it).
inline FlatTarget target_of(OIIO::ImageBuf& dst, bool keep_empty) {
  const OIIO::ImageSpec& spec = dst.spec();
  if (dst.deep()) fail("dst is deep: a flat result goes into a flat ImageBuf");
  if (spec.depth > 1) fail("dst is a volume image (spec.depth > 1)");
  const OIIO::TypeDesc format = dst.pixeltype();
  for (const OIIO::TypeDesc& f : spec.channelformats) {
    if (f != format) fail("dst's channels differ in type; deepcut writes one of float or half");
  }
  FlatTarget t;
  if (format == OIIO::TypeDesc::FLOAT) {
    t.type = DEEPCUT_TYPE_FLOAT;
  } else if (format == OIIO::TypeDesc::HALF) {
    t.type = DEEPCUT_TYPE_HALF;
  } else {
    fail(std::string("dst holds ") + format.c_str() + " pixels; deepcut writes float or half");
  }
  t.data = dst.localpixels();
  if (!t.data) fail("dst holds no pixels in memory (backed by an ImageCache?)");
  t.window = window_of(dst.roi());
  t.x_stride = std::ptrdiff_t(dst.pixel_stride());
  t.y_stride = std::ptrdiff_t(dst.scanline_stride());
  for (int c = 0; c < spec.nchannels; ++c) {
    const std::string& name = spec.channelnames[std::size_t(c)];
    t.channels.push_back(name == "ZBack" ? "Z" : name);
    t.offsets.push_back(std::ptrdiff_t(c) * std::ptrdiff_t(format.size()));
  }
  t.keep_empty = keep_empty;
  return t;
}

/// Makes `dst` a flat image over `roi` like `like` (its metadata and display window) with
/// `channels` of `format` (FLOAT unless HALF), its pixels allocated in memory.
inline void allocate(OIIO::ImageBuf& dst, OIIO::ImageSpec like, const OIIO::ROI& roi,
                     const std::vector<std::string>& channels, OIIO::TypeDesc format) {
  like.deep = false;
  like.x = roi.xbegin;
  like.y = roi.ybegin;
  like.z = 0;
  like.width = roi.width();
  like.height = roi.height();
  like.depth = 1;
  if (like.full_width <= 0 || like.full_height <= 0) {
    like.full_x = like.x;
    like.full_y = like.y;
    like.full_width = like.width;
    like.full_height = like.height;
  }
  like.channelnames = channels;
  like.nchannels = int(channels.size());
  like.channelformats.clear();
  like.format = format == OIIO::TypeDesc::HALF ? OIIO::TypeDesc(OIIO::TypeDesc::HALF)
                                               : OIIO::TypeDesc(OIIO::TypeDesc::FLOAT);
  mark_roles(like);
  dst.reset(like);
  if (!dst.localpixels()) fail("OpenImageIO allocated no pixels: " + dst.geterror());
}

}  // namespace detail

/// ImageBufAlgo::flatten(dst, src) writing straight into `dst`'s own pixels: every pixel of
/// dst's data window gets the values flatten() gives there, by channel name (ZBack takes Z; a
/// channel the result lacks, an id among them, is 0), as float or half (rounded to nearest
/// even) at dst's strides, with no intermediate image. An uninitialized dst is first made like
/// src (its channels and format, flat) over src's data window. With `keep_empty`, pixels where
/// src has no sample are left as dst had them (a cleared or reused frame), so a sparse image
/// writes only where it has samples. dst may be larger than src, smaller or elsewhere; it must
/// hold FLOAT or HALF pixels in memory. Returns false with the message in dst.geterror().
inline bool flatten_into(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, bool keep_empty = false,
                         const DeepcutOptions* opts = nullptr, int nthreads = 0) noexcept {
  return detail::guarded(dst, "flatten_into", [&] {
    const Image deep = image(src);
    if (!dst.initialized()) {
      detail::allocate(dst, src.spec(), src.roi(), src.spec().channelnames, src.spec().format);
      keep_empty = false;
    }
    deepcut::flatten_into(deep, detail::target_of(dst, keep_empty),
                          detail::options(opts, nthreads));
  });
}

/// merge_flat() into `dst`'s own pixels, as flatten_into() writes them; an uninitialized dst
/// is made over the inputs' data windows with the composite's channels as FLOAT.
inline bool merge_flat_into(OIIO::ImageBuf& dst, OIIO::cspan<const OIIO::ImageBuf*> images,
                            bool keep_empty = false, const DeepcutOptions* opts = nullptr,
                            int nthreads = 0) noexcept {
  return detail::guarded(dst, "merge_flat_into", [&] {
    const OIIO::ROI r = detail::region({}, images);
    const std::vector<Image> in = detail::images(images, r, true);
    const Images refs = detail::refs(in);
    if (!dst.initialized()) {
      std::vector<Input> parts;
      for (const Image& i : in) parts.push_back(Input{i, DEEPCUT_PART_ELEMENT});
      detail::allocate(dst, detail::like(images.empty() ? nullptr : images[0]), r,
                       composite_channels(parts), OIIO::TypeDesc::FLOAT);
      keep_empty = false;
    }
    deepcut::merge_flat_into(refs, detail::target_of(dst, keep_empty),
                             detail::options(opts, nthreads));
  });
}

/// cutout() into `dst`'s own pixels, as flatten_into() writes them; an uninitialized dst is
/// made over the inputs' data windows with the composite's channels as FLOAT.
inline bool cutout_into(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src,
                        OIIO::cspan<const OIIO::ImageBuf*> holdouts, bool keep_empty = false,
                        const DeepcutOptions* opts = nullptr, int nthreads = 0) noexcept {
  return detail::guarded(dst, "cutout_into", [&] {
    const OIIO::ROI r = detail::region({}, detail::with(src, holdouts));
    const Image element = image(src, r);
    std::vector<Image> h;
    if (!holdouts.empty()) h = detail::images(holdouts, r, true);
    if (!dst.initialized()) {
      std::vector<Input> parts{Input{element, DEEPCUT_PART_ELEMENT}};
      for (const Image& i : h) parts.push_back(Input{i, DEEPCUT_PART_HOLDOUT});
      detail::allocate(dst, src.spec(), r, composite_channels(parts), OIIO::TypeDesc::FLOAT);
      keep_empty = false;
    }
    deepcut::cutout_into(element, detail::refs(h), detail::target_of(dst, keep_empty),
                         detail::options(opts, nthreads));
  });
}

}  // namespace oiio
}  // namespace deepcut

#endif /* DEEPCUT_OIIO_HPP */
