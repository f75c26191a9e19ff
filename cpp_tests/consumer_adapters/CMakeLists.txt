# A user of the installed package's components: deepcut::oiio and deepcut::openexr, found with
# their dependencies (OpenImageIO, OpenEXR) by find_package alone.
cmake_minimum_required(VERSION 3.25)
project(deepcut_consumer_adapters LANGUAGES CXX)

find_package(deepcut 0.1 CONFIG REQUIRED COMPONENTS OpenImageIO OpenEXR)
message(STATUS "deepcut ${deepcut_VERSION} from ${deepcut_DIR}")
if(DEFINED DEEPCUT_EXPECT_DIR)
  cmake_path(IS_PREFIX DEEPCUT_EXPECT_DIR "${deepcut_DIR}" NORMALIZE _ours)
  if(NOT _ours)
    message(FATAL_ERROR "found deepcut in ${deepcut_DIR}, expected under ${DEEPCUT_EXPECT_DIR}")
  endif()
endif()

add_executable(deepcut_consumer_adapters main.cpp)
target_compile_options(deepcut_consumer_adapters PRIVATE -Wall -Wextra -Werror)
target_link_libraries(deepcut_consumer_adapters PRIVATE deepcut::oiio deepcut::openexr)
