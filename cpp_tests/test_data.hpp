// Where the shared test data is, and skipping a test when a file is absent.
#pragma once

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace test_data {

/// $DEEPCUT_DATA, else <source>/../shared/data.
std::string dir();
/// A path under dir().
std::string file(const std::string& relative);
/// One of the LowResLeftView scene files (Balls.exr, Leaves.exr, Trunks.exr, composited.exr).
std::string lowres(const std::string& name);
/// "" when every path exists, else a message naming the first missing one.
std::string missing(std::initializer_list<std::string> paths);

}  // namespace test_data

/// Skips the current test, saying what is missing, unless every path exists.
#define REQUIRE_DATA(...)                                          \
  do {                                                             \
    const std::string missing_ = test_data::missing({__VA_ARGS__}); \
    if (!missing_.empty()) GTEST_SKIP() << missing_;               \
  } while (0)
