// Composites one pixel through the installed headers and library: a half-transparent red
// sample (premultiplied) in front of an opaque blue one flattens to R .5, B .5, A 1.
#include <deepcut.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>

int main() {
  try {
    if (std::strcmp(deepcut_version(), DEEPCUT_VERSION_STRING) != 0) {
      std::fprintf(stderr, "header %s, library %s\n", DEEPCUT_VERSION_STRING, deepcut_version());
      return 1;
    }
    const uint32_t counts[1] = {2};
    const float r[2] = {0.5f, 0}, g[2] = {0, 0}, b[2] = {0, 1}, a[2] = {0.5f, 1}, z[2] = {1, 2};
    const DeepcutChannel channels[5] = {
        deepcut::contiguous_channel("R", DEEPCUT_TYPE_FLOAT, r),
        deepcut::contiguous_channel("G", DEEPCUT_TYPE_FLOAT, g),
        deepcut::contiguous_channel("B", DEEPCUT_TYPE_FLOAT, b),
        deepcut::contiguous_channel("A", DEEPCUT_TYPE_FLOAT, a),
        deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, z),
    };
    DeepcutImageDesc desc{};
    desc.window = DeepcutWindow{0, 0, 0, 0};
    desc.counts = counts;
    desc.channels = channels;
    desc.channel_count = 5;
    const deepcut::Image image = deepcut::Image::create(desc);
    const deepcut::Flat flat = deepcut::flatten(image);
    const float R = flat.read("R")[0], B = flat.read("B")[0], A = flat.read("A")[0];
    std::printf("deepcut %s: R %g B %g A %g\n", deepcut::version().c_str(), R, B, A);
    return std::fabs(R - 0.5f) < 1e-6f && std::fabs(B - 0.5f) < 1e-6f && A == 1.0f ? 0 : 1;
  } catch (const deepcut::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
