/* deepcut: a thin header-only C++17 wrapper over deepcut.h.
 *
 * - deepcut::Image, deepcut::Flat, deepcut::ShadowMap, deepcut::Reader, deepcut::DeepWriter,
 *   deepcut::FlatWriter and deepcut::Manifest own a handle (move-only, freed on destruction);
 * - every failing call throws deepcut::Error, carrying the DeepcutStatus and the text of
 *   deepcut_last_error();
 * - the operations are free functions taking images by reference and DeepcutOptions by
 *   value (deepcut::default_options());
 * - channels read back into std::vector, or flat results go straight into the caller's own
 *   pixels (flatten_into and friends, over a FlatTarget);
 * - deepcut::files holds the file calls (paths in, paths out, by blocks of rows), each taking
 *   DeepcutFileOptions (deepcut::files::default_options()) and an optional progress callback.
 * Everything else (descriptors, enums, options) is the C API itself. */

#ifndef DEEPCUT_HPP
#define DEEPCUT_HPP

#include "deepcut.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace deepcut {

/// A failed deepcut call: its status and the library's message.
class Error : public std::runtime_error {
 public:
  Error(DeepcutStatus status, const std::string& message)
      : std::runtime_error(std::string(deepcut_status_name(static_cast<uint32_t>(status))) + ": " +
                           message),
        status_(status),
        message_(message) {}

  DeepcutStatus status() const noexcept { return status_; }
  /// deepcut_last_error() at the time of the failure.
  const std::string& message() const noexcept { return message_; }

 private:
  DeepcutStatus status_;
  std::string message_;
};

/// Throws deepcut::Error unless `status` is DEEPCUT_STATUS_OK.
inline void check(DeepcutStatus status) {
  if (status != DEEPCUT_STATUS_OK) throw Error(status, deepcut_last_error());
}

inline std::string version() { return deepcut_version(); }

inline DeepcutOptions default_options() {
  DeepcutOptions o{};
  check(deepcut_options_default(&o));
  return o;
}

/// Sets the process-wide limit on one allocation; returns the previous limit.
inline uint64_t set_memory_limit(uint64_t bytes) {
  uint64_t previous = 0;
  check(deepcut_set_memory_limit(bytes, &previous));
  return previous;
}

inline std::size_t width(const DeepcutWindow& w) {
  return w.x_max < w.x_min ? 0 : static_cast<std::size_t>(int64_t(w.x_max) - w.x_min + 1);
}
inline std::size_t height(const DeepcutWindow& w) {
  return w.y_max < w.y_min ? 0 : static_cast<std::size_t>(int64_t(w.y_max) - w.y_min + 1);
}
inline std::size_t pixel_count(const DeepcutWindow& w) { return width(w) * height(w); }

/// A channel whose samples are `data + i * sample_stride` (i over every sample of the image,
/// in pixel order): OpenImageIO DeepData, or one flat array per channel.
inline DeepcutChannel contiguous_channel(const char* name, DeepcutSampleType type,
                                         const void* data, std::ptrdiff_t sample_stride = 0) {
  DeepcutChannel c{};
  c.name = name;
  c.sample_type = type;
  c.layout = DEEPCUT_LAYOUT_CONTIGUOUS;
  c.data = data;
  c.sample_stride = sample_stride;
  return c;
}

/// A channel given by one pointer per pixel (OpenEXR DeepFrameBuffer); 0 strides mean a
/// tightly packed row-major table and tightly packed samples.
inline DeepcutChannel per_pixel_channel(const char* name, DeepcutSampleType type,
                                        const void* const* pixel_pointers,
                                        std::ptrdiff_t sample_stride = 0,
                                        std::ptrdiff_t pointer_x_stride = 0,
                                        std::ptrdiff_t pointer_y_stride = 0) {
  DeepcutChannel c{};
  c.name = name;
  c.sample_type = type;
  c.layout = DEEPCUT_LAYOUT_PER_PIXEL;
  c.sample_stride = sample_stride;
  c.pixel_pointers = pixel_pointers;
  c.pointer_x_stride = pointer_x_stride;
  c.pointer_y_stride = pointer_y_stride;
  return c;
}

namespace detail {

/// Owns one handle; move-only.
template <class T, void (*Free)(T*)>
class Handle {
 public:
  Handle() noexcept = default;
  explicit Handle(T* p) noexcept : p_(p) {}
  Handle(Handle&& o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      Free(p_);
      p_ = std::exchange(o.p_, nullptr);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { Free(p_); }

  T* get() const noexcept { return p_; }
  T* release() noexcept { return std::exchange(p_, nullptr); }
  explicit operator bool() const noexcept { return p_ != nullptr; }

 private:
  T* p_ = nullptr;
};

}  // namespace detail

/// A flat image (the result of flatten, merge_flat, cutout, composite).
class Flat : public detail::Handle<DeepcutFlat, deepcut_flat_free> {
 public:
  using Handle::Handle;

  DeepcutWindow window() const {
    DeepcutWindow w{};
    check(deepcut_flat_window(get(), &w));
    return w;
  }

  std::vector<std::string> channel_names() const {
    std::size_t n = 0;
    check(deepcut_flat_channel_count(get(), &n));
    std::vector<std::string> names;
    for (std::size_t i = 0; i < n; ++i) {
      const char* name = nullptr;
      check(deepcut_flat_channel_name(get(), i, &name));
      names.emplace_back(name);
    }
    return names;
  }

