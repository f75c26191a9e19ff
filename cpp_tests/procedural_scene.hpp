// A small deterministic procedural scene (spheres, coloured-alpha glass, particles, a fog box,
// holdout mattes) and an orthographic ray caster that turns it into per-subpixel fragments, as
// a renderer would hand them to deepcut's compositor. Seen from the camera or from a light.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace procedural {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

/// The deep image (render pass) a fragment belongs to.
enum class Pass : uint32_t { Spheres = 0, Particles = 1, Fog = 2, Holdouts = 3 };
inline constexpr std::size_t kPassCount = 4;

/// A sphere whose every surface crossing is a fragment of the given alpha (per lane R, G, B;
/// equal lanes for mono alpha). A holdout sphere only hides what is behind it.
struct Sphere {
  Vec3 centre;
  double radius = 0;
  std::array<float, 3> albedo{};
  std::array<float, 3> alpha{};
  bool coloured = false;
  Pass pass = Pass::Spheres;
};

/// An axis-aligned box of homogeneous fog: extinction `sigma` per unit length, premultiplied
/// colour `albedo · α` for a piece of opacity α.
struct FogBox {
  Vec3 lo, hi;
  double sigma = 0;
  std::array<float, 3> albedo{};
};

struct Scene {
  std::vector<Sphere> spheres;
  FogBox fog;
};

/// The scene: fixed objects plus particles from a fixed-seed generator (same on every platform).
Scene make_scene();

/// One fragment: depth along the view ray, premultiplied colour, alpha per lane.
struct Fragment {
  float z = 0;
  std::array<float, 3> rgb{};
  std::array<float, 3> alpha{};
  bool coloured = false;  // alpha given per lane (else the three lanes are equal)
  bool cutout = false;    // a holdout: hides what is behind, is not seen
  Pass pass = Pass::Spheres;
};

/// A ray `origin + t · direction` (unit direction: t is the distance, which is the depth).
struct Ray {
  Vec3 origin, direction;
};

/// An orthographic view: `width`×`height` pixels of `subpixels`² subpixels on a plane through
/// `origin`, spanned by `right` and `up` (pixel (0, 0) at the top left), looking along
/// `forward`; every object lies in front of the plane.
struct View {
  Vec3 origin, right, up, forward;
  double pixel_size = 0;
  uint32_t width = 0, height = 0, subpixels = 1;

  /// The ray through the centre of subpixel (`sx`, `sy`) of pixel (`x`, `y`).
  Ray ray(uint32_t x, uint32_t y, uint32_t sx, uint32_t sy) const;
  /// Subpixels across and down.
  uint32_t columns() const { return width * subpixels; }
  uint32_t rows() const { return height * subpixels; }
};

/// The camera: 96×64 pixels of 2×2 subpixels, looking along +z.
View camera();
/// The light: 64×64 pixels, one ray each, looking down and across the scene.
View light();

/// Ray parameters where `ray` crosses the sphere's surface (0, 1 or 2, ascending, t > 0).
std::vector<double> crossings(const Sphere& sphere, const Ray& ray);
/// The part [t0, t1] of `ray` inside the fog box; false when it misses.
bool fog_interval(const FogBox& fog, const Ray& ray, double& t0, double& t1);

/// How fog reaches the fragments.
enum class FogAs {
  /// Slices of thickness at most `fog_step`, each a point fragment at its middle.
  Slices,
  /// Left out: the caller makes it one exponential volume from fog_interval.
  Omitted,
};

/// Fragments along `ray`, front to back in strictly increasing float depth. Policy for
/// coincident depths: a fragment whose float depth equals or precedes the previous one's is
/// moved to the next float after it (counted in `*nudged`, if given), so every order is
/// unambiguous.
std::vector<Fragment> trace(const Scene& scene, const Ray& ray, FogAs fog, double fog_step,
                            std::size_t* nudged = nullptr);

/// Every subpixel's fragments, row-major over the subpixel grid (`view.columns()` across).
std::vector<std::vector<Fragment>> render(const Scene& scene, const View& view, double fog_step,
                                          std::size_t* nudged = nullptr);

}  // namespace procedural
