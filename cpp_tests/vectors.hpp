// The cross-language conformance vectors (tests/vectors/conformance.json, written by
// scripts/oracle.py with mpmath at 50 digits), read the way tests/conformance.rs reads them,
// and deepcut's answers to them through the C ABI.
#pragma once

#include <deepcut.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace vectors {

/// One input of a case: a one-pixel deep image (window 0,0,0,0) and its part.
struct Input {
  DeepcutPart part = DEEPCUT_PART_ELEMENT;
  std::vector<std::string> channels;
  /// columns[c][s]: channel c of sample s, as the f32 the oracle computed with.
  std::vector<std::vector<float>> columns;
  uint32_t count = 0;
  /// The model the input records (its "model"), or DEEPCUT_MODEL_NONE: the case's applies.
  uint32_t model = DEEPCUT_MODEL_NONE;

  /// The column of `name`, or nullptr.
  const std::vector<float>* column(const std::string& name) const;
};

/// One expected flat channel value: the oracle's decimal and its double reading.
struct Expected {
  std::string channel;
  std::string text;
  double value = 0;
};

struct Case {
  std::string name, why, model, coincidence;
  DeepcutOptions options{};
  /// The case composites what of its inputs lies in [near, far) ("slice").
  bool sliced = false;
  float near = 0, far = 0;
  std::vector<Input> inputs;
  std::vector<Expected> expected;
  double relative = 0, absolute = 0;
  std::string bound_reason;
  /// Empty unless the case is marked as a known failure (the text says why).
  std::string known_failure;

  bool has_holdout() const;
  /// True when some input records a model other than the case's (inputs of mixed models).
  bool mixes_models() const;
  /// |got - want| allowed for `want`: max(relative·|want|, absolute).
  double allowed(double want) const;
};

/// <source>/tests/vectors/conformance.json.
std::string default_path();
/// Every case of the file; throws std::runtime_error on a malformed file.
std::vector<Case> load(const std::string& path = default_path());

/// An input value: decimal or "inf", read as f32; throws if the direct f32 reading and the
/// reading via double differ (the oracle writes values for which they agree).
float input_value(const std::string& text);

/// The input as a deepcut image (FLOAT channels).
deepcut::Image image(const Input& input);

/// deepcut's answers to a case, per expected channel (same order as Case::expected).
struct Answers {
  /// deepcut_composite_pixel (double precision); has_f64[i] false if refused or missing.
  std::vector<double> f64;
  std::vector<bool> has_f64;
  /// deepcut_composite + deepcut_flat_read (float).
  std::vector<double> f32;
  std::vector<bool> has_f32;
  /// Why a path was refused ("" if both ran).
  std::string refused;
};
Answers run_deepcut(const Case& c);

}  // namespace vectors
