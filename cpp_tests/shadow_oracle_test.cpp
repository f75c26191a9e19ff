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

}  // namespace
