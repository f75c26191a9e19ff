// Deep shadow maps of the procedural scene seen from a light agree with a ray-marched oracle:
// along each light ray, (1 - α) for every surface crossing before the lookup depth and
// exp(-σ · path length in the fog before it), straight from the analytic scene. The map gets
// the fog as one exponential volume sample per light pixel, so it is exact up to float
// storage; compression may add at most its tolerance.
#include "procedural_scene.hpp"

#include <deepcut.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <memory>
#include <vector>

namespace {

using procedural::Fragment;
using procedural::Ray;
using procedural::View;
using Rgb = std::array<double, 3>;

constexpr double kEps = 0x1p-24;  // float unit roundoff (half an ulp of 1 is 2^-24 relative)

/// The oracle: transmittance per lane at `depth` along `ray` through the analytic scene.
Rgb oracle(const procedural::Scene& scene, const Ray& ray, double depth) {
  Rgb t{1, 1, 1};
  for (const procedural::Sphere& s : scene.spheres) {
    for (double c : procedural::crossings(s, ray)) {
      if (c > depth) continue;
      for (int l = 0; l < 3; ++l) t[l] *= 1 - double(s.alpha[l]);
    }
  }
  double t0 = 0, t1 = 0;
  if (procedural::fog_interval(scene.fog, ray, t0, t1)) {
    const double inside = std::clamp(depth - t0, 0.0, t1 - t0);
    for (double& l : t) l *= std::exp(-scene.fog.sigma * inside);
  }
  return t;
}

/// The distance from `depth` to the nearest surface crossing along `ray`.
double clearance(const procedural::Scene& scene, const Ray& ray, double depth) {
  double d = INFINITY;
  for (const procedural::Sphere& s : scene.spheres) {
    for (double c : procedural::crossings(s, ray)) d = std::min(d, std::fabs(c - depth));
  }
  return d;
}

/// What the light sees, as a deep image: every surface crossing (holdouts too: they are real
/// objects and cast shadows) a point sample with coloured alpha, and the fog one exponential
/// volume [t0, t1) per pixel.
struct LightImage {
  std::vector<uint32_t> counts;
  std::vector<float> z, zback, alpha[3];
  std::size_t points_in_fog = 0;  // most surface crossings inside one pixel's fog volume
  double deepest = 0;             // largest depth stored
  double thickest = 0;            // largest fog alpha

  LightImage(const procedural::Scene& scene, const View& view) {
    for (uint32_t y = 0; y < view.height; ++y) {
      for (uint32_t x = 0; x < view.width; ++x) {
        const Ray ray = view.ray(x, y, 0, 0);
        const std::vector<Fragment> frags =
            procedural::trace(scene, ray, procedural::FogAs::Omitted, 0, nullptr);
        uint32_t n = 0;
        double t0 = 0, t1 = 0;
        const bool fog = procedural::fog_interval(scene.fog, ray, t0, t1);
        std::size_t inside = 0;
        for (const Fragment& f : frags) {
          push(f.z, f.z, f.alpha);
          ++n;
          inside += fog && f.z > t0 && f.z < t1;
        }
        if (fog) {
          const float a = float(-std::expm1(-scene.fog.sigma * (t1 - t0)));
          push(float(t0), float(t1), {a, a, a});
          ++n;
          thickest = std::max(thickest, double(a));
        }
        points_in_fog = std::max(points_in_fog, inside);
        counts.push_back(n);
      }
    }
    for (float d : zback) deepest = std::max(deepest, double(d));
  }

  void push(float front, float back, std::array<float, 3> a) {
    z.push_back(front);
    zback.push_back(back);
    for (int l = 0; l < 3; ++l) alpha[l].push_back(a[l]);
  }

