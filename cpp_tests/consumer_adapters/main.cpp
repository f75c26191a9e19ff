// The installed adapters as a user meets them: one pixel, a half-transparent red sample in
// front of an opaque blue one (premultiplied), flattened through deepcut::oiio::flatten and
// through deepcut::openexr::Compositing; both give R .5, B .5, A 1.
#include <deepcut/oiio.hpp>
#include <deepcut/openexr.hpp>

#include <cmath>
#include <cstdio>

namespace {

bool expect(const char* what, float r, float b, float a) {
  const bool ok = std::fabs(r - 0.5f) < 1e-6f && std::fabs(b - 0.5f) < 1e-6f && a == 1.0f;
  std::printf("%s: R %g B %g A %g%s\n", what, r, b, a, ok ? "" : "  (want .5 .5 1)");
  return ok;
}

bool through_oiio() {
  OIIO::ImageSpec spec(1, 1, 5, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B", "A", "Z"};
  spec.alpha_channel = 3;
  spec.z_channel = 4;
  spec.deep = true;
  OIIO::ImageBuf deep(spec);
  OIIO::DeepData& dd = *deep.deepdata();
  dd.set_samples(0, 2);
  const float values[2][5] = {{0.5f, 0, 0, 0.5f, 1}, {0, 0, 1, 1, 2}};
  for (int s = 0; s < 2; ++s)
    for (int c = 0; c < 5; ++c) dd.set_deep_value(0, c, s, values[s][c]);
  OIIO::ImageBuf flat;
  if (!deepcut::oiio::flatten(flat, deep)) {
    std::fprintf(stderr, "flatten: %s\n", flat.geterror().c_str());
    return false;
  }
  return expect("deepcut::oiio::flatten", flat.getchannel(0, 0, 0, 0), flat.getchannel(0, 0, 0, 2),
                flat.getchannel(0, 0, 0, 3));
}

bool through_openexr() {
  // What CompositeDeepScanLine hands a DeepCompositing: Z, ZBack (Z again), A, then colours.
  const float z[2] = {1, 2}, a[2] = {0.5f, 1}, r[2] = {0.5f, 0}, b[2] = {0, 1};
  const float* inputs[5] = {z, z, a, r, b};
  const char* names[5] = {"Z", "Z", "A", "R", "B"};
  float out[5] = {};
  deepcut::openexr::Compositing compositing;
  compositing.composite_pixel(out, inputs, names, 5, 2, 1);
  if (compositing.failures()) {
    std::fprintf(stderr, "Compositing: %s\n", compositing.error().c_str());
    return false;
  }
  return expect("deepcut::openexr::Compositing", out[3], out[4], out[2]);
}

}  // namespace

int main() {
  const bool oiio = through_oiio();
  const bool openexr = through_openexr();
  return oiio && openexr ? 0 : 1;
}
