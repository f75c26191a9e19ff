// The LowResLeftView scene (Balls, Leaves, Trunks), loaded through OpenEXR.
#pragma once

#include "loaders.hpp"
#include "test_data.hpp"

#include <array>
#include <string>

namespace scene {

inline const std::array<const char*, 3> kFiles = {"Balls.exr", "Leaves.exr", "Trunks.exr"};

inline std::array<deepcut::Image, 3> load() {
  return {loaders::load_openexr(test_data::lowres(kFiles[0])),
          loaders::load_openexr(test_data::lowres(kFiles[1])),
          loaders::load_openexr(test_data::lowres(kFiles[2]))};
}

inline DeepcutOptions with_coincidence(uint32_t policy) {
  DeepcutOptions o = deepcut::default_options();
  o.coincidence = policy;
  return o;
}

}  // namespace scene

#define REQUIRE_SCENE()                                                         \
  REQUIRE_DATA(test_data::lowres(scene::kFiles[0]), test_data::lowres(scene::kFiles[1]), \
               test_data::lowres(scene::kFiles[2]))
