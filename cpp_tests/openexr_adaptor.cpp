// An adaptor for `python -m deepcut.conformance --impl openexr`: OpenEXR's
// CompositeDeepScanLine on one conformance case. It reads the case on stdin (the protocol of
// tests/vectors/README.md), writes each input as a one-pixel deep scanline file of FLOAT
// channels (the channel set the runner sends), composites them and prints the flat R, G, B, A
// as one JSON object; cases with holdouts or coloured alpha are not applicable (OpenEXR has
// no cutout, and reads alpha only from channels named exactly A). The same files and calls
// as cpp_tests/conformance_peers_test.cpp.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompositeDeepScanLine.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfPartType.h>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

float input_value(const std::string& text) {
  char* end = nullptr;
  const float v = std::strtof(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') throw std::runtime_error("bad input number " + text);
  return v;
}

/// Writes input `in` over `names` (a missing colour is 0, a missing ZBack is Z).
void write_input(const std::string& path, const Json& in, const std::vector<std::string>& names) {
  std::vector<std::string> own;
  for (const Json& n : in.at("channels")) own.push_back(n.get<std::string>());
  const Json& rows = in.at("samples");
  const std::size_t count = rows.size();
  std::vector<std::vector<float>> cols(names.size(), std::vector<float>(count, 0.0f));
  for (std::size_t c = 0; c < names.size(); ++c) {
    std::string source = names[c];
    std::size_t k = own.size();
    for (std::size_t i = 0; i < own.size(); ++i) {
      if (own[i] == source) k = i;
    }
    if (k == own.size() && source == "ZBack") {
      for (std::size_t i = 0; i < own.size(); ++i) {
        if (own[i] == "Z") k = i;
      }
    }
    if (k == own.size()) continue;
    for (std::size_t s = 0; s < count; ++s) cols[c][s] = input_value(rows[s].at(k).get<std::string>());
  }
  Imf::Header header(1, 1);
  header.setType(Imf::DEEPSCANLINE);
  header.compression() = Imf::NO_COMPRESSION;
  for (const std::string& n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
  Imf::DeepScanLineOutputFile file(path.c_str(), header);
  Imf::DeepFrameBuffer fb;
  unsigned int n_samples = static_cast<unsigned int>(count);
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(&n_samples), 0, 0));
  std::vector<float*> pointers(names.size());
  for (std::size_t c = 0; c < names.size(); ++c) {
    pointers[c] = cols[c].data();
    fb.insert(names[c], Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(&pointers[c]), 0, 0, sizeof(float)));
  }
  file.setFrameBuffer(fb);
  file.writePixels(1);
}

Json run(const Json& c, const fs::path& dir) {
  if (!c.contains("channels")) return {{"not_applicable", "an input lacks Z, or A beside coloured alpha"}};
  std::vector<std::string> names;
  for (const Json& n : c.at("channels")) {
    names.push_back(n.get<std::string>());
    if (names.back() == "AR" || names.back() == "AG" || names.back() == "AB") {
      return {{"not_applicable", "coloured alpha (needs channels named exactly Z and A)"}};
    }
  }
  std::vector<std::string> paths;
  for (const Json& in : c.at("inputs")) {
    if (in.at("part").get<std::string>() != "element") return {{"not_applicable", "no holdouts"}};
    paths.push_back((dir / ("input" + std::to_string(paths.size()) + ".exr")).string());
    write_input(paths.back(), in, names);
  }
  std::vector<std::unique_ptr<Imf::DeepScanLineInputFile>> files;
  Imf::CompositeDeepScanLine comp;
  for (const std::string& p : paths) {
    files.push_back(std::make_unique<Imf::DeepScanLineInputFile>(p.c_str()));
    comp.addSource(files.back().get());
  }
  const char* const rgba[4] = {"R", "G", "B", "A"};
  float values[4] = {0, 0, 0, 0};
  Imf::FrameBuffer fb;
  for (int i = 0; i < 4; ++i) fb.insert(rgba[i], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(&values[i]), 0, 0));
  comp.setFrameBuffer(fb);
  comp.readPixels(0, 0);
  Json out = Json::object();
  for (int i = 0; i < 4; ++i) out[rgba[i]] = values[i];
  return out;
}

}  // namespace

int main() {
  const fs::path dir = fs::temp_directory_path() / ("deepcut_openexr_adaptor_" + std::to_string(::getpid()));
  int status = 0;
  try {
    fs::create_directories(dir);
    const Json c = Json::parse(std::cin);
    std::cout << run(c, dir).dump() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "deepcut_openexr_adaptor: " << e.what() << std::endl;
    status = 1;
  }
  std::error_code ignored;
  fs::remove_all(dir, ignored);
  return status;
}
