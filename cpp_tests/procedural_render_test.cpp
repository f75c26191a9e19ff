// Render-time cutouts agree with deep cutouts on a procedural scene: the same fragments fed to
// the streaming compositor (path A) and stored as one deep image per pass, merged and cut by
// the holdout pass (path B), give the same pixels; and both agree with a plain front-to-back
// loop over the fragments written here.
#include "procedural_scene.hpp"

#include <deepcut.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace {

using procedural::Fragment;
using procedural::Pass;
using procedural::View;
using Subpixels = std::vector<std::vector<Fragment>>;

// Every value compared is in [0, 1] (premultiplied colour never exceeds its lane's alpha, and
// the weights are transmittances). Both paths accumulate in double (relative error about
// n·2^-53 for a few dozen fragments, below 1e-14) and round once to float, 2^-25 each; box filtering
// four float subpixels in double adds nothing measurable. So two results differ by at most
// 2^-24 ≈ 6e-8 plus coloured-alpha storage (below); 1e-6 leaves a wide margin and still fails
// on any real disagreement (the faintest particle fragment alone changes an unobstructed
// pixel by more than 1e-3).
constexpr double kTolerance = 1e-6;

const char* const kColour[3] = {"R", "G", "B"};
const char* const kCompared[7] = {"R", "G", "B", "A", "AR", "AG", "AB"};

using Compositor = std::unique_ptr<DeepcutCompositor, decltype(&deepcut_compositor_free)>;

/// splitmix64, for a shuffle that is the same on every platform.
uint64_t next_random(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Path A: the fragments through deepcut's compositor, `subpixels` per pixel side (1: one
/// compositor pixel per subpixel of the view). Unsorted arrival feeds them in shuffled order;
/// `record` keeps them for finish_deep (else front-to-back arrival stores nothing).
Compositor feed(const Subpixels& subs, const View& view, uint32_t subpixels, bool unsorted, bool record) {
  const char* names[3] = {"R", "G", "B"};
  DeepcutCompositor* raw = nullptr;
  const uint32_t w = view.columns() / subpixels, h = view.rows() / subpixels;
  deepcut::check(deepcut_compositor_new(w, h, subpixels, names, 3, unsorted, record, &raw));
  Compositor c(raw, &deepcut_compositor_free);
  std::vector<std::pair<uint32_t, uint32_t>> order;  // (subpixel, fragment)
  for (uint32_t i = 0; i < subs.size(); ++i) {
    for (uint32_t k = 0; k < subs[i].size(); ++k) order.emplace_back(i, k);
  }
  if (unsorted) {
    uint64_t state = 7;
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[next_random(state) % i]);
  }
  for (auto [i, k] : order) {
    const Fragment& f = subs[i][k];
    const uint32_t col = i % view.columns(), row = i / view.columns();
    deepcut::check(deepcut_compositor_add(c.get(), col / subpixels, row / subpixels, col % subpixels,
                                          row % subpixels, f.z, f.rgb.data(), 3, f.alpha.data(),
                                          f.coloured ? 3 : 1, f.cutout));
  }
  return c;
}

deepcut::Flat finish(DeepcutCompositor* c) {
  DeepcutFlat* out = nullptr;
  deepcut::check(deepcut_compositor_finish(c, &out));
  return deepcut::Flat(out);
}

/// One pass as a deep image of point samples at subpixel resolution. The spheres pass carries
/// coloured alpha (AR, AG, AB and no A, so its mono lane is their mean, as in the compositor);
/// the others mono A; holdouts no colour.
deepcut::Image pass_image(const Subpixels& subs, const View& view, Pass pass) {
  std::vector<uint32_t> counts;
  std::vector<float> z, rgb[3], alpha[3];
  for (const auto& frags : subs) {
    uint32_t n = 0;
    for (const Fragment& f : frags) {
      if (f.pass != pass) continue;
      ++n;
      z.push_back(f.z);
      for (int c = 0; c < 3; ++c) {
        rgb[c].push_back(f.rgb[c]);
        alpha[c].push_back(f.alpha[c]);
      }
    }
    counts.push_back(n);
  }
  std::vector<DeepcutChannel> ch{deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, z.data())};
  if (pass == Pass::Spheres) {
    for (int c = 0; c < 3; ++c) {
      static const char* const names[3] = {"AR", "AG", "AB"};
      ch.push_back(deepcut::contiguous_channel(names[c], DEEPCUT_TYPE_FLOAT, alpha[c].data()));
    }
  } else {
    ch.push_back(deepcut::contiguous_channel("A", DEEPCUT_TYPE_FLOAT, alpha[0].data()));
  }
  if (pass != Pass::Holdouts) {
    for (int c = 0; c < 3; ++c) {
      ch.push_back(deepcut::contiguous_channel(kColour[c], DEEPCUT_TYPE_FLOAT, rgb[c].data()));
    }
  }
  DeepcutImageDesc d{};
  d.window = DeepcutWindow{0, 0, int32_t(view.columns()) - 1, int32_t(view.rows()) - 1};
  d.counts = counts.data();
  d.channels = ch.data();
  d.channel_count = ch.size();
  d.value_policy = DEEPCUT_VALUES_REJECT;
  return deepcut::Image::create(d);
}

