#include "vectors.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace vectors {

namespace {

using Json = nlohmann::ordered_json;

uint32_t model_of(const std::string& m) {
  if (m == "exponential") return DEEPCUT_MODEL_EXPONENTIAL;
  if (m == "linear") return DEEPCUT_MODEL_LINEAR;
  throw std::runtime_error("vectors: unknown model " + m);
}

uint32_t coincidence_of(const std::string& c) {
  if (c == "symmetric") return DEEPCUT_COINCIDENCE_SYMMETRIC;
  if (c == "midpoint") return DEEPCUT_COINCIDENCE_MIDPOINT;
  if (c == "log") return DEEPCUT_COINCIDENCE_LOG;
  if (c == "ordered") return DEEPCUT_COINCIDENCE_ORDERED;
  throw std::runtime_error("vectors: unknown coincidence policy " + c);
}

double expected_value(const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE) {
    throw std::runtime_error("vectors: bad expected value " + text);
  }
  return v;
}

Input read_input(const Json& j, const std::string& case_name) {
  Input in;
  const std::string part = j.at("part").get<std::string>();
  if (part == "element") {
    in.part = DEEPCUT_PART_ELEMENT;
  } else if (part == "holdout") {
    in.part = DEEPCUT_PART_HOLDOUT;
  } else {
    throw std::runtime_error("vectors: " + case_name + ": unknown part " + part);
  }
  for (const Json& n : j.at("channels")) in.channels.push_back(n.get<std::string>());
  in.columns.assign(in.channels.size(), {});
  const Json& rows = j.at("samples");
  for (const Json& row : rows) {
    if (row.size() != in.channels.size()) {
      throw std::runtime_error("vectors: " + case_name + ": row width differs from the channel count");
    }
    for (std::size_t c = 0; c < row.size(); ++c) {
      in.columns[c].push_back(input_value(row[c].get<std::string>()));
    }
  }
  in.count = static_cast<uint32_t>(rows.size());
  if (j.contains("model")) in.model = model_of(j.at("model").get<std::string>());
  return in;
}

}  // namespace

const std::vector<float>* Input::column(const std::string& name) const {
  for (std::size_t c = 0; c < channels.size(); ++c) {
    if (channels[c] == name) return &columns[c];
  }
  return nullptr;
}

bool Case::has_holdout() const {
  for (const Input& in : inputs) {
    if (in.part == DEEPCUT_PART_HOLDOUT) return true;
  }
  return false;
}

bool Case::mixes_models() const {
  return std::any_of(inputs.begin(), inputs.end(), [&](const Input& in) {
    return in.model != DEEPCUT_MODEL_NONE && in.model != options.model;
  });
}

double Case::allowed(double want) const { return std::fmax(relative * std::fabs(want), absolute); }

std::string default_path() { return std::string(DEEPCUT_SOURCE_DIR) + "/tests/vectors/conformance.json"; }

