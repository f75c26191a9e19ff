#include "loaders.hpp"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfHeader.h>
// OpenImageIO: imageio.h before deepdata.h.
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/deepdata.h>

#include <memory>
#include <stdexcept>
#include <vector>

namespace loaders {

namespace {

DeepcutSampleType from_exr(Imf::PixelType t) {
  switch (t) {
    case Imf::UINT: return DEEPCUT_TYPE_UINT;
    case Imf::HALF: return DEEPCUT_TYPE_HALF;
    case Imf::FLOAT: return DEEPCUT_TYPE_FLOAT;
    default: throw std::runtime_error("unknown OpenEXR pixel type");
  }
}

DeepcutSampleType from_oiio(OIIO::TypeDesc t) {
  if (t == OIIO::TypeDesc::UINT) return DEEPCUT_TYPE_UINT;
  if (t == OIIO::TypeDesc::HALF) return DEEPCUT_TYPE_HALF;
  if (t == OIIO::TypeDesc::FLOAT) return DEEPCUT_TYPE_FLOAT;
  throw std::runtime_error("unexpected OpenImageIO deep channel type " + std::string(t.c_str()));
}

std::size_t type_size(Imf::PixelType t) { return t == Imf::HALF ? 2 : 4; }

}  // namespace

deepcut::Image load_openexr(const std::string& path) {
  Imf::DeepScanLineInputFile file(path.c_str());
  const Imf::Header& header = file.header();
  const Imath::Box2i dw = header.dataWindow();
  const std::size_t width = std::size_t(dw.max.x - dw.min.x + 1);
  const std::size_t height = std::size_t(dw.max.y - dw.min.y + 1);
  const std::size_t pixels = width * height;
  // OpenEXR slices address pixel (x, y) at base + x * xStride + y * yStride: shift the base
  // back by the data window's origin.
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);

  std::vector<unsigned int> counts(pixels);
  struct Channel {
    std::string name;
    Imf::PixelType type;
    std::vector<char> data;      // every sample of the channel, pixel after pixel
    std::vector<char*> pointers;  // per pixel, into data
  };
  std::vector<Channel> channels;
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
    channels.push_back({it.name(), it.channel().type, {}, std::vector<char*>(pixels, nullptr)});
  }

  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(
      Imf::UINT, reinterpret_cast<char*>(counts.data() - origin), sizeof(unsigned int),
      sizeof(unsigned int) * width));
  for (Channel& c : channels) {
    fb.insert(c.name, Imf::DeepSlice(c.type, reinterpret_cast<char*>(c.pointers.data() - origin),
                                     sizeof(char*), sizeof(char*) * width, type_size(c.type)));
  }
  file.setFrameBuffer(fb);
  file.readPixelSampleCounts(dw.min.y, dw.max.y);

  std::size_t total = 0;
  std::vector<std::size_t> first(pixels);
  for (std::size_t p = 0; p < pixels; ++p) {
    first[p] = total;
    total += counts[p];
  }
  for (Channel& c : channels) {
    c.data.resize(total * type_size(c.type));
    for (std::size_t p = 0; p < pixels; ++p) {
      c.pointers[p] = counts[p] ? c.data.data() + first[p] * type_size(c.type) : nullptr;
    }
  }
  file.readPixels(dw.min.y, dw.max.y);

  std::vector<DeepcutChannel> descs;
  for (const Channel& c : channels) {
    descs.push_back(deepcut::per_pixel_channel(
        c.name.c_str(), from_exr(c.type), reinterpret_cast<const void* const*>(c.pointers.data()),
        std::ptrdiff_t(type_size(c.type)), sizeof(char*), std::ptrdiff_t(sizeof(char*) * width)));
  }
  DeepcutImageDesc desc{};
  desc.window = DeepcutWindow{dw.min.x, dw.min.y, dw.max.x, dw.max.y};
  desc.counts = counts.data();
  desc.channels = descs.data();
  desc.channel_count = descs.size();
  return deepcut::Image::create(desc);
}

deepcut::Image load_oiio(const std::string& path, OiioLayout layout) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error("OpenImageIO cannot open " + path + ": " + OIIO::geterror());
  const OIIO::ImageSpec spec = in->spec();
  if (!spec.deep) throw std::runtime_error(path + " is not deep");
  OIIO::DeepData dd;
  if (!in->read_native_deep_image(0, 0, dd)) {
    throw std::runtime_error("OpenImageIO cannot read " + path + ": " + in->geterror());
  }
  const int64_t pixels = dd.pixels();
  if (pixels != int64_t(spec.width) * spec.height) throw std::runtime_error("DeepData size");

  // Pixel (x, y) is DeepData pixel (y - spec.y) * spec.width + (x - spec.x): the same
  // row-major order as deepcut's counts.
  std::vector<uint32_t> counts(static_cast<std::size_t>(pixels));
  std::vector<std::size_t> first(static_cast<std::size_t>(pixels));
  std::size_t total = 0;
  for (int64_t p = 0; p < pixels; ++p) {
    counts[p] = uint32_t(dd.samples(p));
    first[p] = total;
    total += counts[p];
  }
  const std::ptrdiff_t samplesize = std::ptrdiff_t(dd.samplesize());

  std::vector<std::string> names(spec.channelnames.begin(), spec.channelnames.end());
  std::vector<std::vector<const void*>> tables;
  std::vector<DeepcutChannel> descs;
  for (int c = 0; c < dd.channels(); ++c) {
    const DeepcutSampleType type = from_oiio(dd.channeltype(c));
    if (layout == OiioLayout::PerPixel) {
      std::vector<const void*> table(static_cast<std::size_t>(pixels), nullptr);
      for (int64_t p = 0; p < pixels; ++p) {
        if (counts[p]) table[p] = dd.data_ptr(p, c, 0);
      }
      tables.push_back(std::move(table));
      descs.push_back(deepcut::per_pixel_channel(names[c].c_str(), type, tables.back().data(),
                                                 samplesize));
      continue;
    }
    // Contiguous: sample i of channel c sits at base + i * samplesize, provided DeepData
    // holds no spare capacity between pixels; check that rather than assume it.
    const char* base = nullptr;
    for (int64_t p = 0; p < pixels; ++p) {
      if (!counts[p]) continue;
      const char* at = static_cast<const char*>(dd.data_ptr(p, c, 0));
      if (!base) base = at - std::ptrdiff_t(first[p]) * samplesize;
      if (at != base + std::ptrdiff_t(first[p]) * samplesize) {
        throw std::runtime_error("DeepData of " + path + " is not contiguous");
      }
    }
    descs.push_back(deepcut::contiguous_channel(names[c].c_str(), type, base, samplesize));
  }
  DeepcutImageDesc desc{};
  desc.window = DeepcutWindow{spec.x, spec.y, spec.x + spec.width - 1, spec.y + spec.height - 1};
  desc.counts = counts.data();
  desc.channels = descs.data();
  desc.channel_count = descs.size();
  return deepcut::Image::create(desc);
}

}  // namespace loaders
