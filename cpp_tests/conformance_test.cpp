// Conformance through the C ABI: every case of tests/vectors/conformance.json (the 50-digit
// oracle of scripts/oracle.py), read and judged as tests/conformance.rs does, on the double
// path (deepcut_composite_pixel) and on the float path (deepcut_composite, deepcut_flat_read).
#include "vectors.hpp"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

/// One path's errors against the expected values (as tests/conformance.rs).
struct Errors {
  double relative = 0;  // largest |got - want| / |want| over want != 0
  double at_zero = 0;   // largest |got - want| over want == 0
  std::vector<std::string> outside;

  void add(const std::string& channel, bool has, double got, double want, double allowed) {
    if (!has) {
      outside.push_back(channel + ": missing from the output");
      return;
    }
    const double err = std::fabs(got - want);
    if (want != 0) {
      relative = std::fmax(relative, err / std::fabs(want));
    } else {
      at_zero = std::fmax(at_zero, err);
    }
    if (std::isnan(err) || err > allowed) {
      char text[256];
      std::snprintf(text, sizeof text, "%s: got %.17g, want %.17g, error %.3e > allowed %.3e", channel.c_str(),
                    got, want, err, allowed);
      outside.push_back(text);
    }
  }
};

std::string join(const std::vector<std::string>& parts, const char* prefix) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : "; ") + std::string(prefix) + p;
  return out;
}

TEST(Conformance, EveryCaseWithinItsBoundOnBothPaths) {
  const std::vector<vectors::Case> cases = vectors::load();
  ASSERT_FALSE(cases.empty());
  std::vector<std::string> failures, known;
  double max_f64 = 0, max_f32 = 0, max_f64_at_zero = 0, max_f32_at_zero = 0;
  for (const vectors::Case& c : cases) {
    const vectors::Answers a = vectors::run_deepcut(c);
    Errors e64, e32;
    if (!a.refused.empty()) e64.outside.push_back("refused: " + a.refused);
    for (std::size_t i = 0; i < c.expected.size(); ++i) {
      const double want = c.expected[i].value;
      const double allowed = c.allowed(want);
      e64.add(c.expected[i].channel, a.has_f64[i], a.f64[i], want, allowed);
      const double allowed32 = allowed + std::fabs(want) * std::ldexp(1.0, -24) + double(FLT_MIN);
      e32.add(c.expected[i].channel, a.has_f32[i], a.f32[i], want, allowed32);
    }
    max_f64 = std::fmax(max_f64, e64.relative);
    max_f32 = std::fmax(max_f32, e32.relative);
    max_f64_at_zero = std::fmax(max_f64_at_zero, e64.at_zero);
    max_f32_at_zero = std::fmax(max_f32_at_zero, e32.at_zero);
    std::string bad = join(e64.outside, "f64 ");
    const std::string bad32 = join(e32.outside, "f32 ");
    if (!bad32.empty()) bad += (bad.empty() ? "" : "; ") + bad32;
    if (bad.empty()) {
      if (!c.known_failure.empty()) {
        std::cout << "[figures] conformance " << c.name << ": passes but is marked known_failure (remove the mark)"
                  << std::endl;
      }
      continue;
    }
    std::cout << "[figures] conformance " << (c.known_failure.empty() ? "FAIL " : "KNOWN FAILURE ") << c.name
              << ": " << bad << std::endl;
    (c.known_failure.empty() ? failures : known).push_back(c.name + ": " + bad);
  }
  char summary[512];
  std::snprintf(summary, sizeof summary,
                "[figures] conformance (C ABI): %zu cases, %zu outside their bound, %zu known failures; "
                "max relative error f64 %.2e, f32 %.2e; max |error| where the answer is 0: f64 %.1e, f32 %.1e",
                cases.size(), failures.size(), known.size(), max_f64, max_f32, max_f64_at_zero, max_f32_at_zero);
  std::cout << summary << std::endl;
  std::ostringstream all;
  for (const std::string& f : failures) all << f << "\n";
  EXPECT_TRUE(failures.empty()) << failures.size() << " case(s) outside their bound:\n" << all.str();
}

TEST(Conformance, InputValuesReadAsOneFloat) {
  EXPECT_EQ(vectors::input_value("0.99999994"), std::nextafter(1.0f, 0.0f));
  EXPECT_TRUE(std::isinf(vectors::input_value("inf")));
  EXPECT_EQ(vectors::input_value("1e-40"), 1e-40f);
  EXPECT_THROW(vectors::input_value("x"), std::runtime_error);
}

}  // namespace
