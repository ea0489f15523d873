// The grid fusion kernel: every path the CPU can run (each forced) against the scalar rule, on
// random grids of awkward sizes, in place and out of place, aligned and unaligned.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "evigrid/bba.hpp"
#include "evigrid/fusion_kernel.hpp"
#include "evigrid/grid.hpp"
#include "evigrid/simd_path.hpp"
#include "tests/core/random_bba.hpp"
#include "tests/core/simd_path_test.hpp"

namespace evigrid {
namespace {

struct Size {
  int width;
  int height;
};

// 1×1, widths below, at and above the vector widths (4, 8, 16), and a 1000×999 grid whose 999000
// cells are no multiple of 16 and large enough for the non-temporal-store branch.
const Size kSizes[] = {{1, 1}, {3, 1}, {7, 1}, {8, 1}, {15, 1}, {16, 1}, {17, 1}, {17, 3},
                       {31, 2}, {33, 7}, {100, 37}, {1000, 999}};

class FusionKernelPath : public testing::SimdPathTest {};

using RuleFn = Combination (*)(const Bba&, const Bba&);
using KernelFn = void (*)(ConstMassPlanes, ConstMassPlanes, MassPlanes, std::span<float>, SimdPath);

// Expected per cell from the scalar rule of bba.hpp; every path must reproduce it bit for bit
// (same operations, same order), and so certainly within 1e-6.
void check_against_rule(const EvidenceGrid& a, const EvidenceGrid& b, const EvidenceGrid& out,
                        std::span<const float> conflict, RuleFn rule) {
  std::size_t mismatches = 0;
  float worst = 0.0F;
  for (std::size_t i = 0; i < a.cells(); ++i) {
    const Combination want = rule(a.at(i), b.at(i));
    const Bba got = out.at(i);
    const float d = std::max({std::fabs(got.empty - want.m.empty), std::fabs(got.free - want.m.free),
                              std::fabs(got.occ - want.m.occ), std::fabs(got.omega - want.m.omega),
                              conflict.empty() ? 0.0F : std::fabs(conflict[i] - want.conflict)});
    worst = std::max(worst, d);
    if (!(got == want.m) || (!conflict.empty() && conflict[i] != want.conflict)) ++mismatches;
  }
  EXPECT_LE(worst, 1e-6F);
  EXPECT_EQ(mismatches, 0U) << "cells not bit-identical to the scalar rule";
}

void run_sizes(SimdPath path, KernelFn kernel, RuleFn rule, bool with_conflict) {
  std::uint64_t seed = 100;
  for (const Size s : kSizes) {
    SCOPED_TRACE(std::to_string(s.width) + "x" + std::to_string(s.height));
    testing::RandomBba gen(seed++);
    const EvidenceGrid a = gen.grid(s.width, s.height);
    const EvidenceGrid b = gen.grid(s.width, s.height);
    EvidenceGrid out(a.geometry());
    std::vector<float> conflict(with_conflict ? a.cells() : 0, -1.0F);
    kernel(planes(a), planes(b), planes(out), conflict, path);
    check_against_rule(a, b, out, conflict, rule);
  }
}

TEST_P(FusionKernelPath, DempsterEqualsScalarRuleOnAwkwardSizes) {
  run_sizes(GetParam(), &fuse_dempster, &dempster, true);
}

TEST_P(FusionKernelPath, DempsterWithoutConflictPlane) {
  run_sizes(GetParam(), &fuse_dempster, &dempster, false);
}

TEST_P(FusionKernelPath, ConjunctiveEqualsScalarRuleOnAwkwardSizes) {
  run_sizes(GetParam(), &fuse_conjunctive, &conjunctive, true);
}

TEST_P(FusionKernelPath, EqualsScalarReferencePathOnLargeGrid) {
  testing::RandomBba gen(7);
  const EvidenceGrid a = gen.grid(1000, 999), b = gen.grid(1000, 999);
  EvidenceGrid ref, got;
  std::vector<float> k_ref(a.cells()), k_got(a.cells());
  fuse_dempster(a, b, ref, k_ref, SimdPath::kScalar);
  fuse_dempster(a, b, got, k_got, GetParam());
  for (auto [r, g] : {std::pair{ref.free(), got.free()}, std::pair{ref.occ(), got.occ()},
                      std::pair{ref.omega(), got.omega()}, std::pair{ref.empty(), got.empty()}}) {
    ASSERT_EQ(std::memcmp(r.data(), g.data(), r.size_bytes()), 0);
  }
  ASSERT_EQ(std::memcmp(k_ref.data(), k_got.data(), k_ref.size() * sizeof(float)), 0);
}

TEST_P(FusionKernelPath, TotalConflictIsVacuousWithConflictOneInEveryLane) {
  // 37 cells (not a multiple of any width), all totally conflicting in different ways.
  const GridGeometry geo{0.4, 0, 0, 37, 1, Frame::kVehicle};
  EvidenceGrid a(geo), b(geo), out(geo);
  for (std::size_t i = 0; i < a.cells(); ++i) {
    switch (i % 3) {
      case 0: a.set(i, Bba{0, 1, 0, 0}); b.set(i, Bba{0, 0, 1, 0}); break;
      case 1: a.set(i, Bba{0, 0, 1, 0}); b.set(i, Bba{0, 1, 0, 0}); break;
      default: a.set(i, Bba{1, 0, 0, 0}); b.set(i, Bba{0, 0.2F, 0.3F, 0.5F}); break;
    }
  }
  std::vector<float> k(a.cells(), 0.0F);
  fuse_dempster(a, b, out, k, GetParam());
  for (std::size_t i = 0; i < a.cells(); ++i) {
    EXPECT_EQ(out.at(i), kVacuous) << i;
    EXPECT_EQ(k[i], 1.0F) << i;
  }
}

TEST_P(FusionKernelPath, InPlaceEqualsOutOfPlace) {
  for (const Size s : {Size{17, 3}, Size{1000, 999}}) {
    testing::RandomBba gen(11);
    EvidenceGrid a = gen.grid(s.width, s.height);
    const EvidenceGrid b = gen.grid(s.width, s.height);
    EvidenceGrid expected;
    fuse_conjunctive(a, b, expected, {}, SimdPath::kScalar);
    fuse_conjunctive(a, b, a, {}, GetParam());  // GG_t = GG_{t−1} ∩ FG, in place
    for (std::size_t i = 0; i < a.cells(); ++i) ASSERT_EQ(a.at(i), expected.at(i)) << i;
    // Dempster into the second operand, with the conflict plane.
    EvidenceGrid c = gen.grid(s.width, s.height);
    std::vector<float> k_expected(c.cells()), k_got(c.cells());
    fuse_dempster(b, c, expected, k_expected, SimdPath::kScalar);
    fuse_dempster(b, c, c, k_got, GetParam());
    for (std::size_t i = 0; i < c.cells(); ++i) ASSERT_EQ(c.at(i), expected.at(i)) << i;
    ASSERT_EQ(k_got, k_expected);
  }
}

TEST_P(FusionKernelPath, UnalignedSpans) {
  // Planes starting one float past a 64-byte boundary: no alignment assumption, no streaming.
  testing::RandomBba gen(12);
  const std::size_t n = 100003;
  std::vector<float> buf(13 * (n + 1));
  std::vector<std::span<float>> p;
  for (std::size_t k = 0; k < 13; ++k) p.push_back(std::span<float>(buf).subspan(k * (n + 1) + 1, n));
  for (std::size_t i = 0; i < n; ++i) {
    const Bba x = gen(), y = gen();
    p[0][i] = x.empty, p[1][i] = x.free, p[2][i] = x.occ, p[3][i] = x.omega;
    p[4][i] = y.empty, p[5][i] = y.free, p[6][i] = y.occ, p[7][i] = y.omega;
  }
  fuse_dempster(MassPlanes{p[0], p[1], p[2], p[3]}, MassPlanes{p[4], p[5], p[6], p[7]},
                MassPlanes{p[8], p[9], p[10], p[11]}, p[12], GetParam());
  for (std::size_t i = 0; i < n; ++i) {
    const Combination c = dempster(Bba{p[0][i], p[1][i], p[2][i], p[3][i]}, Bba{p[4][i], p[5][i], p[6][i], p[7][i]});
    ASSERT_EQ((Bba{p[8][i], p[9][i], p[10][i], p[11][i]}), c.m) << i;
    ASSERT_EQ(p[12][i], c.conflict) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(AllPaths, FusionKernelPath, testing::kAllPaths, testing::path_name);

TEST(FusionKernel, ResultIsValid) {
  testing::RandomBba gen(13);
  const EvidenceGrid a = gen.grid(257, 129), b = gen.grid(257, 129);
  EvidenceGrid out;
  fuse_dempster(a, b, out);
  ASSERT_EQ(out.geometry(), a.geometry());
  for (std::size_t i = 0; i < out.cells(); ++i) ASSERT_TRUE(is_valid(out.at(i), 1e-6F)) << i;
}

TEST(FusionKernel, RejectsMismatchedPlanes) {
  std::vector<float> v4(4, 0.25F), v5(5, 0.25F);
  const MassPlanes four{v4, v4, v4, v4};
  EXPECT_THROW(fuse_dempster(four, MassPlanes{v5, v5, v5, v5}, four, {}), std::invalid_argument);
  EXPECT_THROW(fuse_dempster(four, four, MassPlanes{v4, v4, v5, v4}, {}), std::invalid_argument);
  EXPECT_THROW(fuse_dempster(four, four, four, v5), std::invalid_argument);
  const EvidenceGrid a(GridGeometry{0.4, 0, 0, 4, 4, Frame::kVehicle});
  const EvidenceGrid b(GridGeometry{0.4, 1.0, 0, 4, 4, Frame::kVehicle});  // same size, other place
  EvidenceGrid out;
  EXPECT_THROW(fuse_dempster(a, b, out), std::invalid_argument);
}

TEST(FusionKernel, RejectsPathTheCpuLacks) {
  for (SimdPath p : {SimdPath::kAvx2, SimdPath::kAvx512}) {
    if (is_available(p)) continue;
    const EvidenceGrid a(GridGeometry{0.4, 0, 0, 4, 4, Frame::kVehicle});
    EvidenceGrid out;
    EXPECT_THROW(fuse_dempster(a, a, out, {}, p), std::invalid_argument);
    return;
  }
  GTEST_SKIP() << "this CPU runs every path";
}

TEST(FusionKernel, EmptyGridIsANoOp) {
  std::vector<float> none;
  EXPECT_NO_THROW(fuse_dempster(MassPlanes{none, none, none, none}, MassPlanes{none, none, none, none},
                                MassPlanes{none, none, none, none}, {}));
}

TEST(SimdPaths, ScalarAndPortableAlwaysAvailableBestIsLast) {
  const auto paths = available_paths();
  ASSERT_GE(paths.size(), 2U);
  EXPECT_EQ(paths[0], SimdPath::kScalar);
  EXPECT_EQ(paths[1], SimdPath::kPortable);
  EXPECT_EQ(best_path(), paths.back());
#if defined(__x86_64__)
  EXPECT_EQ(is_available(SimdPath::kAvx512), __builtin_cpu_supports("avx512f") != 0);
#endif
  for (SimdPath p : {SimdPath::kScalar, SimdPath::kPortable, SimdPath::kAvx2, SimdPath::kAvx512}) {
    EXPECT_EQ(simd_path_from_string(to_string(p)), p);
  }
  EXPECT_EQ(simd_path_from_string("sse9"), std::nullopt);
}

}  // namespace
}  // namespace evigrid
