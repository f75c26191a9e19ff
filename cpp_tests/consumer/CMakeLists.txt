# A user of the installed deepcut package: find_package, link, run.
cmake_minimum_required(VERSION 3.25)
project(deepcut_consumer LANGUAGES CXX)

find_package(deepcut 0.1 CONFIG REQUIRED)
message(STATUS "deepcut ${deepcut_VERSION} from ${deepcut_DIR}")
# Guard against picking up some other installation.
if(DEFINED DEEPCUT_EXPECT_DIR)
  cmake_path(IS_PREFIX DEEPCUT_EXPECT_DIR "${deepcut_DIR}" NORMALIZE _ours)
  if(NOT _ours)
    message(FATAL_ERROR "found deepcut in ${deepcut_DIR}, expected under ${DEEPCUT_EXPECT_DIR}")
  endif()
endif()

add_executable(deepcut_consumer main.cpp)
target_compile_features(deepcut_consumer PRIVATE cxx_std_17)
target_link_libraries(deepcut_consumer PRIVATE deepcut::deepcut)