  /// Channel `name`, row-major over the window.
  std::vector<float> read(const std::string& name) const {
    std::vector<float> v(pixel_count(window()));
    check(deepcut_flat_read(get(), name.c_str(), v.data(), 0, 0));
    return v;
  }

  /// The id (UINT) channels: per pixel, the id of the front-most visible sample, 0 where
  /// nothing is seen. They are not among channel_names().
  std::vector<std::string> id_names() const {
    std::size_t n = 0;
    check(deepcut_flat_id_count(get(), &n));
    std::vector<std::string> names;
    for (std::size_t i = 0; i < n; ++i) {
      const char* name = nullptr;
      check(deepcut_flat_id_name(get(), i, &name));
      names.emplace_back(name);
    }
    return names;
  }

  /// Id channel `name`, row-major over the window.
  std::vector<std::uint32_t> read_ids(const std::string& name) const {
    std::vector<std::uint32_t> v(pixel_count(window()));
    check(deepcut_flat_read_ids(get(), name.c_str(), v.data(), 0, 0));
    return v;
  }
};

/// A channel's name and stored type.
struct ChannelInfo {
  std::string name;
  DeepcutSampleType type;
};

/// A deep image.
class Image : public detail::Handle<DeepcutImage, deepcut_image_free> {
 public:
  using Handle::Handle;

  /// Copies the caller's buffers described by `desc`; `report` (may be NULL) receives what
  /// DEEPCUT_VALUES_SANITISE repaired.
  static Image create(const DeepcutImageDesc& desc, DeepcutReport* report = nullptr) {
    DeepcutImage* p = nullptr;
    check(deepcut_image_new(&desc, report, &p));
    return Image(p);
  }

  DeepcutWindow window() const {
    DeepcutWindow w{};
    check(deepcut_image_window(get(), &w));
    return w;
  }

  /// The model the image records (a DeepcutModel; DEEPCUT_MODEL_NONE when none).
  uint32_t volume_model() const {
    uint32_t m = DEEPCUT_MODEL_NONE;
    check(deepcut_image_volume_model(get(), &m));
    return m;
  }

  /// Records the model its volumes are read with, whatever an operation's options say.
  void set_volume_model(uint32_t model) { check(deepcut_image_set_volume_model(get(), model)); }

  uint64_t total_samples() const {
    uint64_t n = 0;
    check(deepcut_image_total_samples(get(), &n));
    return n;
  }

  /// Per-pixel sample counts, row-major over the window.
  std::vector<uint32_t> sample_counts() const {
    std::vector<uint32_t> v(pixel_count(window()));
    check(deepcut_image_sample_counts(get(), v.data(), v.size()));
    return v;
  }

  std::vector<ChannelInfo> channels() const {
    std::size_t n = 0;
    check(deepcut_image_channel_count(get(), &n));
    std::vector<ChannelInfo> out;
    for (std::size_t i = 0; i < n; ++i) {
      const char* name = nullptr;
      uint32_t type = 0;
      check(deepcut_image_channel_info(get(), i, &name, &type));
      out.push_back({name, static_cast<DeepcutSampleType>(type)});
    }
    return out;
  }

  /// Every sample of channel `name` in pixel order, as float (float and half channels).
  std::vector<float> read_float(const std::string& name) const {
    return read<float>(name, DEEPCUT_TYPE_FLOAT);
  }
  /// As read_float, rounded to half (IEEE bits).
  std::vector<uint16_t> read_half(const std::string& name) const {
    return read<uint16_t>(name, DEEPCUT_TYPE_HALF);
  }
  /// Every sample of a UINT channel.
  std::vector<uint32_t> read_uint(const std::string& name) const {
    return read<uint32_t>(name, DEEPCUT_TYPE_UINT);
  }

