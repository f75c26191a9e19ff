# deepcut for C and C++ users: builds the Rust static library with cargo, exposes it as the
# imported target deepcut::deepcut, installs it with a CMake package and a pkg-config file, and
# (DEEPCUT_BUILD_TESTS) builds the C++ tests against OpenEXR and OpenImageIO.
cmake_minimum_required(VERSION 3.25)

# The version lives in Cargo.toml; read it from there so the two cannot drift.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/Cargo.toml" _deepcut_version_line
     REGEX "^version = \"[0-9]+\\.[0-9]+\\.[0-9]+\"" LIMIT_COUNT 1)
string(REGEX REPLACE "^version = \"([0-9.]+)\".*" "\\1" _deepcut_version "${_deepcut_version_line}")

project(deepcut VERSION ${_deepcut_version}
        DESCRIPTION "Exact compositing of deep images"
        LANGUAGES C CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ON for a top-level build; a project that add_subdirectory()s deepcut does not get its tests.
option(DEEPCUT_BUILD_TESTS "Build the C++ tests (needs GoogleTest, OpenEXR, OpenImageIO)"
       ${PROJECT_IS_TOP_LEVEL})
option(DEEPCUT_BUILD_EXAMPLES "Build examples/ (those whose peer library is installed)"
       ${DEEPCUT_BUILD_TESTS})
# The command beside the library, in the same cargo run: built alone after the library, cargo
# compiles the library a second time (the command's crates turn on features of shared ones).
option(DEEPCUT_BUILD_COMMAND "Also build the deepcut command (cli/) into DEEPCUT_CARGO_TARGET_DIR"
       OFF)
set(DEEPCUT_CARGO_TARGET_DIR "${PROJECT_BINARY_DIR}/cargo" CACHE PATH
    "Where cargo builds the library (point it at <source>/target to share cargo's own builds)")

# An explicit target triple (scripts/sanitize.sh): with one, RUSTFLAGS such as
# -Zsanitizer=address reach the library but not build scripts and proc macros.
set(DEEPCUT_RUST_TARGET "" CACHE STRING "cargo --target for the library (empty: the host)")

find_package(Threads REQUIRED)
find_program(CARGO_EXECUTABLE cargo HINTS "$ENV{CARGO_HOME}/bin" "$ENV{HOME}/.cargo/bin" REQUIRED)

set(_deepcut_profile_dir "${DEEPCUT_CARGO_TARGET_DIR}/release")
set(_deepcut_target_args "")
set(_deepcut_packages -p deepcut --lib)
if(DEEPCUT_BUILD_COMMAND)
  set(_deepcut_packages -p deepcut -p deepcut-cli)
endif()
if(DEEPCUT_RUST_TARGET)
  set(_deepcut_profile_dir "${DEEPCUT_CARGO_TARGET_DIR}/${DEEPCUT_RUST_TARGET}/release")
  set(_deepcut_target_args --target "${DEEPCUT_RUST_TARGET}")
endif()
set(DEEPCUT_CARGO_LIB
    "${_deepcut_profile_dir}/${CMAKE_STATIC_LIBRARY_PREFIX}deepcut${CMAKE_STATIC_LIBRARY_SUFFIX}")
# The library as this build made it: copied out of cargo's folder, so that the install and the
# imported target only ever see a library this build's `all` produced (a shared
# DEEPCUT_CARGO_TARGET_DIR may hold one from another build).
set(DEEPCUT_STATIC_LIB
    "${PROJECT_BINARY_DIR}/${CMAKE_STATIC_LIBRARY_PREFIX}deepcut${CMAKE_STATIC_LIBRARY_SUFFIX}")

# Part of `all`: `cmake --build` then `cmake --install` works without the tests. Always run:
# cargo knows better than CMake whether the Rust sources changed, and is quick when nothing did.
add_custom_target(deepcut_cargo ALL
  COMMAND ${CMAKE_COMMAND} -E env "CARGO_TARGET_DIR=${DEEPCUT_CARGO_TARGET_DIR}"
          ${CARGO_EXECUTABLE} build --release --locked ${_deepcut_packages} ${_deepcut_target_args}
          --manifest-path "${CMAKE_CURRENT_SOURCE_DIR}/Cargo.toml"
  COMMAND ${CMAKE_COMMAND} -E copy_if_different "${DEEPCUT_CARGO_LIB}" "${DEEPCUT_STATIC_LIB}"
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  BYPRODUCTS "${DEEPCUT_CARGO_LIB}" "${DEEPCUT_STATIC_LIB}"
  COMMENT "cargo build --release (libdeepcut)"
  USES_TERMINAL
  VERBATIM)

add_library(deepcut STATIC IMPORTED GLOBAL)
add_library(deepcut::deepcut ALIAS deepcut)
set_target_properties(deepcut PROPERTIES
  IMPORTED_LOCATION "${DEEPCUT_STATIC_LIB}"
  INTERFACE_INCLUDE_DIRECTORIES "${CMAKE_CURRENT_SOURCE_DIR}/include"
  INTERFACE_LINK_LIBRARIES "Threads::Threads;${CMAKE_DL_LIBS};m")
add_dependencies(deepcut deepcut_cargo)

# The header-only adapters (include/deepcut/oiio.hpp, openexr.hpp) as deepcut::oiio and
# deepcut::openexr, when OpenImageIO and OpenEXR are installed; the installed package defines
# the same targets as the components OpenImageIO and OpenEXR.
include(cmake/deepcutComponents.cmake)
deepcut_openimageio_target(deepcut_oiio "")
if(TARGET deepcut_oiio)
  add_library(deepcut::oiio ALIAS deepcut_oiio)
endif()
deepcut_openexr_target(deepcut_openexr "")
if(TARGET deepcut_openexr)
  add_library(deepcut::openexr ALIAS deepcut_openexr)
endif()

# --- install: library, headers, CMake package, pkg-config file ------------------------------
set(DEEPCUT_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/deepcut")
install(FILES "${DEEPCUT_STATIC_LIB}" DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(FILES include/deepcut.h include/deepcut.hpp DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(FILES include/deepcut/oiio.hpp include/deepcut/openexr.hpp
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/deepcut")

configure_package_config_file(cmake/deepcutConfig.cmake.in
  "${PROJECT_BINARY_DIR}/deepcutConfig.cmake"
  INSTALL_DESTINATION "${DEEPCUT_CMAKE_DIR}"
  PATH_VARS CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_INCLUDEDIR)
# 0.x: a new minor version may break the ABI.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/deepcutConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/deepcutConfig.cmake" "${PROJECT_BINARY_DIR}/deepcutConfigVersion.cmake"
              cmake/deepcutComponents.cmake
        DESTINATION "${DEEPCUT_CMAKE_DIR}")

# The .pc file finds its prefix from its own location, so `cmake --install --prefix` anywhere
# gives a working file.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  message(FATAL_ERROR "deepcut.pc needs CMAKE_INSTALL_LIBDIR and CMAKE_INSTALL_INCLUDEDIR relative to the prefix")
endif()
file(RELATIVE_PATH DEEPCUT_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
string(REGEX REPLACE "/$" "" DEEPCUT_PC_TO_PREFIX "${DEEPCUT_PC_TO_PREFIX}")
foreach(_pc deepcut deepcut-oiio deepcut-openexr)
  configure_file(cmake/${_pc}.pc.in "${PROJECT_BINARY_DIR}/${_pc}.pc" @ONLY)
  install(FILES "${PROJECT_BINARY_DIR}/${_pc}.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
endforeach()

if(DEEPCUT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(cpp_tests)
endif()
if(DEEPCUT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