  deepcut::Image image(const View& view) const {
    const DeepcutChannel ch[5] = {
        deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, z.data()),
        deepcut::contiguous_channel("ZBack", DEEPCUT_TYPE_FLOAT, zback.data()),
        deepcut::contiguous_channel("AR", DEEPCUT_TYPE_FLOAT, alpha[0].data()),
        deepcut::contiguous_channel("AG", DEEPCUT_TYPE_FLOAT, alpha[1].data()),
        deepcut::contiguous_channel("AB", DEEPCUT_TYPE_FLOAT, alpha[2].data()),
    };
    DeepcutImageDesc d{};
    d.window = DeepcutWindow{0, 0, int32_t(view.width) - 1, int32_t(view.height) - 1};
    d.counts = counts.data();
    d.channels = ch;
    d.channel_count = 5;
    d.value_policy = DEEPCUT_VALUES_REJECT;
    return deepcut::Image::create(d);
  }

  /// What float storage may cost a lookup, against the oracle's doubles. Surface alphas are
  /// floats already and products are taken in double (1e-15). The fog: its alpha is rounded
  /// (2^-24 relative on α, so on 1 - α at most 2^-24 α / (1 - α) relative), and so is each
  /// piece when the map splits the volume at the surface points inside it (one more rounding
  /// per piece); inside the volume the lookup's fraction x = (z - Z)/(ZBack - Z) is off by the
  /// rounding of Z and ZBack, 2^-24 · deepest each, which moves σ·x·L by 2σ·2^-24·deepest.
  /// Transmittances are ≤ 1, so these relative bounds are absolute ones.
  double allowance(double sigma) const {
    const double per_rounding = kEps * thickest / (1 - thickest);
    return double(points_in_fog + 2) * per_rounding + 2 * sigma * kEps * deepest + 1e-12;
  }
};

struct ShadowOracle : ::testing::Test {
  static void SetUpTestSuite() {
    scene = new procedural::Scene(procedural::make_scene());
    view = new View(procedural::light());
    light = new LightImage(*scene, *view);
  }
  static void TearDownTestSuite() {
    delete light;
    delete view;
    delete scene;
  }
  static inline procedural::Scene* scene = nullptr;
  static inline View* view = nullptr;
  static inline LightImage* light = nullptr;
};

TEST_F(ShadowOracle, OracleAgreesWithTheFlattenedLightView) {
  // Behind everything the transmittance is 1 - the flattened coloured alpha: a check of the
  // scene-from-the-light code and the oracle with no shadow map involved. Flattening rounds
  // each alpha to float once more (2^-24).
  const deepcut::Image image = light->image(*view);
  const deepcut::Flat flat = deepcut::flatten(image);
  const char* const names[3] = {"AR", "AG", "AB"};
  const double tol = light->allowance(scene->fog.sigma) + kEps;
  double worst = 0;
  std::size_t shadowed = 0;
  for (int l = 0; l < 3; ++l) {
    const std::vector<float> a = flat.read(names[l]);
    for (uint32_t y = 0; y < view->height; ++y) {
      for (uint32_t x = 0; x < view->width; ++x) {
        const double want = oracle(*scene, view->ray(x, y, 0, 0), INFINITY)[l];
        const double got = 1 - double(a[y * view->width + x]);
        worst = std::max(worst, std::fabs(got - want));
        shadowed += want < 0.5;
      }
    }
  }
  EXPECT_LE(worst, tol);
  EXPECT_GT(shadowed, 1000u);  // the light view is not empty
  std::cout << "[figures] shadow oracle vs flattened light view (" << view->width << "x" << view->height
            << ", " << image.total_samples() << " samples): max |T| difference " << worst << " (allowance "
            << tol << ")" << std::endl;
}

/// A lookup and the oracle's answer for it.
struct Query {
  int32_t x, y;
  float z;
  Rgb want;
};

/// splitmix64, so the queries are the same on every platform.
double next_uniform(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return double((z ^ (z >> 31)) >> 11) * 0x1p-53;
}

/// Minimum distance between a lookup depth and a surface crossing: a float depth rounds by at
/// most 2^-24 · 30 ≈ 2e-6 here, so a lookup this far from every crossing sees the same side
/// of it in the map as in the oracle.
constexpr double kClearance = 1e-4;