 private:
  template <class T>
  std::vector<T> read(const std::string& name, DeepcutSampleType type) const {
    std::vector<T> v(static_cast<std::size_t>(total_samples()));
    DeepcutChannel c = contiguous_channel(name.c_str(), type, v.data(), sizeof(T));
    check(deepcut_image_read(get(), &c, 1));
    return v;
  }
};

/// Images passed to an operation, borrowed for the call: `merge({a, b, c})`.
using Images = std::vector<std::reference_wrapper<const Image>>;

/// One input of a general composite: an image and its DeepcutPart.
struct Input {
  std::reference_wrapper<const Image> image;
  DeepcutPart part;
};

namespace detail {
inline std::vector<const DeepcutImage*> handles(const Images& images) {
  std::vector<const DeepcutImage*> h;
  h.reserve(images.size());
  for (const Image& i : images) h.push_back(i.get());
  return h;
}
}  // namespace detail

inline Flat flatten(const Image& image, const DeepcutOptions& opts = default_options()) {
  DeepcutFlat* out = nullptr;
  check(deepcut_flatten(image.get(), &opts, &out));
  return Flat(out);
}

inline Image merge(const Images& images, const DeepcutOptions& opts = default_options()) {
  auto h = detail::handles(images);
  DeepcutImage* out = nullptr;
  check(deepcut_merge(h.data(), h.size(), &opts, &out));
  return Image(out);
}

inline Flat merge_flat(const Images& images, const DeepcutOptions& opts = default_options()) {
  auto h = detail::handles(images);
  DeepcutFlat* out = nullptr;
  check(deepcut_merge_flat(h.data(), h.size(), &opts, &out));
  return Flat(out);
}

/// What of `image` is seen with `holdouts` in the scene, unseen (flat).
inline Flat cutout(const Image& image, const Images& holdouts,
                   const DeepcutOptions& opts = default_options()) {
  auto h = detail::handles(holdouts);
  DeepcutFlat* out = nullptr;
  check(deepcut_cutout(image.get(), h.data(), h.size(), &opts, &out));
  return Flat(out);
}

/// The cutout as a deep image; it flattens to cutout().
inline Image cutout_deep(const Image& image, const Images& holdouts,
                         const DeepcutOptions& opts = default_options()) {
  auto h = detail::handles(holdouts);
  DeepcutImage* out = nullptr;
  check(deepcut_cutout_deep(image.get(), h.data(), h.size(), &opts, &out));
  return Image(out);
}

inline Image tidy(const Image& image, const DeepcutOptions& opts = default_options()) {
  DeepcutImage* out = nullptr;
  check(deepcut_tidy(image.get(), &opts, &out));
  return Image(out);
}

/// Inclusive id ranges for select(): {first, last} pairs.
using IdRanges = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

namespace detail {
inline std::vector<std::uint32_t> flat_ranges(const IdRanges& ids) {
  std::vector<std::uint32_t> v;
  v.reserve(ids.size() * 2);
  for (const auto& r : ids) {
    v.push_back(r.first);
    v.push_back(r.second);
  }
  return v;
}
}  // namespace detail

/// The flat matte of the objects whose `channel` id is in `ids`: their samples cut out by
/// every other sample and by `holdouts` (deepcut_select).
inline Flat select(const Image& image, const std::string& channel, const IdRanges& ids,
                   const Images& holdouts = {}, const DeepcutOptions& opts = default_options()) {
  const std::vector<std::uint32_t> r = detail::flat_ranges(ids);
  const std::vector<const DeepcutImage*> h = handles(holdouts);
  DeepcutFlat* out = nullptr;
  check(deepcut_select(image.get(), channel.c_str(), r.data(), ids.size(), h.data(), h.size(),
                       &opts, &out));
  return Flat(out);
}

/// select() as a deep image (deepcut_select_deep).
inline Image select_deep(const Image& image, const std::string& channel, const IdRanges& ids,
                         const Images& holdouts = {},
                         const DeepcutOptions& opts = default_options()) {
  const std::vector<std::uint32_t> r = detail::flat_ranges(ids);
  const std::vector<const DeepcutImage*> h = handles(holdouts);
  DeepcutImage* out = nullptr;
  check(deepcut_select_deep(image.get(), channel.c_str(), r.data(), ids.size(), h.data(),
                            h.size(), &opts, &out));
  return Image(out);
}

/// What lies in [near, far) (deepcut_slice).
inline Image slice(const Image& image, float near, float far,
                   const DeepcutOptions& opts = default_options()) {
  DeepcutImage* out = nullptr;
  check(deepcut_slice(image.get(), near, far, &opts, &out));
  return Image(out);
}

/// `image` over the data window `window`, smaller, larger or elsewhere (deepcut_crop).
inline Image crop(const Image& image, const DeepcutWindow& window) {
  DeepcutImage* out = nullptr;
  check(deepcut_crop(image.get(), &window, &out));
  return Image(out);
}

/// `flat` over the data window `window`; new pixels are empty (deepcut_flat_crop).
inline Flat crop(const Flat& flat, const DeepcutWindow& window) {
  DeepcutFlat* out = nullptr;
  check(deepcut_flat_crop(flat.get(), &window, &out));
  return Flat(out);
}

/// A flat image from interleaved values, `names.size()` floats per pixel (deepcut_flat_new).
inline Flat flat_image(const DeepcutWindow& window, const std::vector<std::string>& names,
                       const std::vector<float>& data) {
  std::vector<const char*> n;
  for (const std::string& s : names) n.push_back(s.c_str());
  if (data.size() != pixel_count(window) * names.size())
    throw Error(DEEPCUT_STATUS_INVALID_ARGUMENT, "data do not fit the window and channels");
  DeepcutFlat* out = nullptr;
  check(deepcut_flat_new(&window, n.data(), n.size(), data.data(), &out));
  return Flat(out);
}

/// `deep` given the colour of `flat`, so that it flattens to it (deepcut_recolour).
inline Image recolour(const Image& deep, const Flat& flat, bool match_alpha = false,
                      const DeepcutOptions& opts = default_options(),
                      uint64_t* unmatched = nullptr) {
  DeepcutImage* out = nullptr;
  check(deepcut_recolour(deep.get(), flat.get(), match_alpha ? 1 : 0, &opts, &out, unmatched));
  return Image(out);
}

/// `image` resized to width x height with a DeepcutFilter (deepcut_resize).
inline Image resize(const Image& image, uint32_t width, uint32_t height,
                    uint32_t filter = DEEPCUT_FILTER_TRIANGLE,
                    const DeepcutOptions& opts = default_options()) {
  DeepcutImage* out = nullptr;
  check(deepcut_resize(image.get(), width, height, filter, &opts, &out));
  return Image(out);
}

/// resize() with a filter of negative lobes clamped at 0; `max_error`, when given, receives
/// the largest flattened difference from the true filter (deepcut_resize_with_error).
inline Image resize_with_error(const Image& image, uint32_t width, uint32_t height,
                               uint32_t filter, double* max_error,
                               const DeepcutOptions& opts = default_options()) {
  DeepcutImage* out = nullptr;
  check(deepcut_resize_with_error(image.get(), width, height, filter, &opts, &out, max_error));
  return Image(out);
}

/// Samples and volume samples per pixel: UINT channels "samples" and "volumes".
inline Flat sample_counts(const Image& image) {
  DeepcutFlat* out = nullptr;
  check(deepcut_sample_counts(image.get(), &out));
  return Flat(out);
}

/// Error-bounded compression (deepcut_compress): the result is to be read with the LINEAR
/// model; `report`, when given, receives the samples in and out and the verified error.
inline Image compress(const Image& image, double tolerance,
                      const DeepcutOptions& opts = default_options(),
                      DeepcutReduction* report = nullptr) {
  DeepcutImage* out = nullptr;
  check(deepcut_compress(image.get(), &opts, tolerance, &out, report));
  return Image(out);
}

namespace detail {
inline void split(const std::vector<Input>& inputs, std::vector<const DeepcutImage*>& h,
                  std::vector<uint32_t>& parts) {
  for (const Input& i : inputs) {
    h.push_back(i.image.get().get());
    parts.push_back(static_cast<uint32_t>(i.part));
  }
}
}  // namespace detail

inline Flat composite(const std::vector<Input>& inputs,
                      const DeepcutOptions& opts = default_options()) {
  std::vector<const DeepcutImage*> h;
  std::vector<uint32_t> parts;
  detail::split(inputs, h, parts);
  DeepcutFlat* out = nullptr;
  check(deepcut_composite(h.data(), parts.data(), h.size(), &opts, &out));
  return Flat(out);
}

inline Image composite_deep(const std::vector<Input>& inputs,
                            const DeepcutOptions& opts = default_options()) {
  std::vector<const DeepcutImage*> h;
  std::vector<uint32_t> parts;
  detail::split(inputs, h, parts);
  DeepcutImage* out = nullptr;
  check(deepcut_composite_deep(h.data(), parts.data(), h.size(), &opts, &out));
  return Image(out);
}

/// The caller's own flat buffer for flatten_into and friends (a DeepcutFlatTarget whose
/// channel names and offsets it holds): channel k of pixel (x, y) of `window` is the float or
/// half at byte `data + (x - x_min) * x_stride + (y - y_min) * y_stride + offsets[k]`. 0
/// strides: `channels.size()` values per pixel, packed; no offsets: side by side in the
/// channels' order. A channel the composite lacks is written 0; with `keep_empty`, pixels no
/// input has a sample in are left as they are.
struct FlatTarget {
  DeepcutWindow window{};
  void* data = nullptr;
  DeepcutSampleType type = DEEPCUT_TYPE_FLOAT;
  std::vector<std::string> channels;
  std::ptrdiff_t x_stride = 0;
  std::ptrdiff_t y_stride = 0;
  std::vector<std::ptrdiff_t> offsets;
  bool keep_empty = false;
};

/// Every channel of the general composite of `inputs`, in its order, without compositing.
inline std::vector<std::string> composite_channels(const std::vector<Input>& inputs) {
  std::vector<const DeepcutImage*> h;
  std::vector<uint32_t> parts;
  detail::split(inputs, h, parts);
  DeepcutFlat* out = nullptr;
  check(deepcut_composite_channels(h.data(), parts.data(), h.size(), &out));
  return Flat(out).channel_names();
}

namespace detail {
/// Calls `into(const DeepcutFlatTarget*)` with `t` as the C ABI takes it.
template <class Into>
void with_target(const FlatTarget& t, Into&& into) {
  if (!t.offsets.empty() && t.offsets.size() != t.channels.size())
    throw Error(DEEPCUT_STATUS_INVALID_ARGUMENT, "one offset per channel, or none");
  std::vector<const char*> names;
  names.reserve(t.channels.size());
  for (const std::string& n : t.channels) names.push_back(n.c_str());
  DeepcutFlatTarget c{};
  c.window = t.window;
  c.data = t.data;
  c.sample_type = static_cast<uint32_t>(t.type);
  c.x_stride = t.x_stride;
  c.y_stride = t.y_stride;
  c.channel_names = names.data();
  c.channel_offsets = t.offsets.empty() ? nullptr : t.offsets.data();
  c.channel_count = names.size();
  c.keep_empty = t.keep_empty ? 1 : 0;
  check(into(&c));
}
}  // namespace detail

/// Flattens `image` into the caller's buffer: every pixel of the target's window gets the
/// values flatten() gives there (deepcut_flatten_into).
inline void flatten_into(const Image& image, const FlatTarget& target,
                         const DeepcutOptions& opts = default_options()) {
  detail::with_target(target, [&](const DeepcutFlatTarget* t) {
    return deepcut_flatten_into(image.get(), &opts, t);
  });
}

/// merge_flat() into the caller's buffer (deepcut_merge_flat_into).
inline void merge_flat_into(const Images& images, const FlatTarget& target,
                            const DeepcutOptions& opts = default_options()) {
  auto h = detail::handles(images);
  detail::with_target(target, [&](const DeepcutFlatTarget* t) {
    return deepcut_merge_flat_into(h.data(), h.size(), &opts, t);
  });
}

/// cutout() into the caller's buffer (deepcut_cutout_into).
inline void cutout_into(const Image& image, const Images& holdouts, const FlatTarget& target,
                        const DeepcutOptions& opts = default_options()) {
  auto h = detail::handles(holdouts);
  detail::with_target(target, [&](const DeepcutFlatTarget* t) {
    return deepcut_cutout_into(image.get(), h.data(), h.size(), &opts, t);
  });
}

/// composite() into the caller's buffer (deepcut_composite_into).
inline void composite_into(const std::vector<Input>& inputs, const FlatTarget& target,
                           const DeepcutOptions& opts = default_options()) {
  std::vector<const DeepcutImage*> h;
  std::vector<uint32_t> parts;
  detail::split(inputs, h, parts);
  detail::with_target(target, [&](const DeepcutFlatTarget* t) {
    return deepcut_composite_into(h.data(), parts.data(), h.size(), &opts, t);
  });
}

/// An approximated image beside what it saved and the error it introduced.
struct Reduced {
  Image image;
  DeepcutReduction report;
};

/// Drops every sample entirely behind the depth where alpha reaches `alpha_threshold`.
inline Reduced cull(const Image& image, double alpha_threshold,
                    const DeepcutOptions& opts = default_options()) {
  DeepcutImage* out = nullptr;
  DeepcutReduction r{};
  check(deepcut_cull(image.get(), &opts, alpha_threshold, &out, &r));
  return Reduced{Image(out), r};
}

/// Drops every sample whose alpha is below `alpha_threshold` in every lane.
inline Reduced drop_transparent(const Image& image, double alpha_threshold,
                                const DeepcutOptions& opts = default_options()) {
  DeepcutImage* out = nullptr;
  DeepcutReduction r{};
  check(deepcut_drop_transparent(image.get(), &opts, alpha_threshold, &out, &r));
  return Reduced{Image(out), r};
}

/// Combines runs of near-coincident point samples into their exact composite.
inline Reduced consolidate(const Image& image, double depth_tolerance, double alpha_tolerance,
                           const DeepcutOptions& opts = default_options()) {
  DeepcutImage* out = nullptr;
  DeepcutReduction r{};
  check(deepcut_consolidate(image.get(), &opts, depth_tolerance, alpha_tolerance, &out, &r));
  return Reduced{Image(out), r};
}

/// A deep shadow map: transmittance at (x, y, z) through what a light sees.
class ShadowMap : public detail::Handle<DeepcutShadowMap, deepcut_shadow_free> {
 public:
  using Handle::Handle;
  using Rgb = std::array<double, 3>;

