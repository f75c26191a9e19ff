#include "peer_calls.hpp"

#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace bench::peer {

OIIO::ImageBuf to_oiio(const Deep& d) {
  const int channels = int(d.channels());
  OIIO::ImageSpec spec(int(d.width()), int(d.height()), channels, OIIO::TypeDesc::FLOAT);
  spec.x = spec.full_x = d.window.x_min;
  spec.y = spec.full_y = d.window.y_min;
  spec.channelnames = {"R", "G", "B", "A", "Z"};
  if (d.volumes()) spec.channelnames.push_back("ZBack");
  if (d.half_colour) {
    spec.channelformats.assign(std::size_t(channels), OIIO::TypeDesc::FLOAT);
    for (int c = 0; c < 4; ++c) spec.channelformats[std::size_t(c)] = OIIO::TypeDesc::HALF;
  }
  spec.alpha_channel = 3;
  spec.z_channel = 4;
  spec.deep = true;
  OIIO::ImageBuf buf(spec);
  OIIO::DeepData* dd = buf.deepdata();
  if (!dd) throw std::runtime_error("OpenImageIO made no DeepData");
  dd->set_all_samples(OIIO::cspan<unsigned int>(d.counts.data(), d.counts.size()));
  const std::vector<float>* src[6] = {&d.r, &d.g, &d.b, &d.a, &d.z, &d.zback};
  const std::size_t stride = dd->samplesize();
  for (std::size_t p = 0; p < d.pixels(); ++p) {
    if (!d.counts[p]) continue;
    for (int c = 0; c < channels; ++c) {
      const float* from = src[c]->data() + d.first[p];
      if (dd->channeltype(c) != OIIO::TypeDesc::FLOAT) {
        for (uint32_t s = 0; s < d.counts[p]; ++s) dd->set_deep_value(int64_t(p), c, int(s), from[s]);
        continue;
      }
      char* at = static_cast<char*>(dd->data_ptr(int64_t(p), c, 0));
      for (uint32_t s = 0; s < d.counts[p]; ++s) std::memcpy(at + s * stride, from + s, sizeof(float));
    }
  }
  return buf;
}

OIIO::ImageBuf checked(OIIO::ImageBuf buf, const char* what) {
  if (buf.has_error()) throw std::runtime_error(std::string("OpenImageIO ") + what + ": " + buf.geterror());
  return buf;
}

OIIO::ImageBuf read_oiio(const std::string& path) {
  OIIO::ImageBuf buf(path);
  if (!buf.read(0, 0, true)) throw std::runtime_error("OpenImageIO cannot read " + path + ": " + buf.geterror());
  if (!buf.deep()) throw std::runtime_error(path + " is not deep");
  return buf;
}

Flat4 oiio_flat(const OIIO::ImageBuf& flat) {
  if (flat.has_error()) throw std::runtime_error("OpenImageIO: " + flat.geterror());
  const OIIO::ImageSpec& spec = flat.spec();
  Flat4 out;
  out.window = DeepcutWindow{spec.x, spec.y, spec.x + spec.width - 1, spec.y + spec.height - 1};
  const char* names[4] = {"R", "G", "B", "A"};
  for (int k = 0; k < 4; ++k) {
    const int index = spec.channelindex(names[k]);
    if (index < 0) throw std::runtime_error(std::string("OpenImageIO result has no channel ") + names[k]);
    out.c[k].resize(std::size_t(spec.width) * std::size_t(spec.height));
    OIIO::ROI roi = flat.roi();
    roi.chbegin = index;
    roi.chend = index + 1;
    if (!flat.get_pixels(roi, OIIO::TypeFloat, out.c[k].data())) {
      throw std::runtime_error("get_pixels: " + flat.geterror());
    }
  }
  return out;
}

Deep oiio_deep(const OIIO::ImageBuf& deep, const std::vector<reference::Pixel>& pixels) {
  if (deep.has_error()) throw std::runtime_error("OpenImageIO: " + deep.geterror());
  const OIIO::ImageSpec& spec = deep.spec();
  const OIIO::DeepData& dd = *deep.deepdata();
  Deep out;
  out.window = DeepcutWindow{spec.x, spec.y, spec.x + spec.width - 1, spec.y + spec.height - 1};
  out.counts.assign(std::size_t(spec.width) * std::size_t(spec.height), 0);
  const int zback = spec.channelindex("ZBack");
  int index[6] = {spec.channelindex("R"), spec.channelindex("G"), spec.channelindex("B"),
                  spec.channelindex("A"), spec.channelindex("Z"), zback};
  for (int k = 0; k < 5; ++k) {
    if (index[k] < 0) throw std::runtime_error("OpenImageIO deep result lacks R, G, B, A or Z");
  }
  std::vector<int64_t> at;
  for (const reference::Pixel& p : pixels) {
    const int64_t i = out.index(p.x, p.y);
    if (i < 0) continue;
    out.counts[std::size_t(i)] = uint32_t(dd.samples(i));
    at.push_back(i);
  }
  out.index_counts();
  std::sort(at.begin(), at.end());
  at.erase(std::unique(at.begin(), at.end()), at.end());
  std::vector<float>* dst[6] = {&out.r, &out.g, &out.b, &out.a, &out.z, &out.zback};
  for (int k = 0; k < 6; ++k) {
    if (index[k] >= 0) dst[k]->resize(out.samples());
  }
  for (int64_t i : at) {
    for (int s = 0; s < dd.samples(i); ++s) {
      for (int k = 0; k < 6; ++k) {
        if (index[k] >= 0) (*dst[k])[out.first[std::size_t(i)] + std::size_t(s)] = dd.deep_value(i, index[k], s);
      }
    }
  }
  return out;
}

}  // namespace bench::peer
