#include "peer_calls.hpp"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompositeDeepScanLine.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfPartType.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace bench::peer {

namespace {

/// An OpenEXR output stream into a std::string.
class MemoryOut : public Imf::OStream {
 public:
  MemoryOut() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    if (pos_ + std::size_t(n) > bytes_.size()) bytes_.resize(pos_ + std::size_t(n));
    std::memcpy(&bytes_[pos_], c, std::size_t(n));
    pos_ += std::size_t(n);
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = std::size_t(pos); }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
  std::size_t pos_ = 0;
};

/// An OpenEXR input stream over borrowed bytes, memory-mapped in OpenEXR's sense (no copies).
class MemoryIn : public Imf::IStream {
 public:
  explicit MemoryIn(const std::string& bytes) : Imf::IStream("memory"), bytes_(bytes) {}
  bool isMemoryMapped() const override { return true; }
  bool read(char c[], int n) override {
    if (pos_ + std::size_t(n) > bytes_.size()) throw std::runtime_error("read past the end of an in-memory file");
    std::memcpy(c, bytes_.data() + pos_, std::size_t(n));
    pos_ += std::size_t(n);
    return pos_ < bytes_.size();
  }
  char* readMemoryMapped(int n) override {
    if (pos_ + std::size_t(n) > bytes_.size()) throw std::runtime_error("read past the end of an in-memory file");
    char* at = const_cast<char*>(bytes_.data()) + pos_;
    pos_ += std::size_t(n);
    return at;
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override { pos_ = std::size_t(pos); }

 private:
  const std::string& bytes_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string exr_memory(const Deep& d, const DeepcutWindow* display, bool zips) {
  const Imath::Box2i dw(Imath::V2i(d.window.x_min, d.window.y_min), Imath::V2i(d.window.x_max, d.window.y_max));
  const Imath::Box2i shown = display ? Imath::Box2i(Imath::V2i(display->x_min, display->y_min),
                                                    Imath::V2i(display->x_max, display->y_max))
                                     : dw;
  Imf::Header header(shown, dw);
  header.setType(Imf::DEEPSCANLINE);
  header.compression() = zips ? Imf::ZIPS_COMPRESSION : Imf::NO_COMPRESSION;
  const Imf::PixelType colour = d.half_colour ? Imf::HALF : Imf::FLOAT;
  const char* names[6] = {"R", "G", "B", "A", "Z", "ZBack"};
  const std::size_t channels = d.channels();
  for (std::size_t c = 0; c < channels; ++c) header.channels().insert(names[c], Imf::Channel(c < 4 ? colour : Imf::FLOAT));

  // Half copies of the colours when asked; pointers per pixel into each channel's array.
  const std::vector<float>* src[6] = {&d.r, &d.g, &d.b, &d.a, &d.z, &d.zback};
  std::vector<Imath::half> halves[4];
  const std::size_t pixels = d.pixels(), width = d.width();
  std::vector<std::vector<const char*>> pointers(channels, std::vector<const char*>(pixels, nullptr));
  for (std::size_t c = 0; c < channels; ++c) {
    const bool half = c < 4 && d.half_colour;
    if (half) halves[c].assign(src[c]->begin(), src[c]->end());
    for (std::size_t p = 0; p < pixels; ++p) {
      pointers[c][p] = half ? reinterpret_cast<const char*>(halves[c].data() + d.first[p])
                            : reinterpret_cast<const char*>(src[c]->data() + d.first[p]);
    }
  }
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);
  MemoryOut out;
  {
    Imf::DeepScanLineOutputFile file(out, header);
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT,
                                         reinterpret_cast<char*>(const_cast<uint32_t*>(d.counts.data()) - origin),
                                         sizeof(uint32_t), sizeof(uint32_t) * width));
    for (std::size_t c = 0; c < channels; ++c) {
      const bool half = c < 4 && d.half_colour;
      fb.insert(names[c], Imf::DeepSlice(half ? Imf::HALF : Imf::FLOAT,
                                         reinterpret_cast<char*>(pointers[c].data() - origin), sizeof(char*),
                                         sizeof(char*) * width, half ? sizeof(Imath::half) : sizeof(float)));
    }
    file.setFrameBuffer(fb);
    file.writePixels(int(d.height()));
  }
  return out.take();
}

Flat4 exr_composite(const std::vector<const std::string*>& files, int threads) {
  std::vector<std::unique_ptr<MemoryIn>> streams;
  std::vector<std::unique_ptr<Imf::DeepScanLineInputFile>> inputs;
  Imf::CompositeDeepScanLine comp;
  for (const std::string* bytes : files) {
    streams.push_back(std::make_unique<MemoryIn>(*bytes));
    inputs.push_back(std::make_unique<Imf::DeepScanLineInputFile>(*streams.back(), threads));
    comp.addSource(inputs.back().get());
  }
  const Imath::Box2i dw = comp.dataWindow();
  Flat4 out;
  out.window = DeepcutWindow{dw.min.x, dw.min.y, dw.max.x, dw.max.y};
  const std::size_t width = deepcut::width(out.window);
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);
  Imf::FrameBuffer fb;
  const char* names[4] = {"R", "G", "B", "A"};
  for (int k = 0; k < 4; ++k) {
    out.c[k].assign(deepcut::pixel_count(out.window), 0.0f);
    fb.insert(names[k], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(out.c[k].data() - origin), sizeof(float),
                                   sizeof(float) * width));
  }
  comp.setFrameBuffer(fb);
  comp.readPixels(dw.min.y, dw.max.y);
  return out;
}

void exr_read_only(const std::string& bytes, int threads) {
  MemoryIn stream(bytes);
  Imf::DeepScanLineInputFile file(stream, threads);
  const Imath::Box2i dw = file.header().dataWindow();
  const std::size_t width = std::size_t(dw.max.x - dw.min.x + 1);
  const std::size_t pixels = width * std::size_t(dw.max.y - dw.min.y + 1);
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);
  std::vector<unsigned int> counts(pixels);
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data() - origin),
                                       sizeof(unsigned int), sizeof(unsigned int) * width));
  std::vector<std::string> names;
  for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
    names.push_back(it.name());
  }
  std::vector<std::vector<float>> data(names.size());
  std::vector<std::vector<char*>> pointers(names.size(), std::vector<char*>(pixels, nullptr));
  for (std::size_t c = 0; c < names.size(); ++c) {
    fb.insert(names[c], Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(pointers[c].data() - origin),
                                       sizeof(char*), sizeof(char*) * width, sizeof(float)));
  }
  file.setFrameBuffer(fb);
  file.readPixelSampleCounts(dw.min.y, dw.max.y);
  std::size_t total = 0;
  for (unsigned int n : counts) total += n;
  for (std::size_t c = 0; c < names.size(); ++c) {
    data[c].resize(total);
    std::size_t at = 0;
    for (std::size_t p = 0; p < pixels; ++p) {
      pointers[c][p] = reinterpret_cast<char*>(data[c].data() + at);
      at += counts[p];
    }
  }
  file.readPixels(dw.min.y, dw.max.y);
}

}  // namespace bench::peer