  /// The visibility of a deep image, tidied; `opts.model` is how lookups read volumes.
  static ShadowMap from_image(const Image& image, const DeepcutOptions& opts = default_options()) {
    DeepcutShadowMap* p = nullptr;
    check(deepcut_shadow_from_image(image.get(), &opts, &p));
    return ShadowMap(p);
  }

  /// A map read back from a file, as it is (pass the model it was made with).
  static ShadowMap from_visibility(const Image& image,
                                   const DeepcutOptions& opts = default_options()) {
    DeepcutShadowMap* p = nullptr;
    check(deepcut_shadow_from_visibility(image.get(), &opts, &p));
    return ShadowMap(p);
  }

  /// Every fragment a recording compositor was fed, at subpixel resolution.
  static ShadowMap from_compositor(const DeepcutCompositor* compositor,
                                   const DeepcutOptions& opts = default_options()) {
    DeepcutShadowMap* p = nullptr;
    check(deepcut_shadow_from_compositor(compositor, &opts, &p));
    return ShadowMap(p);
  }

  /// Transmittances multiply.
  static ShadowMap merge(const std::vector<std::reference_wrapper<const ShadowMap>>& maps,
                         const DeepcutOptions& opts = default_options()) {
    std::vector<const DeepcutShadowMap*> h;
    h.reserve(maps.size());
    for (const ShadowMap& m : maps) h.push_back(m.get());
    DeepcutShadowMap* p = nullptr;
    check(deepcut_shadow_merge(h.data(), h.size(), &opts, &p));
    return ShadowMap(p);
  }

