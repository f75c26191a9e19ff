/* deepcut/openexr.hpp: deepcut for programs holding their pixels in OpenEXR.
 *
 * Header-only, over deepcut.h and deepcut.hpp; needs OpenEXR 3 (OpenEXR and OpenEXRUtil).
 *
 * - deepcut::openexr::Compositing is an Imf::DeepCompositing: hand it to
 *   Imf::CompositeDeepScanLine::setCompositing and every pixel CompositeDeepScanLine reads is
 *   composited by deepcut (volumes split where they overlap, the coincidence policy and the
 *   volume model of its DeepcutOptions) instead of OpenEXR's sort-and-over.
 * - deepcut::openexr::image() describes a filled Imf::DeepFrameBuffer, or an Imf::DeepImage,
 *   to deepcut in place (the sample count slice and every deep slice at their own strides);
 *   deepcut_image_new copies the samples once into deepcut's storage.
 * - deepcut::openexr::FrameBuffer holds a deepcut image as OpenEXR wants it to write
 *   (Imf::DeepScanLineOutputFile::setFrameBuffer); to_deep_image() fills an Imf::DeepImage.
 * Everything throws deepcut::Error except Compositing, which OpenEXR calls on its worker
 * threads: it records the first failure (error()) and writes 0 for that pixel.
 */

#ifndef DEEPCUT_OPENEXR_HPP
#define DEEPCUT_OPENEXR_HPP

#include "../deepcut.hpp"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepCompositing.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepImage.h>
#include <OpenEXR/ImfPixelType.h>
#include <Imath/ImathBox.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <mutex>
#include <string>
#include <vector>

