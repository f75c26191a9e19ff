#include "reference.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_set>

namespace bench::reference {

namespace {

using Real = long double;

struct Sample {
  Real z, zback, c[3], a;
  int input;
  uint64_t order;  // stored index within its input's pixel
  bool seen;
  bool point() const { return !(zback > z); }
};

std::vector<Sample> gather(const std::vector<const Deep*>& inputs, int x, int y, int seen) {
  std::vector<Sample> s;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const Deep& d = *inputs[i];
    const int64_t p = d.index(x, y);
    if (p < 0) continue;
    for (uint64_t k = d.first[std::size_t(p)]; k < d.first[std::size_t(p) + 1]; ++k) {
      const Real z = d.z[k];
      const Real zback = d.volumes() ? Real(d.zback[k]) : z;
      s.push_back({z, zback, {d.r[k], d.g[k], d.b[k]}, d.a[k], int(i), k, seen < 0 || seen == int(i)});
    }
  }
  return s;
}

struct Walk {
  Real out[4] = {0, 0, 0, 0};
  Real t = 1;  // transmittance in front of the current depth

  void emit(const Sample& s, Real colour_weight, Real alpha_weight) {
    if (!s.seen) return;
    for (int k = 0; k < 3; ++k) out[k] += t * s.c[k] * colour_weight;
    out[3] += t * alpha_weight;
  }

  // Point samples at one depth.
  void points(std::vector<const Sample*>& group, Policy policy) {
    if (policy == Policy::Ordered || group.size() == 1) {
      std::sort(group.begin(), group.end(), [](const Sample* a, const Sample* b) {
        return a->input != b->input ? a->input < b->input : a->order < b->order;
      });
      for (const Sample* s : group) {
        emit(*s, 1, s->a);
        t *= 1 - s->a;
      }
      return;
    }
    std::size_t opaque = 0;
    for (const Sample* s : group) opaque += s->a >= 1;
    if (opaque) {
      for (const Sample* s : group) {
        if (s->a >= 1) emit(*s, Real(1) / Real(opaque), Real(1) / Real(opaque));
      }
      t = 0;
      return;
    }
    Real u_sum = 0;
    for (const Sample* s : group) u_sum += -std::log1p(-s->a);
    const Real alpha = -std::expm1(-u_sum);
    const Real per_u = u_sum > 0 ? alpha / u_sum : 1;
    for (const Sample* s : group) {
      const Real u = -std::log1p(-s->a);
      emit(*s, (s->a > 0 ? u / s->a : 1) * per_u, u * per_u);
    }
    t *= std::exp(-u_sum);
  }

  // The span [d0, d0 + w) inside the `active` volumes.
  void span(const std::vector<const Sample*>& active, Real w) {
    std::size_t opaque = 0, opaque_seen = 0;
    for (const Sample* s : active) {
      if (s->a >= 1) {
        ++opaque;
        opaque_seen += s->seen;
      }
    }
    if (opaque) {  // the limit σ → ∞: absorbed at the front of the span, shared equally
      for (const Sample* s : active) {
        if (s->a >= 1) emit(*s, Real(1) / Real(opaque), Real(1) / Real(opaque));
      }
      t = 0;
      return;
    }
    Real sigma = 0, sigma_seen = 0, colour[3] = {0, 0, 0};
    for (const Sample* s : active) {
      const Real len = s->zback - s->z;
      const Real sg = -std::log1p(-s->a) / len;
      const Real per_alpha = s->a > 0 ? sg / s->a : 1 / len;
      sigma += sg;
      if (s->seen) {
        sigma_seen += sg;
        for (int k = 0; k < 3; ++k) colour[k] += s->c[k] * per_alpha;
      }
    }
    const Real alpha = -std::expm1(-sigma * w);
    const Real f = sigma > 0 ? alpha / sigma : w;
    for (int k = 0; k < 3; ++k) out[k] += t * colour[k] * f;
    out[3] += t * sigma_seen * f;
    t *= std::exp(-sigma * w);
  }
};

}  // namespace