  /// Fewer samples, transmittance within `tolerance`; read with the linear model.
  ShadowMap compress(double tolerance, DeepcutReduction* report = nullptr) const {
    DeepcutShadowMap* p = nullptr;
    check(deepcut_shadow_compress(get(), tolerance, &p, report));
    return ShadowMap(p);
  }

  Rgb transmittance(int32_t x, int32_t y, float z) const {
    Rgb t{};
    check(deepcut_shadow_transmittance(get(), x, y, z, t.data()));
    return t;
  }

  /// Bilinear between pixel centres; pixel (x, y) covers [x, x+1) x [y, y+1).
  Rgb filtered(double u, double v, float z) const {
    Rgb t{};
    check(deepcut_shadow_filtered(get(), u, v, z, t.data()));
    return t;
  }

  /// Many lookups at once, in parallel.
  std::vector<Rgb> lookup_many(const std::vector<int32_t>& x, const std::vector<int32_t>& y,
                               const std::vector<float>& z) const {
    if (x.size() != y.size() || x.size() != z.size())
      throw Error(DEEPCUT_STATUS_INVALID_ARGUMENT, "x, y and z differ in length");
    std::vector<Rgb> out(x.size());
    check(deepcut_shadow_lookup_many(get(), x.data(), y.data(), z.data(), x.size(),
                                     out.empty() ? nullptr : out[0].data()));
    return out;
  }

  /// A copy of the visibility, e.g. to write as a deep EXR.
  Image image() const {
    DeepcutImage* p = nullptr;
    check(deepcut_shadow_image(get(), &p));
    return Image(p);
  }

  DeepcutWindow window() const {
    DeepcutWindow w{};
    check(deepcut_shadow_window(get(), &w));
    return w;
  }
};

/// An open deep part of a file, read a block of rows at a time: for frames larger than memory.
class Reader : public detail::Handle<DeepcutReader, deepcut_reader_free> {
 public:
  using Handle::Handle;

