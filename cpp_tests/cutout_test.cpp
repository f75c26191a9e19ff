// The project's first invariant on the real scene: the cutouts of the images by each other add
// up to their merge (ADD identity), and the deep cutout flattens to the flat cutout.
#include "deep_view.hpp"
#include "scene.hpp"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>

namespace {

const char* const kChannels[4] = {"R", "G", "B", "A"};
constexpr double kAddTolerance = 1e-6;  // absolute, on R, G, B, A

const char* policy_name(uint32_t p) {
  switch (p) {
    case DEEPCUT_COINCIDENCE_SYMMETRIC: return "symmetric";
    case DEEPCUT_COINCIDENCE_MIDPOINT: return "midpoint";
    case DEEPCUT_COINCIDENCE_LOG: return "log";
    default: return "ordered";
  }
}

class Cutouts : public ::testing::TestWithParam<uint32_t> {
 protected:
  void SetUp() override {
    REQUIRE_SCENE();
    images = scene::load();
  }
  std::array<deepcut::Image, 3> images;
};

// sum of `parts` == `whole`, channel by channel; all on the same window.
double max_add_error(const std::vector<const deepcut::Flat*>& parts, const deepcut::Flat& whole) {
  double worst = 0;
  for (const char* c : kChannels) {
    const std::vector<float> w = whole.read(c);
    std::vector<double> sum(w.size(), 0.0);
    for (const deepcut::Flat* p : parts) {
      const std::vector<float> v = p->read(c);
      EXPECT_EQ(v.size(), w.size());
      for (std::size_t i = 0; i < v.size() && i < sum.size(); ++i) sum[i] += v[i];
    }
    for (std::size_t i = 0; i < w.size(); ++i) worst = std::max(worst, std::fabs(sum[i] - w[i]));
  }
  return worst;
}

bool same_window(const DeepcutWindow& a, const DeepcutWindow& b) {
  return a.x_min == b.x_min && a.y_min == b.y_min && a.x_max == b.x_max && a.y_max == b.y_max;
}

TEST_P(Cutouts, AddIdentityForEveryPair) {
  const DeepcutOptions o = scene::with_coincidence(GetParam());
  double worst = 0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (a == b) continue;
      const deepcut::Image &A = images[a], &B = images[b];
      const deepcut::Flat ab = deepcut::cutout(A, {B}, o), ba = deepcut::cutout(B, {A}, o);
      const deepcut::Flat merged = deepcut::merge_flat({A, B}, o);
      ASSERT_TRUE(same_window(ab.window(), merged.window()) && same_window(ba.window(), merged.window()))
          << "cutouts and merge cover different windows";
      const double e = max_add_error({&ab, &ba}, merged);
      EXPECT_LE(e, kAddTolerance) << scene::kFiles[a] << " and " << scene::kFiles[b];
      worst = std::max(worst, e);
    }
  }
  std::cout << "[figures] ADD identity, pairs, " << policy_name(GetParam())
            << ": max |cut(A by B) + cut(B by A) - merge(A, B)| " << worst << std::endl;
}

TEST_P(Cutouts, AddIdentityForAllThree) {
  const DeepcutOptions o = scene::with_coincidence(GetParam());
  const deepcut::Image &A = images[0], &B = images[1], &C = images[2];
  const deepcut::Flat a = deepcut::cutout(A, {B, C}, o), b = deepcut::cutout(B, {A, C}, o),
                      c = deepcut::cutout(C, {A, B}, o);
  const deepcut::Flat merged = deepcut::merge_flat({A, B, C}, o);
  const double e = max_add_error({&a, &b, &c}, merged);
  std::cout << "[figures] ADD identity, three-way, " << policy_name(GetParam())
            << ": max |sum of cutouts - merge| " << e << std::endl;
  EXPECT_LE(e, kAddTolerance);
}

// flatten(cutout_deep(A by B)) == cutout(A by B) within float rounding. The deep cutout stores
// each output sample's values as float (one rounding each, 2^-24 relative) and flattening
// recomposes them, so the two results differ by a few float ulps: allow, per pixel,
// (samples + 1) ulps of the largest magnitude involved.
TEST_P(Cutouts, DeepCutoutFlattensToTheFlatCutout) {
  const DeepcutOptions o = scene::with_coincidence(GetParam());
  double worst = 0, worst_ulps = 0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (a == b) continue;
      const deepcut::Image deep = deepcut::cutout_deep(images[a], {images[b]}, o);
      const DeepView view(deep);
      const deepcut::Flat via_deep = deepcut::flatten(deep, o);
      const deepcut::Flat flat = deepcut::cutout(images[a], {images[b]}, o);
      ASSERT_TRUE(same_window(via_deep.window(), flat.window()));
      for (const char* c : kChannels) {
        const std::vector<float> x = via_deep.read(c), y = flat.read(c);
        for (std::size_t i = 0; i < x.size(); ++i) {
          const double ulp = FLT_EPSILON * std::max({1.0f, std::fabs(x[i]), std::fabs(y[i])});
          const double tol = (double(view.counts[i]) + 1) * ulp;
          const double d = std::fabs(double(x[i]) - double(y[i]));
          worst = std::max(worst, d);
          worst_ulps = std::max(worst_ulps, d / ulp);
          if (d > tol) {
            ADD_FAILURE() << scene::kFiles[a] << " by " << scene::kFiles[b] << ", " << c << " pixel " << i
                          << ": flatten(deep cutout) " << x[i] << ", cutout " << y[i];
            return;
          }
        }
      }
    }
  }
  std::cout << "[figures] deep cutout, " << policy_name(GetParam())
            << ": max |flatten(cutout_deep) - cutout| " << worst << " (" << worst_ulps
            << " float ulps of max(1, |value|))" << std::endl;
}

INSTANTIATE_TEST_SUITE_P(Policies, Cutouts,
                         ::testing::Values(DEEPCUT_COINCIDENCE_SYMMETRIC, DEEPCUT_COINCIDENCE_MIDPOINT,
                                           DEEPCUT_COINCIDENCE_LOG, DEEPCUT_COINCIDENCE_ORDERED),
                         [](const auto& info) { return std::string(policy_name(info.param)); });

}  // namespace
