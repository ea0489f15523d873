// A GoogleTest fixture parameterised over every SIMD path: each test forces its path and skips, with
// a message, when this CPU cannot run it. Used by the fusion-kernel and quality tests.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "evigrid/simd_path.hpp"

namespace evigrid::testing {

class SimdPathTest : public ::testing::TestWithParam<SimdPath> {
 protected:
  void SetUp() override {
    if (!is_available(GetParam())) {
      GTEST_SKIP() << "this CPU cannot run the " << to_string(GetParam()) << " path";
    }
  }
};

inline const auto kAllPaths =
    ::testing::Values(SimdPath::kScalar, SimdPath::kPortable, SimdPath::kAvx2, SimdPath::kAvx512);

inline std::string path_name(const ::testing::TestParamInfo<SimdPath>& info) {
  return std::string(to_string(info.param));
}

}  // namespace evigrid::testing