  /// The part named `part_name`, else the one at `part_index` (>= 0), else the first deep part.
  static Reader open(const std::string& path, int64_t part_index = -1,
                     const char* part_name = nullptr) {
    DeepcutReader* p = nullptr;
    check(deepcut_reader_open(path.c_str(), part_name, part_index, &p));
    return Reader(p);
  }

  DeepcutWindow window() const {
    DeepcutWindow w{};
    check(deepcut_reader_window(get(), &w));
    return w;
  }

  /// Unpacked sample bytes of rows [y_begin, y_end): what reading them holds in memory.
  uint64_t sample_bytes(int32_t y_begin, int32_t y_end) const {
    uint64_t n = 0;
    check(deepcut_reader_sample_bytes(get(), y_begin, y_end, &n));
    return n;
  }

  /// Rows [y_begin, y_end) over the part's columns; rows outside its window are empty.
  Image read_rows(int32_t y_begin, int32_t y_end, uint32_t value_policy = DEEPCUT_VALUES_REJECT,
                  uint32_t threads = 0, DeepcutReport* report = nullptr) const {
    DeepcutImage* p = nullptr;
    check(deepcut_reader_read_rows(get(), y_begin, y_end, value_policy, threads, report, &p));
    return Image(p);
  }
};

/// A deep scanline file written top to bottom; it takes its name at finish().
class DeepWriter : public detail::Handle<DeepcutDeepWriter, deepcut_deep_writer_free> {
 public:
  using Handle::Handle;

  /// `like` gives the channels; `deep_image_state` -1 records none, 0..3 a state that
  /// set_state() may change until finish().
  static DeepWriter create(const std::string& path, const DeepcutWindow& window, const Image& like,
                           uint32_t compression = DEEPCUT_COMPRESSION_ZIPS,
                           const DeepcutWindow* display = nullptr, int32_t deep_image_state = -1,
                           uint32_t threads = 0) {
    DeepcutDeepWriter* p = nullptr;
    check(deepcut_deep_writer_create(path.c_str(), &window, like.get(), compression, display,
                                     deep_image_state, threads, &p));
    return DeepWriter(p);
  }

  void write(const Image& rows) { check(deepcut_deep_writer_write(get(), rows.get())); }
  void set_state(uint32_t deep_image_state) {
    check(deepcut_deep_writer_set_state(get(), deep_image_state));
  }
  void finish() { check(deepcut_deep_writer_finish(get())); }
};

/// A flat scanline file written top to bottom; it takes its name at finish().
class FlatWriter : public detail::Handle<DeepcutFlatWriter, deepcut_flat_writer_free> {
 public:
  using Handle::Handle;

  static FlatWriter create(const std::string& path, const DeepcutWindow& window, const Flat& like,
                           bool as_half = true, const DeepcutWindow* display = nullptr,
                           uint32_t threads = 0) {
    DeepcutFlatWriter* p = nullptr;
    check(deepcut_flat_writer_create(path.c_str(), &window, like.get(), as_half ? 1 : 0, display,
                                     threads, &p));
    return FlatWriter(p);
  }

  void write(const Flat& rows) { check(deepcut_flat_writer_write(get(), rows.get())); }
  void finish() { check(deepcut_flat_writer_finish(get())); }
};


/// The first flat part of an OpenEXR file, every channel as float over its data window
/// (deepcut_read_flat_exr).
inline Flat read_flat_exr(const std::string& path) {
  DeepcutFlat* out = nullptr;
  check(deepcut_read_flat_exr(path.c_str(), &out));
  return Flat(out);
}

/// The object manifests of one part of a file, read from its header (deepcut_manifest_*):
/// each idManifest group, then the objectID string vector as one more group.
class Manifest : public detail::Handle<DeepcutManifest, deepcut_manifest_free> {
 public:
  using Handle::Handle;

  /// A group of entries (DeepcutManifestGroup, its strings copied).
  struct Group {
    std::string channels;         ///< the channels holding the ids, joined by ','
    std::string components;       ///< what each entry's names are, joined by ','
    std::string hash_scheme;      ///< MurmurHash3_32, ..., none
    std::string encoding_scheme;  ///< id, id2, ..., or objectID
    uint32_t lifetime;            ///< 0 frame, 1 shot, 2 stable
    std::size_t entry_count;
  };

  /// One entry: its id and its names joined by ','.
  struct Entry {
    uint64_t id;
    std::string names;
  };

  /// The part at `part_index` (>= 0), else the first deep part.
  static Manifest read(const std::string& path, int64_t part_index = -1) {
    DeepcutManifest* p = nullptr;
    check(deepcut_manifest_read(path.c_str(), nullptr, part_index, &p));
    return Manifest(p);
  }

  /// The part called `part_name`.
  static Manifest read(const std::string& path, const std::string& part_name) {
    DeepcutManifest* p = nullptr;
    check(deepcut_manifest_read(path.c_str(), part_name.c_str(), -1, &p));
    return Manifest(p);
  }

  std::size_t group_count() const {
    std::size_t n = 0;
    check(deepcut_manifest_group_count(get(), &n));
    return n;
  }

  Group group(std::size_t index) const {
    DeepcutManifestGroup g{};
    check(deepcut_manifest_group(get(), index, &g));
    return Group{g.channels, g.components, g.hash_scheme, g.encoding_scheme, g.lifetime,
                 g.entry_count};
  }

  std::vector<Group> groups() const {
    std::vector<Group> out;
    const std::size_t n = group_count();
    for (std::size_t i = 0; i < n; ++i) out.push_back(group(i));
    return out;
  }