Rgba composite(const std::vector<const Deep*>& inputs, int x, int y, Policy policy, int seen) {
  const std::vector<Sample> samples = gather(inputs, x, y, seen);
  std::vector<Real> depths;
  std::vector<const Sample*> points, volumes;
  for (const Sample& s : samples) {
    depths.push_back(s.z);
    if (s.point()) {
      points.push_back(&s);
    } else {
      depths.push_back(s.zback);
      volumes.push_back(&s);
    }
  }
  std::sort(depths.begin(), depths.end());
  depths.erase(std::unique(depths.begin(), depths.end()), depths.end());
  auto by_z = [](const Sample* a, const Sample* b) { return a->z < b->z; };
  std::sort(points.begin(), points.end(), by_z);
  std::sort(volumes.begin(), volumes.end(), by_z);

  Walk walk;
  std::size_t next_point = 0, next_volume = 0;
  std::vector<const Sample*> active, group;
  for (std::size_t i = 0; i < depths.size() && walk.t > 0; ++i) {
    const Real d = depths[i];
    group.clear();
    while (next_point < points.size() && points[next_point]->z == d) group.push_back(points[next_point++]);
    if (!group.empty()) walk.points(group, policy);
    active.erase(std::remove_if(active.begin(), active.end(), [&](const Sample* s) { return s->zback <= d; }),
                 active.end());
    while (next_volume < volumes.size() && volumes[next_volume]->z == d) active.push_back(volumes[next_volume++]);
    if (!active.empty() && i + 1 < depths.size()) walk.span(active, depths[i + 1] - d);
  }
  Rgba r;
  for (int k = 0; k < 4; ++k) r.v[k] = walk.out[k];
  return r;
}

std::vector<Pixel> pick_pixels(const DeepcutWindow& window, std::size_t count, uint64_t seed) {
  const std::size_t w = deepcut::width(window), n = deepcut::pixel_count(window);
  std::vector<Pixel> out;
  auto add = [&](std::size_t p) { out.push_back({window.x_min + int(p % w), window.y_min + int(p / w)}); };
  if (n <= count) {
    for (std::size_t p = 0; p < n; ++p) add(p);
    return out;
  }
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::unordered_set<std::size_t> taken;
  while (taken.size() < count) {
    const std::size_t p = pick(rng);
    if (taken.insert(p).second) add(p);
  }
  return out;
}

std::vector<Rgba> expected(const std::vector<const Deep*>& inputs, const std::vector<Pixel>& pixels,
                           Policy policy, int seen) {
  std::vector<Rgba> out;
  out.reserve(pixels.size());
  for (const Pixel& p : pixels) out.push_back(composite(inputs, p.x, p.y, policy, seen));
  return out;
}

namespace {

template <class Value>
Error error_of(const std::vector<Pixel>& pixels, const std::vector<Rgba>& want, Value value) {
  Error e;
  long double sum = 0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      const long double d = std::fabs(value(i, k) - want[i].v[k]);
      e.max = std::isnan(double(d)) ? INFINITY : std::max(e.max, double(d));
      sum += d * d;
    }
  }
  e.rms = pixels.empty() ? 0 : double(std::sqrt(sum / (4.0L * pixels.size())));
  return e;
}

}  // namespace

Error flat_error(const Flat4& got, const std::vector<Pixel>& pixels, const std::vector<Rgba>& want) {
  return error_of(pixels, want, [&](std::size_t i, int k) {
    return static_cast<long double>(got.at(k, pixels[i].x, pixels[i].y));
  });
}

Error deep_error(const Deep& got, const std::vector<Pixel>& pixels, const std::vector<Rgba>& want,
                 Policy policy) {
  const std::vector<Rgba> flat = expected({&got}, pixels, policy);
  return error_of(pixels, want, [&](std::size_t i, int k) { return flat[i].v[k]; });
}

}  // namespace bench::reference