/// `n` lookups at pixel centres, depths uniform from in front of the scene to behind it.
std::vector<Query> queries(const procedural::Scene& scene, const View& view, double deepest, std::size_t n) {
  std::vector<Query> out;
  uint64_t state = 99;
  while (out.size() < n) {
    Query q;
    q.x = int32_t(next_uniform(state) * view.width);
    q.y = int32_t(next_uniform(state) * view.height);
    q.z = float(next_uniform(state) * (deepest + 2));
    const Ray ray = view.ray(uint32_t(q.x), uint32_t(q.y), 0, 0);
    if (clearance(scene, ray, q.z) < kClearance) continue;
    q.want = oracle(scene, ray, q.z);
    out.push_back(q);
  }
  return out;
}

struct Measured {
  double worst = 0;
  std::size_t shadowed = 0;  // lookups with some lane below 0.99
};

Measured measure(const deepcut::ShadowMap& map, const std::vector<Query>& qs) {
  Measured m;
  for (const Query& q : qs) {
    const Rgb got = map.transmittance(q.x, q.y, q.z);
    for (int l = 0; l < 3; ++l) m.worst = std::max(m.worst, std::fabs(got[l] - q.want[l]));
    m.shadowed += std::min({q.want[0], q.want[1], q.want[2]}) < 0.99;
  }
  return m;
}

constexpr std::size_t kQueries = 20000;

TEST_F(ShadowOracle, ExactMapMatchesTheOracle) {
  const deepcut::Image image = light->image(*view);
  const deepcut::ShadowMap map = deepcut::ShadowMap::from_image(image);
  const std::vector<Query> qs = queries(*scene, *view, light->deepest, kQueries);
  const Measured m = measure(map, qs);
  const double tol = light->allowance(scene->fog.sigma);
  EXPECT_LE(m.worst, tol);
  EXPECT_GT(m.shadowed, kQueries / 10);  // many of the checks are not trivially 1
  std::cout << "[figures] shadow map vs oracle, uncompressed: " << image.total_samples() << " samples, "
            << kQueries << " lookups (" << m.shadowed << " shadowed), max |T - oracle| " << m.worst
            << " (allowance " << tol << ")" << std::endl;
}

TEST_F(ShadowOracle, FilteredLookupsMatchTheBilinearOracle) {
  // deepcut_shadow_filtered weights the lookups of the four nearest pixel centres bilinearly;
  // the oracle does the same with its own lookups along those four rays (1 outside the map).
  const deepcut::Image image = light->image(*view);
  const deepcut::ShadowMap map = deepcut::ShadowMap::from_image(image);
  const double tol = light->allowance(scene->fog.sigma);
  uint64_t state = 5;
  double worst = 0;
  std::size_t n = 0;
  while (n < 5000) {
    const double u = next_uniform(state) * view->width, v = next_uniform(state) * view->height;
    const float z = float(next_uniform(state) * (light->deepest + 2));
    const double fx = u - 0.5, fy = v - 0.5;
    const double x0 = std::floor(fx), y0 = std::floor(fy), wx = fx - x0, wy = fy - y0;
    Rgb want{0, 0, 0};
    bool clear = true;
    for (int k = 0; k < 4; ++k) {
      const int dx = k & 1, dy = k >> 1;
      const double w = (dx ? wx : 1 - wx) * (dy ? wy : 1 - wy);
      const int x = int(x0) + dx, y = int(y0) + dy;
      Rgb t{1, 1, 1};
      if (x >= 0 && y >= 0 && x < int(view->width) && y < int(view->height)) {
        const Ray ray = view->ray(uint32_t(x), uint32_t(y), 0, 0);
        clear = clear && clearance(*scene, ray, z) >= kClearance;
        t = oracle(*scene, ray, z);
      }
      for (int l = 0; l < 3; ++l) want[l] += w * t[l];
    }
    if (!clear) continue;
    ++n;
    const Rgb got = map.filtered(u, v, z);
    for (int l = 0; l < 3; ++l) worst = std::max(worst, std::fabs(got[l] - want[l]));
  }
  EXPECT_LE(worst, tol);
  std::cout << "[figures] shadow map vs oracle, bilinear lookups: max |T - oracle| " << worst << " over " << n
            << " lookups" << std::endl;
}