struct Passes {
  deepcut::Image spheres, particles, fog, holdouts;
  explicit Passes(const Subpixels& s, const View& v)
      : spheres(pass_image(s, v, Pass::Spheres)),
        particles(pass_image(s, v, Pass::Particles)),
        fog(pass_image(s, v, Pass::Fog)),
        holdouts(pass_image(s, v, Pass::Holdouts)) {}
};

/// Channel `name` of a subpixel-resolution result, box filtered to `s`×`s` pixels, in double.
std::vector<double> box(const deepcut::Flat& flat, const std::string& name, const View& view, uint32_t s) {
  const std::vector<float> v = flat.read(name);
  const uint32_t w = view.columns() / s, h = view.rows() / s;
  std::vector<double> out(std::size_t(w) * h, 0.0);
  for (uint32_t row = 0; row < view.rows(); ++row) {
    for (uint32_t col = 0; col < view.columns(); ++col) {
      out[std::size_t(row / s) * w + col / s] += double(v[std::size_t(row) * view.columns() + col]) / double(s * s);
    }
  }
  return out;
}

/// The largest |a - b| over the compared channels; `a` at subpixel resolution is box filtered
/// by `s` (1: no filtering), `b` is at pixel resolution.
double max_difference(const deepcut::Flat& a, uint32_t s, const deepcut::Flat& b, const View& view) {
  double worst = 0;
  for (const char* c : kCompared) {
    const std::vector<double> x = box(a, c, view, s);
    const std::vector<float> y = b.read(c);
    EXPECT_EQ(x.size(), y.size()) << c;
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) worst = std::max(worst, std::fabs(x[i] - y[i]));
  }
  return worst;
}

/// An independent reference per subpixel, straight from the fragment list: front to back, each
/// fragment (element or holdout) attenuates what is behind it; an element is seen through
/// everything in front of it. Channels in kCompared order; A is the mean of the lanes.
std::vector<std::array<double, 7>> reference(const Subpixels& subs) {
  std::vector<std::array<double, 7>> out(subs.size());
  for (std::size_t i = 0; i < subs.size(); ++i) {
    std::array<double, 4> trans{1, 1, 1, 1};  // R, G, B, mono
    std::array<double, 7> acc{};
    for (const Fragment& f : subs[i]) {
      const std::array<double, 4> a{f.alpha[0], f.alpha[1], f.alpha[2],
                                    (double(f.alpha[0]) + f.alpha[1] + f.alpha[2]) / 3};
      if (!f.cutout) {
        for (int c = 0; c < 3; ++c) {
          acc[c] += trans[c] * f.rgb[c];
          acc[4 + c] += trans[c] * a[c];
        }
        acc[3] += trans[3] * a[3];
      }
      for (int l = 0; l < 4; ++l) trans[l] *= 1 - a[l];
    }
    out[i] = acc;
  }
  return out;
}

double max_difference_to_reference(const deepcut::Flat& flat, const Subpixels& subs, const View& view, uint32_t s) {
  const std::vector<std::array<double, 7>> ref = reference(subs);
  const uint32_t w = view.columns() / s;
  double worst = 0;
  for (int c = 0; c < 7; ++c) {
    const std::vector<float> v = flat.read(kCompared[c]);
    std::vector<double> r(v.size(), 0.0);
    for (std::size_t i = 0; i < subs.size(); ++i) {
      const uint32_t col = uint32_t(i % view.columns()), row = uint32_t(i / view.columns());
      r[std::size_t(row / s) * w + col / s] += ref[i][c] / double(s * s);
    }
    for (std::size_t i = 0; i < v.size(); ++i) worst = std::max(worst, std::fabs(r[i] - v[i]));
  }
  return worst;
}

