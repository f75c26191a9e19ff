// toy_renderer: a renderer feeding deepcut's render-time compositor. It rasterises three
// discs at 4x4 subpixels per pixel: a red disc, a half-transparent green disc in front of it,
// and a holdout disc (e.g. a live-action element composited later) that cuts both out without
// adding colour. Fragments arrive in any order; the compositor sorts them and composites them
// exactly, and writes a flat EXR.
//
//   toy_renderer OUT.exr
#include <deepcut.hpp>

#include <cstdio>
#include <memory>

namespace {

struct Disc {
  float cx, cy, radius, z;
  float rgb[3];  // premultiplied by alpha
  float alpha;
  bool holdout;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: toy_renderer OUT.exr\n");
    return 2;
  }
  const uint32_t width = 64, height = 48, sub = 4;
  const Disc discs[3] = {
      {36, 24, 16, 10.0f, {0.5f, 0.0f, 0.0f}, 0.5f, false},   // back: red
      {24, 20, 14, 5.0f, {0.0f, 0.3f, 0.0f}, 0.5f, false},    // front: green, half transparent
      {30, 30, 9, 7.0f, {0.0f, 0.0f, 0.0f}, 1.0f, true},      // between them: an opaque holdout
  };
  const char* colours[3] = {"R", "G", "B"};
  DeepcutCompositor* raw = nullptr;
  // unsorted = 1: the discs are drawn in any order, not front to back.
  deepcut::check(deepcut_compositor_new(width, height, sub, colours, 3, 1, 0, &raw));
  const std::unique_ptr<DeepcutCompositor, decltype(&deepcut_compositor_free)> compositor(
      raw, &deepcut_compositor_free);

  try {
    for (const Disc& d : discs) {
      for (uint32_t y = 0; y < height; ++y) {
        for (uint32_t x = 0; x < width; ++x) {
          for (uint32_t sy = 0; sy < sub; ++sy) {
            for (uint32_t sx = 0; sx < sub; ++sx) {
              // The subpixel's centre.
              const float px = x + (sx + 0.5f) / sub, py = y + (sy + 0.5f) / sub;
              const float dx = px - d.cx, dy = py - d.cy;
              if (dx * dx + dy * dy > d.radius * d.radius) continue;
              deepcut::check(deepcut_compositor_add(compositor.get(), x, y, sx, sy, d.z, d.rgb, 3,
                                                    &d.alpha, 1, d.holdout ? 1 : 0));
            }
          }
        }
      }
    }
    DeepcutFlat* out = nullptr;
    deepcut::check(deepcut_compositor_finish(compositor.get(), &out));
    const deepcut::Flat flat(out);
    deepcut::check(deepcut_write_flat_exr(flat.get(), argv[1], 1));
    // The holdout's centre: the green disc in front still shows (alpha .5), the red behind is cut.
    const std::vector<float> r = flat.read("R"), g = flat.read("G"), a = flat.read("A");
    const std::size_t centre = 30 * width + 30;
    std::printf("toy_renderer: %s; at the holdout's centre R %.3f G %.3f A %.3f\n", argv[1], r[centre],
                g[centre], a[centre]);
    return 0;
  } catch (const deepcut::Error& e) {
    std::fprintf(stderr, "toy_renderer: %s\n", e.what());
    return 1;
  }
}