namespace deepcut {
namespace openexr {

namespace detail {

static_assert(sizeof(unsigned int) == sizeof(uint32_t), "OpenEXR counts are 32-bit");

[[noreturn]] inline void fail(const std::string& message) {
  throw Error(DEEPCUT_STATUS_INVALID_ARGUMENT, message);
}

inline DeepcutSampleType sample_type(Imf::PixelType t) {
  switch (t) {
    case Imf::UINT: return DEEPCUT_TYPE_UINT;
    case Imf::HALF: return DEEPCUT_TYPE_HALF;
    case Imf::FLOAT: return DEEPCUT_TYPE_FLOAT;
    default: fail("unknown OpenEXR pixel type");
  }
}

inline Imf::PixelType pixel_type(DeepcutSampleType t) {
  switch (t) {
    case DEEPCUT_TYPE_UINT: return Imf::UINT;
    case DEEPCUT_TYPE_HALF: return Imf::HALF;
    default: return Imf::FLOAT;
  }
}

inline std::size_t type_size(Imf::PixelType t) { return t == Imf::HALF ? 2 : 4; }

inline DeepcutWindow window_of(const Imath::Box2i& b) {
  return DeepcutWindow{b.min.x, b.min.y, b.max.x, b.max.y};
}

/// `slice`'s address of pixel (x, y): base + x * xStride + y * yStride, as OpenEXR computes it.
inline const char* at(const Imf::Slice& slice, int x, int y) {
  return slice.base + std::ptrdiff_t(x) * std::ptrdiff_t(slice.xStride) +
         std::ptrdiff_t(y) * std::ptrdiff_t(slice.yStride);
}

/// The channels of a DeepFrameBuffer over `window` as deepcut per-pixel channels (the slice's
/// pointer table read in place); names point into `fb`.
inline std::vector<DeepcutChannel> channels_of(const Imf::DeepFrameBuffer& fb,
                                               const Imath::Box2i& window) {
  std::vector<DeepcutChannel> out;
  for (Imf::DeepFrameBuffer::ConstIterator it = fb.begin(); it != fb.end(); ++it) {
    const Imf::DeepSlice& s = it.slice();
    if (s.xSampling != 1 || s.ySampling != 1)
      fail(std::string("channel ") + it.name() + " is subsampled; deep channels are not");
    const std::ptrdiff_t stride = s.sampleStride ? s.sampleStride : std::ptrdiff_t(type_size(s.type));
    out.push_back(per_pixel_channel(
        it.name(), sample_type(s.type),
        reinterpret_cast<const void* const*>(at(s, window.min.x, window.min.y)), stride,
        std::ptrdiff_t(s.xStride), std::ptrdiff_t(s.yStride)));
  }
  return out;
}

}  // namespace detail

/// The samples a DeepFrameBuffer holds for `data_window` (after readPixels, or filled by the
/// caller) as a deepcut image. Throws deepcut::Error.
inline Image image(const Imf::DeepFrameBuffer& fb, const Imath::Box2i& data_window,
                   DeepcutValuePolicy policy = DEEPCUT_VALUES_REJECT,
                   DeepcutReport* report = nullptr) {
  const Imf::Slice& counts = fb.getSampleCountSlice();
  if (!counts.base) detail::fail("the DeepFrameBuffer has no sample count slice");
  if (counts.type != Imf::UINT) detail::fail("the sample count slice is not UINT");
  const std::vector<DeepcutChannel> channels = detail::channels_of(fb, data_window);
  DeepcutImageDesc desc{};
  desc.window = detail::window_of(data_window);
  desc.counts = reinterpret_cast<const uint32_t*>(detail::at(counts, data_window.min.x, data_window.min.y));
  desc.count_x_stride = std::ptrdiff_t(counts.xStride);
  desc.count_y_stride = std::ptrdiff_t(counts.yStride);
  if (desc.count_x_stride == 0 && pixel_count(desc.window) > 1)
    detail::fail("the sample count slice has no x stride");
  desc.channels = channels.data();
  desc.channel_count = channels.size();
  desc.value_policy = policy;
  return Image::create(desc, report);
}

/// Level `level` of an Imf::DeepImage as a deepcut image. Throws deepcut::Error.
inline Image image(const Imf::DeepImage& deep, int level = 0,
                   DeepcutValuePolicy policy = DEEPCUT_VALUES_REJECT,
                   DeepcutReport* report = nullptr) {
  const Imf::DeepImageLevel& l = deep.level(level);
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(l.sampleCounts().slice());
  for (Imf::DeepImageLevel::ConstIterator it = l.begin(); it != l.end(); ++it)
    fb.insert(it.name(), it.channel().slice());
  return image(fb, l.dataWindow(), policy, report);
}

/// A deepcut image copied out into the buffers an Imf::DeepFrameBuffer points at: one array
/// per channel (each channel in its deepcut type) and a table of per-pixel pointers, for
/// Imf::DeepScanLineOutputFile::setFrameBuffer. Move-only; the frame buffer stays valid as long
/// as this object does.
class FrameBuffer {
 public:
  explicit FrameBuffer(const Image& image) {
    const DeepcutWindow w = image.window();
    window_ = Imath::Box2i(Imath::V2i(w.x_min, w.y_min), Imath::V2i(w.x_max, w.y_max));
    const std::size_t row = deepcut::width(w), pixels = pixel_count(w);
    counts_ = image.sample_counts();
    std::vector<std::size_t> first(pixels);
    std::size_t total = 0;
    for (std::size_t p = 0; p < pixels; ++p) {
      first[p] = total;
      total += counts_[p];
    }
    const std::vector<ChannelInfo> info = image.channels();
    channels_.resize(info.size());
    std::vector<DeepcutChannel> targets;
    for (std::size_t c = 0; c < info.size(); ++c) {
      Channel& ch = channels_[c];
      ch.name = info[c].name;
      ch.type = detail::pixel_type(info[c].type);
      const std::size_t size = detail::type_size(ch.type);
      ch.data.resize(total * size);
      ch.pointers.assign(pixels, nullptr);
      for (std::size_t p = 0; p < pixels; ++p)
        if (counts_[p]) ch.pointers[p] = ch.data.data() + first[p] * size;
      targets.push_back(contiguous_channel(ch.name.c_str(), info[c].type, ch.data.data(),
                                           std::ptrdiff_t(size)));
    }
    if (total) check(deepcut_image_read(image.get(), targets.data(), targets.size()));

    // OpenEXR addresses pixel (x, y) at base + x * xStride + y * yStride: shift the bases back
    // by the window's origin.
    const std::ptrdiff_t origin = std::ptrdiff_t(w.x_min) + std::ptrdiff_t(w.y_min) * std::ptrdiff_t(row);
    fb_.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts_.data() - origin),
                                          sizeof(uint32_t), sizeof(uint32_t) * row));
    for (Channel& ch : channels_) {
      fb_.insert(ch.name, Imf::DeepSlice(ch.type, reinterpret_cast<char*>(ch.pointers.data() - origin),
                                         sizeof(char*), sizeof(char*) * row,
                                         detail::type_size(ch.type)));
    }
  }
  FrameBuffer(FrameBuffer&&) = default;
  FrameBuffer& operator=(FrameBuffer&&) = default;
  FrameBuffer(const FrameBuffer&) = delete;
  FrameBuffer& operator=(const FrameBuffer&) = delete;

  const Imf::DeepFrameBuffer& frame_buffer() const { return fb_; }
  const Imath::Box2i& data_window() const { return window_; }
  /// The channels and their types, for the Imf::Header of the file to write.
  Imf::ChannelList channel_list() const {
    Imf::ChannelList list;
    for (const Channel& ch : channels_) list.insert(ch.name, Imf::Channel(ch.type));
    return list;
  }

 private:
  struct Channel {
    std::string name;
    Imf::PixelType type = Imf::FLOAT;
    std::vector<char> data;
    std::vector<char*> pointers;
  };
  Imath::Box2i window_;
  std::vector<uint32_t> counts_;
  std::vector<Channel> channels_;
  Imf::DeepFrameBuffer fb_;
};