deepcut::Flat deep_path(const Passes& p) {
  return deepcut::composite({{p.spheres, DEEPCUT_PART_ELEMENT},
                             {p.particles, DEEPCUT_PART_ELEMENT},
                             {p.fog, DEEPCUT_PART_ELEMENT},
                             {p.holdouts, DEEPCUT_PART_HOLDOUT}});
}

struct ProceduralRender : ::testing::Test {
  static void SetUpTestSuite() {
    view = new View(procedural::camera());
    fragments = new Subpixels(procedural::render(procedural::make_scene(), *view, kFogStep, &nudged));
    passes = new Passes(*fragments, *view);
  }
  static void TearDownTestSuite() {
    delete passes;
    delete fragments;
    delete view;
  }
  static constexpr double kFogStep = 0.5;
  static inline View* view = nullptr;
  static inline Subpixels* fragments = nullptr;
  static inline Passes* passes = nullptr;
  static inline std::size_t nudged = 0;

  static std::size_t fragment_count() {
    std::size_t n = 0;
    for (const auto& f : *fragments) n += f.size();
    return n;
  }
};

TEST_F(ProceduralRender, ExercisesWhatItShould) {
  // The comparisons below mean something only if the scene has every kind of fragment, with
  // depths deep enough per subpixel, and coloured alpha and cutouts that change pixels.
  std::size_t per_pass[procedural::kPassCount] = {}, coloured = 0, deepest = 0;
  for (const auto& f : *fragments) {
    deepest = std::max(deepest, f.size());
    for (const Fragment& g : f) {
      ++per_pass[std::size_t(g.pass)];
      coloured += g.coloured;
    }
  }
  for (std::size_t n : per_pass) EXPECT_GT(n, 1000u);
  EXPECT_GT(coloured, 1000u);
  EXPECT_GE(deepest, 20u);
  const Passes& p = *passes;
  const deepcut::Flat cut = deep_path(p);
  const deepcut::Flat uncut = deepcut::merge_flat({p.spheres, p.particles, p.fog});
  const std::vector<float> a = cut.read("A"), b = uncut.read("A"), ar = cut.read("AR"), ab = cut.read("AB");
  std::size_t held_out = 0, tinted = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    held_out += b[i] - a[i] > 0.5f;
    tinted += std::fabs(ar[i] - ab[i]) > 0.1f;
  }
  EXPECT_GT(held_out, 250u);
  EXPECT_GT(tinted, 500u);
  std::cout << "[figures] procedural scene: " << view->columns() << "x" << view->rows() << " subpixels, "
            << fragment_count() << " fragments (spheres " << per_pass[0] << ", particles " << per_pass[1]
            << ", fog " << per_pass[2] << ", holdouts " << per_pass[3] << "), at most " << deepest
            << " per subpixel, " << nudged << " depths nudged apart" << std::endl;
}

TEST_F(ProceduralRender, CompositorAgreesWithTheDeepPath) {
  const Passes& p = *passes;
  const deepcut::Flat deep = deep_path(p);
  const uint32_t s = view->subpixels;
  for (bool unsorted : {false, true}) {
    const char* arrival = unsorted ? "unsorted" : "front-to-back";
    // Pixels of s×s subpixels, filtered by the compositor and by this test.
    const Compositor c = feed(*fragments, *view, s, unsorted, false);
    const deepcut::Flat a = finish(c.get());
    const double filtered = max_difference(deep, s, a, *view);
    // One compositor pixel per subpixel: no filtering anywhere.
    const Compositor c1 = feed(*fragments, *view, 1, unsorted, false);
    const deepcut::Flat a1 = finish(c1.get());
    const double unfiltered = max_difference(deep, 1, a1, *view);
    const double ref_a = max_difference_to_reference(a, *fragments, *view, s);
    const double ref_b = max_difference_to_reference(deep, *fragments, *view, 1);
    EXPECT_LE(filtered, kTolerance) << arrival;
    EXPECT_LE(unfiltered, kTolerance) << arrival;
    EXPECT_LE(ref_a, kTolerance) << arrival;
    EXPECT_LE(ref_b, kTolerance) << arrival;
    std::cout << "[figures] procedural render, " << arrival << " arrival: max |compositor - deep composite| "
              << filtered << " (" << s << "x" << s << " subpixels, box filtered), " << unfiltered
              << " (1 subpixel); vs front-to-back reference: compositor " << ref_a << ", deep " << ref_b
              << std::endl;
  }
}