float input_value(const std::string& text) {
  char* end = nullptr;
  const float direct = std::strtof(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') throw std::runtime_error("vectors: bad input number " + text);
  const double via = std::strtod(text.c_str(), nullptr);
  if (static_cast<float>(via) != direct && !(std::isnan(direct) && std::isnan(via))) {
    throw std::runtime_error("vectors: " + text + " reads as two f32 values");
  }
  return direct;
}

std::vector<Case> load(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot read " + path);
  const Json doc = Json::parse(file);
  std::vector<Case> cases;
  for (const Json& j : doc.at("cases")) {
    Case c;
    c.name = j.at("name").get<std::string>();
    c.why = j.value("why", "");
    c.model = j.at("model").get<std::string>();
    c.coincidence = j.at("coincidence").get<std::string>();
    c.options = deepcut::default_options();
    c.options.model = model_of(c.model);
    c.options.coincidence = coincidence_of(c.coincidence);
    if (j.contains("slice")) {
      c.sliced = true;
      c.near = input_value(j.at("slice").at(0).get<std::string>());
      c.far = input_value(j.at("slice").at(1).get<std::string>());
    }
    for (const Json& in : j.at("inputs")) c.inputs.push_back(read_input(in, c.name));
    for (const auto& [channel, value] : j.at("expected").items()) {
      const std::string text = value.get<std::string>();
      c.expected.push_back({channel, text, expected_value(text)});
    }
    const Json& bound = j.at("bound");
    c.relative = bound.at("relative").get<double>();
    c.absolute = bound.at("absolute").get<double>();
    c.bound_reason = bound.value("reason", "");
    if (j.contains("known_failure")) c.known_failure = j.at("known_failure").get<std::string>();
    cases.push_back(std::move(c));
  }
  return cases;
}

deepcut::Image image(const Input& input) {
  static const float no_samples = 0;
  std::vector<DeepcutChannel> channels;
  for (std::size_t c = 0; c < input.channels.size(); ++c) {
    const void* data = input.columns[c].empty() ? static_cast<const void*>(&no_samples)
                                                : static_cast<const void*>(input.columns[c].data());
    channels.push_back(deepcut::contiguous_channel(input.channels[c].c_str(), DEEPCUT_TYPE_FLOAT, data));
  }
  DeepcutImageDesc d{};
  d.window = DeepcutWindow{0, 0, 0, 0};
  d.counts = &input.count;
  d.channels = channels.data();
  d.channel_count = channels.size();
  d.value_policy = DEEPCUT_VALUES_REJECT;
  deepcut::Image img = deepcut::Image::create(d);
  img.set_volume_model(input.model);
  return img;
}

Answers run_deepcut(const Case& c) {
  Answers a;
  const std::size_t n = c.expected.size();
  a.f64.assign(n, 0);
  a.has_f64.assign(n, false);
  a.f32.assign(n, 0);
  a.has_f32.assign(n, false);
  std::vector<deepcut::Image> images;
  try {
    for (const Input& in : c.inputs) {
      images.push_back(c.sliced ? deepcut::slice(image(in), c.near, c.far, c.options) : image(in));
    }
  } catch (const deepcut::Error& e) {
    a.refused = std::string("image refused: ") + e.what();
    return a;
  }
  std::vector<const DeepcutImage*> handles;
  std::vector<uint32_t> parts;
  for (std::size_t i = 0; i < images.size(); ++i) {
    handles.push_back(images[i].get());
    parts.push_back(c.inputs[i].part);
  }
  std::ostringstream refused;
  // One channel per call, so that a missing channel does not hide the others.
  for (std::size_t i = 0; i < n; ++i) {
    const char* name = c.expected[i].channel.c_str();
    double value = 0;
    const DeepcutStatus s = deepcut_composite_pixel(handles.data(), parts.data(), handles.size(), 0, 0,
                                                    &c.options, &name, 1, &value);
    if (s == DEEPCUT_STATUS_OK) {
      a.f64[i] = value;
      a.has_f64[i] = true;
    } else {
      refused << "composite_pixel(" << name << "): " << deepcut_status_name(s) << ": " << deepcut_last_error()
              << "; ";
    }
  }
  DeepcutFlat* flat_raw = nullptr;
  const DeepcutStatus s =
      deepcut_composite(handles.data(), parts.data(), handles.size(), &c.options, &flat_raw);
  if (s == DEEPCUT_STATUS_OK) {
    const deepcut::Flat flat(flat_raw);
    for (std::size_t i = 0; i < n; ++i) {
      float value = 0;
      if (deepcut_flat_read(flat.get(), c.expected[i].channel.c_str(), &value, 0, 0) == DEEPCUT_STATUS_OK) {
        a.f32[i] = value;
        a.has_f32[i] = true;
      }
    }
  } else {
    refused << "composite: " << deepcut_status_name(s) << ": " << deepcut_last_error() << "; ";
  }
  a.refused = refused.str();
  return a;
}

}  // namespace vectors
