# C++ tests: deepcut through its C ABI and C++ wrapper, checked against OpenEXR and
# OpenImageIO on real deep files, plus the installed package as a consumer sees it.
find_package(GTest REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
include(GoogleTest)

# OpenImageIO's targets were found (and Debian 12's missing /usr/include/opencv4 dropped from
# them) by cmake/deepcutComponents.cmake for deepcut::oiio.
if(NOT TARGET deepcut::oiio OR NOT TARGET deepcut::openexr)
  message(FATAL_ERROR "the tests need OpenImageIO and OpenEXR (deepcut::oiio, deepcut::openexr)")
endif()

add_executable(deepcut_cpp_tests
  test_data.cpp
  loaders.cpp
  peers.cpp
  wrapper_test.cpp
  bad_calls_test.cpp
  loaders_test.cpp
  flatten_peers_test.cpp
  composited_test.cpp
  cutout_test.cpp
  volumes_test.cpp
  vectors.cpp
  conformance_test.cpp
  conformance_peers_test.cpp
  exr_crosscheck_test.cpp
  flat_write_test.cpp
  reduce_test.cpp
  procedural_scene.cpp
  procedural_render_test.cpp
  shadow_oracle_test.cpp
  select_test.cpp
  threads_test.cpp
  file_calls_test.cpp
  deep_ops_test.cpp
  subpixel_test.cpp
  file_merge_c.c
  flat_into_test.cpp)
target_compile_features(deepcut_cpp_tests PRIVATE cxx_std_17)
target_compile_options(deepcut_cpp_tests PRIVATE -Wall -Wextra)
# The data folder: $DEEPCUT_DATA at run time, else <source>/../shared/data; the program that
# writes a file with an idManifest through OpenEXR (file_calls_test.cpp runs it).
target_compile_definitions(deepcut_cpp_tests PRIVATE
  "DEEPCUT_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\""
  "DEEPCUT_ID_MANIFEST_WRITER=\"$<TARGET_FILE:id_manifest_writer>\"")
target_link_libraries(deepcut_cpp_tests PRIVATE
  deepcut::deepcut OpenEXR::OpenEXR OpenImageIO::OpenImageIO GTest::gtest GTest::gtest_main
  nlohmann_json::nlohmann_json)
gtest_discover_tests(deepcut_cpp_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# OpenEXR's CompositeDeepScanLine behind the conformance runner's stdin/stdout protocol
# (python -m deepcut.conformance --impl openexr); built, run by the Python tests.
add_executable(deepcut_openexr_adaptor openexr_adaptor.cpp)
target_compile_features(deepcut_openexr_adaptor PRIVATE cxx_std_17)
target_compile_options(deepcut_openexr_adaptor PRIVATE -Wall -Wextra)
target_link_libraries(deepcut_openexr_adaptor PRIVATE OpenEXR::OpenEXR nlohmann_json::nlohmann_json)

# The adapters (include/deepcut/oiio.hpp, openexr.hpp) and their drop-ins, through the
# in-tree deepcut::oiio and deepcut::openexr targets; the headers are held to -Werror.
add_executable(deepcut_adapter_tests
  test_data.cpp
  loaders.cpp
  peers.cpp
  vectors.cpp
  oiio_dropins_test.cpp
  oiio_flat_into_test.cpp
  openexr_adapters_test.cpp)
target_compile_options(deepcut_adapter_tests PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(deepcut_adapter_tests PRIVATE
  "DEEPCUT_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
target_link_libraries(deepcut_adapter_tests PRIVATE
  deepcut::oiio deepcut::openexr GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
gtest_discover_tests(deepcut_adapter_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
# Nothing leaked through the adapters, also on their failure paths (when valgrind is
# installed; definite leaks only: rayon's pool keeps its memory).
find_program(VALGRIND valgrind)
if(VALGRIND)
  add_test(NAME adapters.no_leaks
    COMMAND ${VALGRIND} --leak-check=full --errors-for-leak-kinds=definite --error-exitcode=3
            $<TARGET_FILE:deepcut_adapter_tests>
            "--gtest_filter=OiioDropIns.BadInput*:OiioAdapters.*:OiioDropInsVsImageBufAlgo.*:OpenExrCompositing.BadSamples*:OpenExrAdapters.Bad*")
  set_tests_properties(adapters.no_leaks PROPERTIES TIMEOUT 600)
endif()

# The C ABI tests alone (bad calls, the wrapper, threads; also in deepcut_cpp_tests), quick to
# build for valgrind and ThreadSanitizer (scripts/sanitize.sh); built, not run by ctest.
add_executable(deepcut_capi_tests bad_calls_test.cpp wrapper_test.cpp threads_test.cpp)
target_compile_features(deepcut_capi_tests PRIVATE cxx_std_17)
target_compile_options(deepcut_capi_tests PRIVATE -Wall -Wextra)
target_link_libraries(deepcut_capi_tests PRIVATE deepcut::deepcut GTest::gtest GTest::gtest_main)

# OpenEXR's own validator (checkOpenEXRFile with its core checks, libOpenEXRUtil) over the
# files given; python/tests/test_readers.py runs it over every kind of file deepcut writes.
add_executable(deepcut_exr_check exr_check.cpp)
target_compile_features(deepcut_exr_check PRIVATE cxx_std_17)
target_compile_options(deepcut_exr_check PRIVATE -Wall -Wextra)
target_link_libraries(deepcut_exr_check PRIVATE OpenEXR::OpenEXRUtil OpenEXR::OpenEXR)

# Deep EXR I/O speed against OpenEXR (scripts/bench_io.sh); built, not run by ctest.
add_executable(bench_io bench_io.cpp)
target_compile_features(bench_io PRIVATE cxx_std_17)
target_compile_options(bench_io PRIVATE -Wall -Wextra)
target_link_libraries(bench_io PRIVATE deepcut::deepcut OpenEXR::OpenEXR)

# A deep file with an idManifest written by OpenEXR itself, for cli/tests/id_manifest.rs (which
# builds its own copy) and file_calls_test.cpp (which runs this one).
add_executable(id_manifest_writer id_manifest_writer.cpp)
target_compile_features(id_manifest_writer PRIVATE cxx_std_17)
target_compile_options(id_manifest_writer PRIVATE -Wall -Wextra)
target_link_libraries(id_manifest_writer PRIVATE OpenEXR::OpenEXR)
add_dependencies(deepcut_cpp_tests id_manifest_writer)

# deepcut against OpenImageIO and OpenEXR, speed against error (scripts/bench.sh); built, not
# run by ctest.
add_executable(bench_composite
  loaders.cpp
  bench/main.cpp
  bench/deep.cpp
  bench/synthetic.cpp
  bench/reference.cpp
  bench/peer_oiio.cpp
  bench/peer_openexr.cpp
  bench/tools.cpp
  bench/timing.cpp
  bench/memory.cpp
  bench/bandwidth.cpp
  bench/report.cpp
  bench/image_set.cpp
  bench/lowres_cases.cpp
  bench/toolkit_cases.cpp
  bench/sparse_cases.cpp
  bench/synthetic_cases.cpp
  bench/sweeps.cpp
  bench/whole_process.cpp
  bench/targets.cpp)
target_compile_features(bench_composite PRIVATE cxx_std_17)
target_compile_options(bench_composite PRIVATE -Wall -Wextra)
target_link_libraries(bench_composite PRIVATE
  deepcut::deepcut OpenEXR::OpenEXR OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json Threads::Threads)

# --- the installed package ------------------------------------------------------------------
set(DEEPCUT_TEST_PREFIX "${PROJECT_BINARY_DIR}/test-install")
add_test(NAME install.prefix
  COMMAND ${CMAKE_COMMAND} -E rm -rf "${DEEPCUT_TEST_PREFIX}")
add_test(NAME install.run
  COMMAND ${CMAKE_COMMAND} --install "${PROJECT_BINARY_DIR}" --prefix "${DEEPCUT_TEST_PREFIX}"
          --config $<CONFIG>)
set_tests_properties(install.prefix PROPERTIES FIXTURES_SETUP deepcut_install_clean)
set_tests_properties(install.run PROPERTIES
  FIXTURES_REQUIRED deepcut_install_clean FIXTURES_SETUP deepcut_installed)

set(_strict -Wall -Wextra -Wpedantic -Werror -fsyntax-only -I "${DEEPCUT_TEST_PREFIX}/include")
add_test(NAME installed_header.c99
  COMMAND ${CMAKE_C_COMPILER} -std=c99 ${_strict} -x c "${CMAKE_CURRENT_SOURCE_DIR}/header_alone.c")
add_test(NAME installed_header.cxx17
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 ${_strict} -x c++ "${CMAKE_CURRENT_SOURCE_DIR}/header_alone.c")
add_test(NAME installed_wrapper.cxx17
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 ${_strict} -x c++ "${CMAKE_CURRENT_SOURCE_DIR}/wrapper_alone.cpp")

add_test(NAME consumer.find_package
  COMMAND ${CMAKE_CTEST_COMMAND}
    --build-and-test "${CMAKE_CURRENT_SOURCE_DIR}/consumer" "${CMAKE_CURRENT_BINARY_DIR}/consumer-cmake"
    --build-generator "${CMAKE_GENERATOR}"
    --build-noclean
    --build-options
      "-DCMAKE_PREFIX_PATH=${DEEPCUT_TEST_PREFIX}"
      "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF"
      "-DCMAKE_BUILD_TYPE=Release"
      "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DDEEPCUT_EXPECT_DIR=${DEEPCUT_TEST_PREFIX}"
    --test-command "${CMAKE_CURRENT_BINARY_DIR}/consumer-cmake/deepcut_consumer")
add_test(NAME consumer.pkg_config
  COMMAND ${CMAKE_COMMAND}
    "-DPREFIX=${DEEPCUT_TEST_PREFIX}"
    "-DLIBDIR=${CMAKE_INSTALL_LIBDIR}"
    "-DCXX=${CMAKE_CXX_COMPILER}"
    "-DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer/main.cpp"
    "-DOUT=${CMAKE_CURRENT_BINARY_DIR}/consumer-pkgconfig"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer_pkg_config.cmake")
set_tests_properties(installed_header.c99 installed_header.cxx17 installed_wrapper.cxx17
                     consumer.find_package consumer.pkg_config
  PROPERTIES FIXTURES_REQUIRED deepcut_installed)

# --- the install as a user makes it: no tests, `all`, then install -------------------------
# A fresh build tree of this source with DEEPCUT_BUILD_TESTS=OFF, built with the default target
# and installed; the consumers below are built against that install only. cargo's folder is
# shared so the Rust library is not compiled twice (hence the same DEEPCUT_BUILD_COMMAND: the
# command's crates change the library's features), but the build tree gets its library only
# if `all` runs cargo (the install takes it from the build tree).
set(DEEPCUT_PLAIN_BUILD "${PROJECT_BINARY_DIR}/plain-build")
set(DEEPCUT_PLAIN_PREFIX "${PROJECT_BINARY_DIR}/plain-install")
add_test(NAME plain_install.clean
  COMMAND ${CMAKE_COMMAND} -E rm -rf "${DEEPCUT_PLAIN_BUILD}" "${DEEPCUT_PLAIN_PREFIX}")
add_test(NAME plain_install.configure
  COMMAND ${CMAKE_COMMAND} -S "${PROJECT_SOURCE_DIR}" -B "${DEEPCUT_PLAIN_BUILD}"
          -G "${CMAKE_GENERATOR}" -DDEEPCUT_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=Release
          "-DDEEPCUT_BUILD_COMMAND=${DEEPCUT_BUILD_COMMAND}"
          "-DDEEPCUT_CARGO_TARGET_DIR=${DEEPCUT_CARGO_TARGET_DIR}")
add_test(NAME plain_install.build COMMAND ${CMAKE_COMMAND} --build "${DEEPCUT_PLAIN_BUILD}")
add_test(NAME plain_install.install
  COMMAND ${CMAKE_COMMAND} --install "${DEEPCUT_PLAIN_BUILD}" --prefix "${DEEPCUT_PLAIN_PREFIX}")
set_tests_properties(plain_install.clean PROPERTIES FIXTURES_SETUP deepcut_plain_clean)
set_tests_properties(plain_install.configure PROPERTIES
  FIXTURES_REQUIRED deepcut_plain_clean FIXTURES_SETUP deepcut_plain_configured)
set_tests_properties(plain_install.build PROPERTIES TIMEOUT 1800
  FIXTURES_REQUIRED deepcut_plain_configured FIXTURES_SETUP deepcut_plain_built)
set_tests_properties(plain_install.install PROPERTIES
  FIXTURES_REQUIRED deepcut_plain_built FIXTURES_SETUP deepcut_plain_installed)

add_test(NAME plain_consumer.find_package
  COMMAND ${CMAKE_CTEST_COMMAND}
    --build-and-test "${CMAKE_CURRENT_SOURCE_DIR}/consumer" "${CMAKE_CURRENT_BINARY_DIR}/plain-consumer-cmake"
    --build-generator "${CMAKE_GENERATOR}"
    --build-options
      "-DCMAKE_PREFIX_PATH=${DEEPCUT_PLAIN_PREFIX}"
      "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF"
      "-DCMAKE_BUILD_TYPE=Release"
      "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DDEEPCUT_EXPECT_DIR=${DEEPCUT_PLAIN_PREFIX}"
    --test-command "${CMAKE_CURRENT_BINARY_DIR}/plain-consumer-cmake/deepcut_consumer")
add_test(NAME plain_consumer.components
  COMMAND ${CMAKE_CTEST_COMMAND}
    --build-and-test "${CMAKE_CURRENT_SOURCE_DIR}/consumer_adapters" "${CMAKE_CURRENT_BINARY_DIR}/plain-consumer-adapters"
    --build-generator "${CMAKE_GENERATOR}"
    --build-options
      "-DCMAKE_PREFIX_PATH=${DEEPCUT_PLAIN_PREFIX}"
      "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF"
      "-DCMAKE_BUILD_TYPE=Release"
      "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DDEEPCUT_EXPECT_DIR=${DEEPCUT_PLAIN_PREFIX}"
    --test-command "${CMAKE_CURRENT_BINARY_DIR}/plain-consumer-adapters/deepcut_consumer_adapters")
# A component that does not exist fails find_package, saying which.
add_test(NAME plain_consumer.unknown_component
  COMMAND ${CMAKE_COMMAND} -S "${CMAKE_CURRENT_SOURCE_DIR}/find_components"
          -B "${CMAKE_CURRENT_BINARY_DIR}/plain-find-components"
          "-DCMAKE_PREFIX_PATH=${DEEPCUT_PLAIN_PREFIX}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
          -DCOMPONENTS=NoSuchPeer)
set_tests_properties(plain_consumer.unknown_component PROPERTIES
  PASS_REGULAR_EXPRESSION "unknown component NoSuchPeer")
add_test(NAME plain_consumer.pkg_config
  COMMAND ${CMAKE_COMMAND}
    "-DPREFIX=${DEEPCUT_PLAIN_PREFIX}"
    "-DLIBDIR=${CMAKE_INSTALL_LIBDIR}"
    "-DCXX=${CMAKE_CXX_COMPILER}"
    "-DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer/main.cpp"
    "-DOUT=${CMAKE_CURRENT_BINARY_DIR}/plain-consumer-pkgconfig"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer_pkg_config.cmake")
add_test(NAME plain_consumer.pkg_config_adapters
  COMMAND ${CMAKE_COMMAND}
    "-DPREFIX=${DEEPCUT_PLAIN_PREFIX}"
    "-DLIBDIR=${CMAKE_INSTALL_LIBDIR}"
    "-DCXX=${CMAKE_CXX_COMPILER}"
    "-DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer_adapters/main.cpp"
    "-DOUT=${CMAKE_CURRENT_BINARY_DIR}/plain-consumer-pkgconfig-adapters"
    "-DMODULES=deepcut-oiio deepcut-openexr"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer_pkg_config.cmake")
set_tests_properties(plain_consumer.find_package plain_consumer.components
                     plain_consumer.unknown_component plain_consumer.pkg_config
                     plain_consumer.pkg_config_adapters
  PROPERTIES FIXTURES_REQUIRED deepcut_plain_installed)