/// Replaces `deep`'s data window, channels and samples with `image`'s (one level), each
/// channel in its deepcut type. Throws deepcut::Error.
inline void to_deep_image(Imf::DeepImage& deep, const Image& image) {
  const DeepcutWindow w = image.window();
  const std::vector<ChannelInfo> info = image.channels();
  deep.clearChannels();
  deep.resize(Imath::Box2i(Imath::V2i(w.x_min, w.y_min), Imath::V2i(w.x_max, w.y_max)),
              Imf::ONE_LEVEL, Imf::ROUND_DOWN);
  for (const ChannelInfo& c : info) deep.insertChannel(c.name, detail::pixel_type(c.type));
  Imf::DeepImageLevel& level = deep.level(0);
  const std::vector<uint32_t> counts = image.sample_counts();
  {
    Imf::SampleCountChannel::Edit edit(level.sampleCounts());
    std::memcpy(edit.sampleCounts(), counts.data(), counts.size() * sizeof(uint32_t));
  }
  Imf::DeepFrameBuffer fb;
  for (const ChannelInfo& c : info) fb.insert(c.name, level.channel(c.name).slice());
  const std::vector<DeepcutChannel> targets = detail::channels_of(fb, level.dataWindow());
  check(deepcut_image_read(image.get(), targets.data(), targets.size()));
}

