#include "procedural_scene.hpp"

#include <algorithm>
#include <cmath>

namespace procedural {
namespace {

Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
Vec3 normalised(Vec3 a) { return a * (1.0 / std::sqrt(dot(a, a))); }

/// splitmix64: a fixed sequence on every platform, unlike the standard distributions.
struct Random {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1p-53; }
};

std::array<float, 3> mono(float a) { return {a, a, a}; }

/// The direction diffuse shading is lit from (only for the fragments' colours).
const Vec3 kShadeDirection = normalised({-0.4, 0.7, -0.6});

/// A fragment before its depth is rounded to float.
struct Crossing {
  double t;
  Fragment fragment;
};

Fragment surface(const Sphere& s, const Ray& ray, double t) {
  const Vec3 normal = (ray.origin + ray.direction * t - s.centre) * (1.0 / s.radius);
  const double shade = 0.25 + 0.75 * std::max(0.0, dot(normal, kShadeDirection));
  Fragment f;
  f.alpha = s.alpha;
  f.coloured = s.coloured;
  f.pass = s.pass;
  f.cutout = s.pass == Pass::Holdouts;
  if (!f.cutout) {
    // Premultiplied and at most the lane's alpha, so every composite stays within [0, 1].
    for (int c = 0; c < 3; ++c) f.rgb[c] = float(double(s.albedo[c]) * shade * double(s.alpha[c]));
  }
  return f;
}

}  // namespace

Scene make_scene() {
  Scene scene;
  auto add = [&](Vec3 c, double r, std::array<float, 3> albedo, std::array<float, 3> alpha, bool coloured,
                 Pass pass) { scene.spheres.push_back({c, r, albedo, alpha, coloured, pass}); };
  // Opaque.
  add({-1.5, -0.5, 9.0}, 1.2, {0.9f, 0.25f, 0.2f}, mono(1.0f), false, Pass::Spheres);
  add({1.8, 0.6, 11.0}, 1.4, {0.2f, 0.35f, 0.9f}, mono(1.0f), false, Pass::Spheres);
  // Semi-transparent, mono and coloured alpha (glass that passes red, stops blue).
  add({0.2, -0.2, 7.0}, 1.0, {0.3f, 0.85f, 0.35f}, mono(0.4f), false, Pass::Spheres);
  add({-0.6, 0.9, 6.0}, 0.8, {0.8f, 0.8f, 0.9f}, {0.15f, 0.45f, 0.7f}, true, Pass::Spheres);
  // Holdout mattes: an opaque one, and a partial one in front of the fog.
  add({1.0, -1.0, 8.0}, 0.7, {}, mono(1.0f), false, Pass::Holdouts);
  add({-2.3, 1.2, 5.2}, 0.5, {}, mono(0.6f), false, Pass::Holdouts);
  // Particles: tiny, faint spheres; every eighth one is a holdout.
  Random random{20261213};
  for (int i = 0; i < 240; ++i) {
    const Vec3 c{random.uniform(-3.0, 3.0), random.uniform(-2.0, 2.0), random.uniform(4.5, 13.0)};
    const double r = random.uniform(0.04, 0.12);
    const bool holdout = i % 8 == 7;
    const float a = float(holdout ? random.uniform(0.5, 0.9) : random.uniform(0.08, 0.3));
    const std::array<float, 3> albedo{float(random.uniform(0.3, 1.0)), float(random.uniform(0.3, 1.0)),
                                      float(random.uniform(0.3, 1.0))};
    add(c, r, holdout ? std::array<float, 3>{} : albedo, mono(a), false,
        holdout ? Pass::Holdouts : Pass::Particles);
  }
  // Low fog in the lower half of the frame; optical depth at most about 1.4 along any ray
  // through it, so 1 - α stays well away from 0 in float.
  scene.fog = FogBox{{-3.5, -2.5, 5.0}, {3.5, 0.3, 12.5}, 0.15, {0.7f, 0.75f, 0.8f}};
  return scene;
}

Ray View::ray(uint32_t x, uint32_t y, uint32_t sx, uint32_t sy) const {
  const double u = (double(x) + (double(sx) + 0.5) / double(subpixels)) * pixel_size;
  const double v = (double(y) + (double(sy) + 0.5) / double(subpixels)) * pixel_size;
  return {origin + right * u - up * v, forward};
}