TEST_F(ProceduralRender, RecordedFragmentsCutOutGiveTheCompositorsPixels) {
  // finish_deep stores a coloured fragment's mono alpha as the float of its lanes' mean (the
  // compositor keeps the double): 2^-25 relative on at most two glass fragments per subpixel,
  // far below kTolerance.
  const uint32_t s = view->subpixels;
  for (bool unsorted : {false, true}) {
    const Compositor c = feed(*fragments, *view, s, unsorted, true);
    const deepcut::Flat a = finish(c.get());
    DeepcutImage *e = nullptr, *h = nullptr;
    deepcut::check(deepcut_compositor_finish_deep(c.get(), &e, &h));
    const deepcut::Image elements(e), holdouts(h);
    const deepcut::Flat cut = deepcut::cutout(elements, {holdouts});
    const double d = max_difference(cut, s, a, *view);
    EXPECT_LE(d, kTolerance);
    std::cout << "[figures] procedural render, " << (unsorted ? "unsorted" : "front-to-back")
              << ": max |cutout(finish_deep elements by holdouts) - finish| " << d << std::endl;
  }
}

/// Σ parts − whole over the compared channels (all at subpixel resolution).
double max_add_error(const std::vector<const deepcut::Flat*>& parts, const deepcut::Flat& whole) {
  double worst = 0;
  for (const char* c : kCompared) {
    const std::vector<float> w = whole.read(c);
    std::vector<double> sum(w.size(), 0.0);
    for (const deepcut::Flat* p : parts) {
      const std::vector<std::string> names = p->channel_names();
      if (std::find(names.begin(), names.end(), c) == names.end()) continue;  // no colour: 0
      const std::vector<float> v = p->read(c);
      EXPECT_EQ(v.size(), w.size()) << c;
      for (std::size_t i = 0; i < std::min(v.size(), w.size()); ++i) sum[i] += v[i];
    }
    for (std::size_t i = 0; i < w.size(); ++i) worst = std::max(worst, std::fabs(sum[i] - w[i]));
  }
  return worst;
}

TEST_F(ProceduralRender, CutoutsOfElementsAndHoldoutsAddToTheMerge) {
  // Each side is a float rounding of a double result in [0, 1]: three roundings, < 1e-7.
  const Passes& p = *passes;
  const deepcut::Image elements = deepcut::merge({p.spheres, p.particles, p.fog});
  const deepcut::Flat seen = deepcut::cutout(elements, {p.holdouts});
  const deepcut::Flat hidden = deepcut::cutout(p.holdouts, {elements});
  const deepcut::Flat whole = deepcut::merge_flat({elements, p.holdouts});
  const double two = max_add_error({&seen, &hidden}, whole);
  EXPECT_LE(two, kTolerance);
  // Every pass cut by the other three: four roundings.
  const deepcut::Image* all[4] = {&p.spheres, &p.particles, &p.fog, &p.holdouts};
  std::vector<deepcut::Flat> cuts;
  for (int k = 0; k < 4; ++k) {
    deepcut::Images others;
    for (int j = 0; j < 4; ++j) {
      if (j != k) others.push_back(*all[j]);
    }
    cuts.push_back(deepcut::cutout(*all[k], others));
  }
  const deepcut::Flat merged = deepcut::merge_flat({p.spheres, p.particles, p.fog, p.holdouts});
  const double four = max_add_error({&cuts[0], &cuts[1], &cuts[2], &cuts[3]}, merged);
  EXPECT_LE(four, kTolerance);
  std::cout << "[figures] procedural ADD identity: |cut(E by H) + cut(H by E) - merge(E, H)| " << two
            << "; four passes each cut by the others vs merge " << four << std::endl;
}

}  // namespace
