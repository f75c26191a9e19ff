// exr_composite: an OpenEXR program compositing a multi-file deep scene with
// Imf::CompositeDeepScanLine, where one added line (setCompositing) makes the result deepcut's
// exact composite: overlapping volumes split, coincident samples by a chosen policy.
//
//   exr_composite OUT.exr IN.exr...             writes R, G, B, A of the rows all inputs share
#include <deepcut/openexr.hpp>

#include <OpenEXR/ImfCompositeDeepScanLine.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: exr_composite OUT.exr IN.exr...\n");
    return 2;
  }
  try {
    std::vector<std::unique_ptr<Imf::DeepScanLineInputFile>> files;
    Imf::CompositeDeepScanLine composite;
    Imath::Box2i window;
    int y0 = 0, y1 = 0;
    for (int i = 2; i < argc; ++i) {
      files.push_back(std::make_unique<Imf::DeepScanLineInputFile>(argv[i]));
      composite.addSource(files.back().get());
      const Imath::Box2i dw = files.back()->header().dataWindow();
      // CompositeDeepScanLine reads only rows every source has.
      y0 = i == 2 ? dw.min.y : std::max(y0, dw.min.y);
      y1 = i == 2 ? dw.max.y : std::min(y1, dw.max.y);
      window.extendBy(dw);
    }
    if (y0 > y1) throw std::runtime_error("the inputs share no row");

    // The one added line: deepcut composites every pixel. Options are deepcut's; ORDERED
    // keeps OpenEXR's policy for samples at the same depth.
    DeepcutOptions options = deepcut::default_options();
    options.coincidence = DEEPCUT_COINCIDENCE_ORDERED;
    deepcut::openexr::Compositing compositing(&options);
    composite.setCompositing(&compositing);

    // From here on it is plain OpenEXR.
    window.min.y = y0;
    window.max.y = y1;
    const int width = window.max.x - window.min.x + 1;
    const std::size_t pixels = std::size_t(width) * std::size_t(y1 - y0 + 1);
    std::vector<float> rgba[4];
    const char* names[4] = {"R", "G", "B", "A"};
    Imf::FrameBuffer fb;
    Imf::Header header(files.front()->header().displayWindow(), window);
    for (int c = 0; c < 4; ++c) {
      rgba[c].assign(pixels, 0.0f);
      char* base = reinterpret_cast<char*>(rgba[c].data() - window.min.x - std::ptrdiff_t(y0) * width);
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * width));
      header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
    }
    composite.setFrameBuffer(fb);
    composite.readPixels(y0, y1);
    if (compositing.failures()) {
      std::fprintf(stderr, "exr_composite: %zu pixels refused: %s\n", compositing.failures(),
                   compositing.error().c_str());
      return 1;
    }
    Imf::OutputFile out(argv[1], header);
    out.setFrameBuffer(fb);
    out.writePixels(y1 - y0 + 1);
    std::printf("exr_composite: %s, rows %d-%d of %d sources\n", argv[1], y0, y1, argc - 2);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exr_composite: %s\n", e.what());
    return 1;
  }
}