View camera() {
  View v;
  v.origin = {-3.0, 2.0, 0.0};
  v.right = {1, 0, 0};
  v.up = {0, 1, 0};
  v.forward = {0, 0, 1};
  v.pixel_size = 1.0 / 16.0;
  v.width = 96;
  v.height = 64;
  v.subpixels = 2;
  return v;
}

View light() {
  View v;
  v.forward = normalised({0.35, -1.0, 0.25});
  v.right = normalised(cross({0, 0, 1}, v.forward));
  v.up = cross(v.forward, v.right);
  v.width = 64;
  v.height = 64;
  v.pixel_size = 11.0 / 64.0;
  const Vec3 centre{0.0, 0.0, 8.5};
  const double half = 0.5 * v.pixel_size * double(v.width);
  v.origin = centre - v.forward * 15.0 - v.right * half + v.up * half;
  return v;
}

std::vector<double> crossings(const Sphere& sphere, const Ray& ray) {
  const Vec3 oc = ray.origin - sphere.centre;
  const double b = dot(oc, ray.direction);
  const double disc = b * b - (dot(oc, oc) - sphere.radius * sphere.radius);
  std::vector<double> t;
  if (disc <= 0) return t;  // a miss, or a graze that crosses nothing
  const double s = std::sqrt(disc);
  for (double c : {-b - s, -b + s}) {
    if (c > 0) t.push_back(c);
  }
  return t;
}

bool fog_interval(const FogBox& fog, const Ray& ray, double& t0, double& t1) {
  t0 = 0;
  t1 = INFINITY;
  const double o[3] = {ray.origin.x, ray.origin.y, ray.origin.z};
  const double d[3] = {ray.direction.x, ray.direction.y, ray.direction.z};
  const double lo[3] = {fog.lo.x, fog.lo.y, fog.lo.z}, hi[3] = {fog.hi.x, fog.hi.y, fog.hi.z};
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double near = (lo[a] - o[a]) / d[a], far = (hi[a] - o[a]) / d[a];
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
  }
  return t1 > t0;
}

std::vector<Fragment> trace(const Scene& scene, const Ray& ray, FogAs fog, double fog_step, std::size_t* nudged) {
  std::vector<Crossing> hits;
  for (const Sphere& s : scene.spheres) {
    for (double t : crossings(s, ray)) hits.push_back({t, surface(s, ray, t)});
  }
  double t0 = 0, t1 = 0;
  if (fog == FogAs::Slices && fog_interval(scene.fog, ray, t0, t1)) {
    const double n = std::ceil((t1 - t0) / fog_step);
    const double dz = (t1 - t0) / n;
    Fragment f;
    f.pass = Pass::Fog;
    const float a = float(-std::expm1(-scene.fog.sigma * dz));
    f.alpha = mono(a);
    for (int c = 0; c < 3; ++c) f.rgb[c] = float(double(scene.fog.albedo[c]) * double(a));
    for (int k = 0; k < int(n); ++k) hits.push_back({t0 + (k + 0.5) * dz, f});
  }
  std::stable_sort(hits.begin(), hits.end(), [](const Crossing& a, const Crossing& b) { return a.t < b.t; });
  std::vector<Fragment> out;
  out.reserve(hits.size());
  for (Crossing& h : hits) {
    h.fragment.z = float(h.t);
    if (!out.empty() && !(h.fragment.z > out.back().z)) {
      h.fragment.z = std::nextafter(out.back().z, INFINITY);
      if (nudged) ++*nudged;
    }
    out.push_back(h.fragment);
  }
  return out;
}

std::vector<std::vector<Fragment>> render(const Scene& scene, const View& view, double fog_step,
                                          std::size_t* nudged) {
  std::vector<std::vector<Fragment>> out(std::size_t(view.columns()) * view.rows());
  const uint32_t s = view.subpixels;
  for (uint32_t y = 0; y < view.height; ++y) {
    for (uint32_t x = 0; x < view.width; ++x) {
      for (uint32_t sy = 0; sy < s; ++sy) {
        for (uint32_t sx = 0; sx < s; ++sx) {
          const std::size_t i = std::size_t(y * s + sy) * view.columns() + x * s + sx;
          out[i] = trace(scene, view.ray(x, y, sx, sy), FogAs::Slices, fog_step, nudged);
        }
      }
    }
  }
  return out;
}

}  // namespace procedural
