// The LowRes set as a sparse full-resolution frame: its 1024×576 frame placed in the middle
// of a 1920×1080 data window (the display window too), every other pixel empty, as in a
// production render whose data window is the whole frame and most of whose pixels are empty.
// Built in memory from the shared files; every tool gets the same samples in the files'
// channel types (half colours, float depths).
#include "cases.hpp"
#include "image_set.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace bench {

namespace {

constexpr uint64_t kPixelSeed = 0x5ba75e, kEmptySeed = 0xe3971;
constexpr int kWidth = 1920, kHeight = 1080;

/// `w` moved by (dx, dy).
DeepcutWindow moved(DeepcutWindow w, int dx, int dy) {
  w.x_min += dx;
  w.x_max += dx;
  w.y_min += dy;
  w.y_max += dy;
  return w;
}

/// The oracle's pixels: `count` where the images are (their moved data windows' union) and
/// a quarter as many over the whole frame, which are mostly empty pixels that must stay 0.
std::vector<reference::Pixel> oracle_pixels(const DeepcutWindow& images, const DeepcutWindow& frame,
                                            std::size_t count) {
  std::vector<reference::Pixel> p = reference::pick_pixels(images, count, kPixelSeed);
  for (const reference::Pixel& q : reference::pick_pixels(frame, count / 4, kEmptySeed)) p.push_back(q);
  std::sort(p.begin(), p.end(), [](const reference::Pixel& a, const reference::Pixel& b) {
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
  p.erase(std::unique(p.begin(), p.end(),
                      [](const reference::Pixel& a, const reference::Pixel& b) { return a.x == b.x && a.y == b.y; }),
          p.end());
  return p;
}

}  // namespace

void sparse_cases(Results& res, const Config& config) {
  char scene[64];
  std::snprintf(scene, sizeof scene, "LowRes in %dx%d", kWidth, kHeight);
  ImageSet s;
  s.group = "sparse";
  s.scene = scene;
  const DeepcutWindow frame{0, 0, kWidth - 1, kHeight - 1};
  DeepcutWindow placed_union{};
  int source_width = 0, source_height = 0;
  {
    ImageSet lowres;
    lowres.group = s.group;
    lowres.scene = s.scene;
    if (!load_lowres(lowres, config, res)) return;
    const OIIO::ImageSpec& spec = lowres.oiio[0].spec();
    const int dx = (kWidth - spec.full_width) / 2 - spec.full_x, dy = (kHeight - spec.full_height) / 2 - spec.full_y;
    source_width = spec.full_width;
    source_height = spec.full_height;
    std::vector<Deep> placed;
    for (Deep& d : lowres.deep) {
      d.window = moved(d.window, dx, dy);
      placed.push_back(pad_to(d, frame));
    }
    placed_union = moved(lowres.window, dx, dy);
    s.names = lowres.names;
    adopt(s, std::move(placed));
  }
  encode_exr(s, frame);
  s.pixels = oracle_pixels(placed_union, frame, config.oracle_pixels);

  // How sparse the frame is.
  const std::size_t pixels = deepcut::pixel_count(frame);
  std::size_t empty_first = 0, empty_all = 0;
  for (std::size_t p = 0; p < pixels; ++p) {
    empty_first += s.deep[0].counts[p] == 0;
    bool empty = true;
    for (const Deep& d : s.deep) empty = empty && d.counts[p] == 0;
    empty_all += empty;
  }
  char note[400];
  std::snprintf(note, sizeof note,
                "Sparse frame: the LowRes files' %dx%d frame placed in the middle of a %dx%d data window; %.1f%% "
                "of its %zu pixels are empty in %s, %.1f%% in all three. The oracle checks %zu pixels there: %zu drawn "
                "where the images are, %zu anywhere in the frame (mostly empty pixels, which must stay 0).",
                source_width, source_height, kWidth, kHeight,
                100.0 * double(empty_first) / double(pixels), pixels, s.names[0].c_str(),
                100.0 * double(empty_all) / double(pixels), s.pixels.size(), config.oracle_pixels,
                config.oracle_pixels / 4);
  res.notes.push_back(note);

  flatten_rows(res, config, s, 0);
  std::cerr << "sparse flatten done\n";
  merge_flatten_rows(res, config, s, false);
  std::cerr << "sparse merge+flatten done\n";
}

}  // namespace bench