/// Compresses a shadow map to `tau` with deepcut_shadow_compress (every transmittance within
/// τ of the map's at every float depth; the result is a map of the linear model it is
/// written in); checks the report and that the lookups stay within τ + `allowance` of the
/// oracle.
void check_compressed(const deepcut::ShadowMap& exact, const std::vector<Query>& qs, double tau,
                      double allowance, const char* what) {
  DeepcutReduction report{};
  const deepcut::ShadowMap map = exact.compress(tau, &report);
  const deepcut::Image compressed = map.image();
  const deepcut::Image visibility = exact.image();
  const Measured got = measure(map, qs);
  EXPECT_LE(report.max_error, tau) << what;
  EXPECT_EQ(report.samples_in, visibility.total_samples()) << what;
  EXPECT_EQ(report.samples_out, compressed.total_samples()) << what;
  EXPECT_LE(got.worst, tau + allowance) << what << ", tolerance " << tau;
  std::cout << "[figures] shadow map vs oracle, " << what << ", compressed to " << tau << ": samples "
            << report.samples_in << " -> " << report.samples_out << ", reported max error " << report.max_error
            << ", measured max |T - oracle| " << got.worst << " (allowed " << tau + allowance << ")" << std::endl;
}

TEST_F(ShadowOracle, CompressedMapsStayWithinTheirTolerance) {
  // The exact map holds about one sample per pixel, each fog volume an exponential curve;
  // written in the linear model that curve needs several ramps, so here compression may add
  // samples: what is checked is the error.
  const deepcut::Image image = light->image(*view);
  const std::vector<Query> qs = queries(*scene, *view, light->deepest, kQueries);
  const deepcut::ShadowMap exact = deepcut::ShadowMap::from_image(image);
  for (double tau : {1e-3, 1e-2}) check_compressed(exact, qs, tau, light->allowance(scene->fog.sigma), "exact");
}

TEST_F(ShadowOracle, CompositorMapMatchesTheOracleWithinOneSlice) {
  // The same light view through a recording compositor (one subpixel per light pixel), the
  // fog as point slices of thickness dz ≤ kStep at their middles. A lookup depth is then at
  // most dz/2 (plus float rounding of the slice depths) off in fog path length, so the map may
  // differ from the oracle by 1 - exp(-σ(dz/2 + 2^-24·deepest)), plus one alpha rounding per
  // slice (2^-24 relative on 1 - α of a thin slice), plus the float allowance of the exact map.
  constexpr double kStep = 0.25;
  const char* names[3] = {"R", "G", "B"};
  DeepcutCompositor* raw = nullptr;
  deepcut::check(deepcut_compositor_new(view->width, view->height, 1, names, 3, 0, 1, &raw));
  const std::unique_ptr<DeepcutCompositor, decltype(&deepcut_compositor_free)> c(raw, &deepcut_compositor_free);
  std::size_t most = 0;
  for (uint32_t y = 0; y < view->height; ++y) {
    for (uint32_t x = 0; x < view->width; ++x) {
      const std::vector<Fragment> frags =
          procedural::trace(*scene, view->ray(x, y, 0, 0), procedural::FogAs::Slices, kStep, nullptr);
      most = std::max(most, frags.size());
      for (const Fragment& f : frags) {
        deepcut::check(deepcut_compositor_add(c.get(), x, y, 0, 0, f.z, f.rgb.data(), 3, f.alpha.data(),
                                              f.coloured ? 3 : 1, f.cutout));
      }
    }
  }
  const deepcut::ShadowMap map = deepcut::ShadowMap::from_compositor(c.get());
  const std::vector<Query> qs = queries(*scene, *view, light->deepest, kQueries);
  const Measured got = measure(map, qs);
  const double sigma = scene->fog.sigma;
  const double tol = -std::expm1(-sigma * (kStep / 2 + kEps * light->deepest)) + double(most) * kEps +
                     light->allowance(sigma);
  EXPECT_LE(got.worst, tol);
  // The fog slices are what compression is for: many thin steps, a few ramps.
  for (double tau : {1e-3, 1e-2}) check_compressed(map, qs, tau, tol, "fog in slices");
  std::cout << "[figures] shadow map from the compositor (fog in slices of at most " << kStep
            << ") vs oracle: max |T - oracle| " << got.worst << " (allowance " << tol << ")" << std::endl;
}

}  // namespace
