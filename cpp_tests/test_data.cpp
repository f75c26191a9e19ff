#include "test_data.hpp"

#include <cstdlib>
#include <filesystem>

namespace test_data {

std::string dir() {
  if (const char* env = std::getenv("DEEPCUT_DATA"); env && *env) return env;
  return std::string(DEEPCUT_SOURCE_DIR) + "/../shared/data";
}

std::string file(const std::string& relative) { return dir() + "/" + relative; }

std::string lowres(const std::string& name) {
  return file("openexr-images/v2/LowResLeftView/" + name);
}

std::string missing(std::initializer_list<std::string> paths) {
  for (const std::string& p : paths) {
    if (!std::filesystem::is_regular_file(p)) {
      return "missing test data: " + p + " (set DEEPCUT_DATA to the folder holding openexr-images/)";
    }
  }
  return "";
}

}  // namespace test_data
