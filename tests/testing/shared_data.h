// Finds the shared development data set (../shared/data/shapes-dev relative to
// the project root). Tests that need it call RADISH_REQUIRE_SHARED_DATA(dir),
// which skips with a clear message when it is absent.
#ifndef RADISH_TESTS_TESTING_SHARED_DATA_H_
#define RADISH_TESTS_TESTING_SHARED_DATA_H_

#include <optional>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace radish::testing {

// The shapes-dev folder, or nullopt when it is not there. RADISH_SHARED_DATA in
// the environment overrides the default location.
std::optional<std::string> ShapesDevDir();

// Model ids of shapes-dev in models.txt order.
std::vector<std::string> ShapesDevModels(const std::string& dir);

std::string ReadFileOrDie(const std::string& path);

}  // namespace radish::testing

#define RADISH_REQUIRE_SHARED_DATA(var)                                       \
  auto var##_opt = ::radish::testing::ShapesDevDir();                         \
  if (!var##_opt) {                                                           \
    GTEST_SKIP() << "shared data set not found at ../shared/data/shapes-dev " \
                    "(relative to the project root); skipping";               \
  }                                                                           \
  const std::string var = *var##_opt

#endif  // RADISH_TESTS_TESTING_SHARED_DATA_H_
