#include "peers.hpp"

#include <Imath/half.h>
#include <OpenEXR/ImfCompositeDeepScanLine.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfRgbaFile.h>
// OpenImageIO: imageio.h before deepdata.h.
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cstdlib>
#include <stdexcept>

namespace peers {

namespace {

template <class T>
Rgba<T> sized(int x0, int y0, int x1, int y1) {
  Rgba<T> out;
  out.window = DeepcutWindow{x0, y0, x1, y1};
  const std::size_t n = std::size_t(x1 - x0 + 1) * std::size_t(y1 - y0 + 1);
  out.R.resize(n);
  out.G.resize(n);
  out.B.resize(n);
  out.A.resize(n);
  return out;
}

}  // namespace

Rgba<float> openexr_flatten(const std::string& path) {
  Imf::DeepScanLineInputFile file(path.c_str());
  Imf::CompositeDeepScanLine comp;
  comp.addSource(&file);
  const Imath::Box2i dw = comp.dataWindow();
  Rgba<float> out = sized<float>(dw.min.x, dw.min.y, dw.max.x, dw.max.y);
  const std::size_t width = std::size_t(dw.max.x - dw.min.x + 1);
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);
  Imf::FrameBuffer fb;
  const char* names[4] = {"R", "G", "B", "A"};
  std::vector<float>* planes[4] = {&out.R, &out.G, &out.B, &out.A};
  for (int c = 0; c < 4; ++c) {
    fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(planes[c]->data() - origin),
                                   sizeof(float), sizeof(float) * width));
  }
  comp.setFrameBuffer(fb);
  comp.readPixels(dw.min.y, dw.max.y);
  return out;
}

Rgba<float> oiio_flatten(const std::string& path) {
  OIIO::ImageBuf src(path);
  if (!src.read(0, 0, true)) throw std::runtime_error("OpenImageIO cannot read " + path + ": " + src.geterror());
  if (!src.deep()) throw std::runtime_error(path + " is not deep");
  OIIO::ImageBuf flat = OIIO::ImageBufAlgo::flatten(src);
  if (flat.has_error()) throw std::runtime_error("ImageBufAlgo::flatten: " + flat.geterror());
  const OIIO::ImageSpec& spec = flat.spec();
  Rgba<float> out = sized<float>(spec.x, spec.y, spec.x + spec.width - 1, spec.y + spec.height - 1);
  const char* names[4] = {"R", "G", "B", "A"};
  std::vector<float>* planes[4] = {&out.R, &out.G, &out.B, &out.A};
  for (int c = 0; c < 4; ++c) {
    const int index = spec.channelindex(names[c]);
    if (index < 0) throw std::runtime_error("flattened image has no channel " + std::string(names[c]));
    OIIO::ROI roi = flat.roi();
    roi.chbegin = index;
    roi.chend = index + 1;
    if (!flat.get_pixels(roi, OIIO::TypeFloat, planes[c]->data())) {
      throw std::runtime_error("get_pixels: " + flat.geterror());
    }
  }
  return out;
}

Rgba<uint16_t> read_flat_half(const std::string& path) {
  Imf::RgbaInputFile file(path.c_str());
  const Imath::Box2i dw = file.dataWindow();
  const std::size_t width = std::size_t(dw.max.x - dw.min.x + 1);
  const std::size_t height = std::size_t(dw.max.y - dw.min.y + 1);
  std::vector<Imf::Rgba> pixels(width * height);
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);
  file.setFrameBuffer(pixels.data() - origin, 1, width);
  file.readPixels(dw.min.y, dw.max.y);
  Rgba<uint16_t> out = sized<uint16_t>(dw.min.x, dw.min.y, dw.max.x, dw.max.y);
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    out.R[i] = pixels[i].r.bits();
    out.G[i] = pixels[i].g.bits();
    out.B[i] = pixels[i].b.bits();
    out.A[i] = pixels[i].a.bits();
  }
  return out;
}

uint16_t half_bits(float f) { return Imath::half(f).bits(); }

float half_value(uint16_t bits) {
  Imath::half h;
  h.setBits(bits);
  return float(h);
}

int half_ulps(float a, float b) {
  // Map half bit patterns to a monotonic integer line (sign-magnitude to two's complement),
  // so that -0 and +0 coincide and neighbours differ by 1.
  auto line = [](uint16_t h) { return (h & 0x8000) ? -int(h & 0x7fff) : int(h); };
  return std::abs(line(half_bits(a)) - line(half_bits(b)));
}

}  // namespace peers