  Entry entry(std::size_t group, std::size_t index) const {
    uint64_t id = 0;
    const char* names = nullptr;
    check(deepcut_manifest_entry(get(), group, index, &id, &names));
    return Entry{id, names};
  }

  /// Every entry of group `index`.
  std::vector<Entry> entries(std::size_t index) const {
    std::vector<Entry> out;
    const std::size_t n = group(index).entry_count;
    for (std::size_t i = 0; i < n; ++i) out.push_back(entry(index, i));
    return out;
  }

  /// The ids of the entries of every group whose names (joined by ',', or any one of them)
  /// match `pattern` ('*' any run of characters).
  std::vector<uint64_t> lookup(const std::string& pattern) const {
    return find(nullptr, pattern);
  }

  /// lookup() over the groups listing `channel`.
  std::vector<uint64_t> lookup(const std::string& channel, const std::string& pattern) const {
    return find(channel.c_str(), pattern);
  }

 private:
  std::vector<uint64_t> find(const char* channel, const std::string& pattern) const {
    std::size_t n = 0;
    check(deepcut_manifest_lookup(get(), channel, pattern.c_str(), nullptr, 0, &n));
    std::vector<uint64_t> ids(n);
    if (n > 0) check(deepcut_manifest_lookup(get(), channel, pattern.c_str(), ids.data(), n, &n));
    return ids;
  }
};

/// Files in, files out (deepcut_file_*): what the deepcut command does, a block of rows at a
/// time, every deep part of a multipart input, the first input's attributes carried, outputs
/// appearing whole or not at all. Paths are std::string; an empty output path is no such
/// output. Each call returns its DeepcutFileSummary.
namespace files {

/// A progress callback: sees every stage, block, warning and note (DeepcutEvent, its text
/// valid during the call); returning false stops the file call, which then throws
/// deepcut::Error with DEEPCUT_STATUS_CANCELLED and writes nothing. An exception it throws
/// stops the call too, and is rethrown once the call has returned.
using Progress = std::function<bool(const DeepcutEvent&)>;

/// Input paths.
using Paths = std::vector<std::string>;

/// The defaults of every file call (deepcut_file_options_default).
inline DeepcutFileOptions default_options() {
  DeepcutFileOptions o{};
  check(deepcut_file_options_default(&o));
  return o;
}

/// Steps for reduce() with none running: set the ones to run (values >= 0).
inline DeepcutReduceSteps no_steps() {
  DeepcutReduceSteps s{};
  s.cull = -1.0;
  s.drop = -1.0;
  s.consolidate_depth = -1.0;
  s.consolidate_alpha = 1.0;
  return s;
}

namespace detail {

/// What the C callback reaches through user_data.
struct Callback {
  const Progress& progress;
  std::exception_ptr error;
  bool stopped;
};

/// The C callback: calls the C++ one and never lets an exception through to deepcut.
inline int32_t forward(const DeepcutEvent* event, void* user_data) noexcept {
  Callback& c = *static_cast<Callback*>(user_data);
  if (!c.stopped) {
    try {
      c.stopped = !c.progress(*event);
    } catch (...) {
      c.error = std::current_exception();
      c.stopped = true;
    }
  }
  return c.stopped ? 1 : 0;
}

/// Runs `call(callback, user_data, &summary)`, then rethrows what the progress callback
/// threw, else throws for a failed status.
template <class Call>
DeepcutFileSummary run(const Progress& progress, Call&& call) {
  Callback c{progress, nullptr, false};
  DeepcutFileSummary summary{};
  const DeepcutProgressCallback callback = progress ? &forward : nullptr;
  const DeepcutStatus status = call(callback, progress ? static_cast<void*>(&c) : nullptr, &summary);
  if (c.error) std::rethrow_exception(c.error);
  check(status);
  return summary;
}

inline const char* optional(const std::string& path) {
  return path.empty() ? nullptr : path.c_str();
}

inline std::vector<const char*> c_strings(const std::vector<std::string>& strings) {
  std::vector<const char*> out;
  out.reserve(strings.size());
  for (const std::string& s : strings) out.push_back(s.c_str());
  return out;
}

}  // namespace detail

/// Flattens the deep file `input` into the flat file `output`.
inline DeepcutFileSummary flatten(const std::string& input, const std::string& output,
                                  const DeepcutFileOptions& opts = default_options(),
                                  const Progress& progress = {}) {
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_flatten(input.c_str(), output.c_str(), &opts, cb, ud, s);
  });
}

/// Merges deep files into the deep file `deep_output` and/or the flat file `flat_output`.
inline DeepcutFileSummary merge(const Paths& inputs, const std::string& deep_output,
                                const std::string& flat_output,
                                const DeepcutFileOptions& opts = default_options(),
                                const Progress& progress = {}) {
  const std::vector<const char*> in = detail::c_strings(inputs);
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_merge(in.data(), in.size(), detail::optional(deep_output),
                              detail::optional(flat_output), &opts, cb, ud, s);
  });
}

/// Cuts `input` out by the `holdouts` into the flat file `flat_output` and/or the deep file
/// `deep_output`.
inline DeepcutFileSummary cutout(const std::string& input, const Paths& holdouts,
                                 const std::string& flat_output, const std::string& deep_output,
                                 const DeepcutFileOptions& opts = default_options(),
                                 const Progress& progress = {}) {
  const std::vector<const char*> h = detail::c_strings(holdouts);
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_cutout(input.c_str(), h.data(), h.size(), detail::optional(flat_output),
                               detail::optional(deep_output), &opts, cb, ud, s);
  });
}