/// deepcut's exact compositing inside Imf::CompositeDeepScanLine:
///
///   deepcut::openexr::Compositing deepcut_compositing;
///   composite.setCompositing(&deepcut_compositing);  // must outlive readPixels
///
/// Colours and alpha are deepcut's flatten of the pixel's samples from every source, in
/// source order (which the ORDERED coincidence policy keeps). Z and ZBack receive the depth
/// the options ask for (DeepcutOptions::depth; OpenEXR over-composites depth like a colour).
/// An empty pixel is all 0, as OpenEXR writes it. Safe to call from OpenEXR's threads.
class Compositing : public Imf::DeepCompositing {
 public:
  /// `options` NULL: deepcut's defaults. `policy`: what to do with bad sample values (NaN
  /// alpha, Z > ZBack): refuse the pixel (recorded in error()) or repair it.
  explicit Compositing(const DeepcutOptions* options = nullptr,
                       DeepcutValuePolicy policy = DEEPCUT_VALUES_REJECT)
      : options_(options ? *options : default_options()), policy_(policy) {
    options_.threads = 1;  // one pixel per call; OpenEXR's threads give the parallelism
  }

  void composite_pixel(float outputs[], const float* inputs[], const char* channel_names[],
                       int num_channels, int num_samples, int sources) override {
    (void)sources;
    for (int c = 0; c < num_channels; ++c) outputs[c] = 0.0f;
    if (num_samples <= 0 || num_channels < 3) return;
    try {
      composite(outputs, inputs, channel_names, num_channels, num_samples);
    } catch (const std::exception& e) {
      record(std::string("composite_pixel: ") + e.what());
    } catch (...) {
      record("composite_pixel: unknown error");
    }
  }

  /// The first failure ("" if none): deepcut's status and message.
  std::string error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }
  /// Pixels refused (written as 0) so far.
  std::size_t failures() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return failures_;
  }

 private:
  struct Scratch {
    std::vector<DeepcutChannel> channels;
    std::vector<const char*> names;
    std::vector<double> values;
  };

  void composite(float outputs[], const float* inputs[], const char* channel_names[],
                 int num_channels, int num_samples) {
    thread_local Scratch s;
    s.channels.clear();
    s.names.clear();
    const uint32_t count = uint32_t(num_samples);
    for (int c = 0; c < num_channels; ++c) {
      // Channel 1 is ZBack, or Z again when the sources have no ZBack.
      if (c == 1 && std::strcmp(channel_names[1], channel_names[0]) == 0) continue;
      s.channels.push_back(contiguous_channel(channel_names[c], DEEPCUT_TYPE_FLOAT, inputs[c],
                                              sizeof(float)));
    }
    for (int c = 0; c < num_channels; ++c)
      s.names.push_back(c < 2 ? "Z" : channel_names[c]);
    s.values.assign(std::size_t(num_channels), 0.0);
    DeepcutImageDesc desc{};
    desc.window = DeepcutWindow{0, 0, 0, 0};
    desc.counts = &count;
    desc.channels = s.channels.data();
    desc.channel_count = s.channels.size();
    desc.value_policy = policy_;
    DeepcutImage* raw = nullptr;
    DeepcutStatus status = deepcut_image_new(&desc, nullptr, &raw);
    const Image pixel(raw);
    if (status == DEEPCUT_STATUS_OK) {
      const DeepcutImage* images[1] = {pixel.get()};
      const uint32_t parts[1] = {DEEPCUT_PART_ELEMENT};
      status = deepcut_composite_pixel(images, parts, 1, 0, 0, &options_, s.names.data(),
                                       s.names.size(), s.values.data());
    }
    if (status != DEEPCUT_STATUS_OK) {
      record(std::string(deepcut_status_name(uint32_t(status))) + ": " + deepcut_last_error());
      return;
    }
    for (int c = 0; c < num_channels; ++c) outputs[c] = float(s.values[std::size_t(c)]);
  }

  void record(const std::string& message) noexcept {
    try {
      std::lock_guard<std::mutex> lock(mutex_);
      if (failures_++ == 0) error_ = message;
    } catch (...) {
    }
  }

  DeepcutOptions options_;
  DeepcutValuePolicy policy_;
  mutable std::mutex mutex_;
  std::string error_;
  std::size_t failures_ = 0;
};

}  // namespace openexr
}  // namespace deepcut

#endif /* DEEPCUT_OPENEXR_HPP */
