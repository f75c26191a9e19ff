# The examples: starting points for a user, built with the tests and run by ctest.
#   deep_tool          an oiiotool-style command on deepcut/oiio.hpp (deepcut::oiio)
#   exr_composite      CompositeDeepScanLine with deepcut::openexr::Compositing (deepcut::openexr)
#   toy_renderer       a renderer feeding the render-time compositor (deepcut::deepcut)
add_executable(toy_renderer toy_renderer.cpp)
target_link_libraries(toy_renderer PRIVATE deepcut::deepcut)
set(_examples toy_renderer)
if(TARGET deepcut::oiio)
  add_executable(deep_tool oiio_tool.cpp)
  target_link_libraries(deep_tool PRIVATE deepcut::oiio)
  list(APPEND _examples deep_tool)
endif()
if(TARGET deepcut::openexr)
  add_executable(exr_composite openexr_composite.cpp)
  target_link_libraries(exr_composite PRIVATE deepcut::openexr)
  list(APPEND _examples exr_composite)
endif()
foreach(_example IN LISTS _examples)
  target_compile_features(${_example} PRIVATE cxx_std_17)
  target_compile_options(${_example} PRIVATE -Wall -Wextra -Werror)
endforeach()

if(NOT DEEPCUT_BUILD_TESTS)
  return()
endif()
set(_out "${CMAKE_CURRENT_BINARY_DIR}/out")
file(MAKE_DIRECTORY "${_out}")
# Hand-derived: at the holdout's centre the half-transparent green disc in front shows
# (premultiplied G .3, A .5) and the red disc behind the opaque holdout is cut out entirely.
add_test(NAME example.toy_renderer COMMAND toy_renderer "${_out}/toy.exr")
set_tests_properties(example.toy_renderer PROPERTIES
  PASS_REGULAR_EXPRESSION "at the holdout's centre R 0\\.000 G 0\\.300 A 0\\.500")

# The scene files: $DEEPCUT_DATA at configure time, else <source>/../shared/data.
if(DEFINED ENV{DEEPCUT_DATA} AND NOT "$ENV{DEEPCUT_DATA}" STREQUAL "")
  set(_data "$ENV{DEEPCUT_DATA}")
else()
  set(_data "${PROJECT_SOURCE_DIR}/../shared/data")
endif()
set(_scene "${_data}/openexr-images/v2/LowResLeftView")
if(NOT EXISTS "${_scene}/Balls.exr")
  message(STATUS "examples: ${_scene} not found, deep_tool and exr_composite are built, not run")
  return()
endif()
if(TARGET deep_tool)
  add_test(NAME example.deep_tool.flatten
    COMMAND deep_tool flatten "${_scene}/Balls.exr" -o "${_out}/balls.exr")
  add_test(NAME example.deep_tool.merge
    COMMAND deep_tool merge "${_scene}/Balls.exr" "${_scene}/Leaves.exr" "${_scene}/Trunks.exr"
            -o "${_out}/merged.exr")
  add_test(NAME example.deep_tool.merge_flat
    COMMAND deep_tool merge "${_scene}/Balls.exr" "${_scene}/Leaves.exr" --flat -o "${_out}/merged-flat.exr")
  add_test(NAME example.deep_tool.holdout
    COMMAND deep_tool holdout "${_scene}/Balls.exr" --by "${_scene}/Leaves.exr" -o "${_out}/balls-cut.exr")
  # A flat input is refused with OpenImageIO's convention: false and a message.
  add_test(NAME example.deep_tool.refuses_flat
    COMMAND deep_tool flatten "${_scene}/composited.exr" -o "${_out}/never.exr")
  set_tests_properties(example.deep_tool.refuses_flat PROPERTIES
    PASS_REGULAR_EXPRESSION "deep_tool: deepcut::oiio::flatten: .*not deep")
endif()
if(TARGET exr_composite)
  add_test(NAME example.exr_composite
    COMMAND exr_composite "${_out}/composite.exr" "${_scene}/Balls.exr" "${_scene}/Leaves.exr"
            "${_scene}/Trunks.exr")
endif()