/// Sorts and combines coincident and overlapping samples into the tidy deep file `output`.
inline DeepcutFileSummary tidy(const std::string& input, const std::string& output,
                               const DeepcutFileOptions& opts = default_options(),
                               const Progress& progress = {}) {
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_tidy(input.c_str(), output.c_str(), &opts, cb, ud, s);
  });
}

/// Compresses `input` to within `tolerance` into `output` (to be read linear);
/// `reduction` is what it saved and cost.
inline DeepcutFileSummary compress(const std::string& input, double tolerance,
                                   const std::string& output,
                                   const DeepcutFileOptions& opts = default_options(),
                                   const Progress& progress = {}) {
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_compress(input.c_str(), tolerance, output.c_str(), &opts, cb, ud, s);
  });
}

/// Removes samples by `steps` (no_steps() with the ones to run set) into `output`; `steps`
/// and `step_count` of the summary are each step run, `reduction` the whole.
inline DeepcutFileSummary reduce(const std::string& input, const DeepcutReduceSteps& steps,
                                 const std::string& output,
                                 const DeepcutFileOptions& opts = default_options(),
                                 const Progress& progress = {}) {
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_reduce(input.c_str(), &steps, output.c_str(), &opts, cb, ud, s);
  });
}

/// The matte of the objects whose id (in `id_channel`, empty: the default channel) is in
/// `ids` or is named by one of the `names` patterns in the file's manifests, cut out by
/// every other sample and the `holdouts`, into `flat_output` and/or `deep_output`; `count`
/// is the ids the names gave.
inline DeepcutFileSummary select(const std::string& input, const IdRanges& ids,
                                 const std::vector<std::string>& names,
                                 const std::string& id_channel, const Paths& holdouts,
                                 const std::string& flat_output, const std::string& deep_output,
                                 const DeepcutFileOptions& opts = default_options(),
                                 const Progress& progress = {}) {
  const std::vector<std::uint32_t> r = deepcut::detail::flat_ranges(ids);
  const std::vector<const char*> n = detail::c_strings(names);
  const std::vector<const char*> h = detail::c_strings(holdouts);
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_select(input.c_str(), r.data(), ids.size(), n.data(), n.size(),
                               detail::optional(id_channel), h.data(), h.size(),
                               detail::optional(flat_output), detail::optional(deep_output),
                               &opts, cb, ud, s);
  });
}

/// What lies in [near, far) into `deep_output` and/or its flatten `flat_output`.
inline DeepcutFileSummary slice(const std::string& input, float near, float far,
                                const std::string& deep_output, const std::string& flat_output,
                                const DeepcutFileOptions& opts = default_options(),
                                const Progress& progress = {}) {
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_slice(input.c_str(), near, far, detail::optional(deep_output),
                              detail::optional(flat_output), &opts, cb, ud, s);
  });
}

/// `input` given the colour (and with `match_alpha` the alpha) of the flat file `from`, into
/// `output`; `count` is the pixels that could not be matched.
inline DeepcutFileSummary recolour(const std::string& input, const std::string& from,
                                   bool match_alpha, const std::string& output,
                                   const DeepcutFileOptions& opts = default_options(),
                                   const Progress& progress = {}) {
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_recolour(input.c_str(), from.c_str(), match_alpha ? 1 : 0,
                                 output.c_str(), &opts, cb, ud, s);
  });
}

/// `input` resized to width x height (both 0: its size times `scale`) with a DeepcutFilter
/// into `output`, compressed to within `tolerance` when it is > 0; `clamp_error` is the error
/// of clamping negative lobes, `reduction` the compression's.
inline DeepcutFileSummary resize(const std::string& input, uint32_t width, uint32_t height,
                                 double scale, uint32_t filter, double tolerance,
                                 const std::string& output,
                                 const DeepcutFileOptions& opts = default_options(),
                                 const Progress& progress = {}) {
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_resize(input.c_str(), width, height, scale, filter, tolerance,
                               output.c_str(), &opts, cb, ud, s);
  });
}

/// `input` over `window`, samples copied bit for bit, into `output`.
inline DeepcutFileSummary crop(const std::string& input, const DeepcutWindow& window,
                               const std::string& output,
                               const DeepcutFileOptions& opts = default_options(),
                               const Progress& progress = {}) {
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_crop(input.c_str(), window, output.c_str(), &opts, cb, ud, s);
  });
}

/// Samples and volume samples per pixel (UINT channels samples, volumes) into the flat file
/// `output`.
inline DeepcutFileSummary counts(const std::string& input, const std::string& output,
                                 const DeepcutFileOptions& opts = default_options(),
                                 const Progress& progress = {}) {
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_counts(input.c_str(), output.c_str(), &opts, cb, ud, s);
  });
}

/// The deep shadow map of `inputs` into `output`, compressed to within `tolerance` of its
/// transmittance when it is > 0 (`reduction`).
inline DeepcutFileSummary shadow(const Paths& inputs, double tolerance, const std::string& output,
                                 const DeepcutFileOptions& opts = default_options(),
                                 const Progress& progress = {}) {
  const std::vector<const char*> in = detail::c_strings(inputs);
  return detail::run(progress, [&](DeepcutProgressCallback cb, void* ud, DeepcutFileSummary* s) {
    return deepcut_file_shadow(in.data(), in.size(), tolerance, output.c_str(), &opts, cb, ud, s);
  });
}

}  // namespace files

}  // namespace deepcut

#endif /* DEEPCUT_HPP */
