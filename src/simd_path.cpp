// Run-time choice of the instruction set for the grid kernels.
#include "evigrid/simd_path.hpp"

#include <array>
#include <cstddef>

namespace evigrid {

namespace {

struct PathTable {
  std::array<SimdPath, 4> paths{};
  std::size_t count = 0;
};

PathTable detect() {
  PathTable t;
  t.paths[t.count++] = SimdPath::kScalar;
  t.paths[t.count++] = SimdPath::kPortable;
#if defined(__x86_64__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) t.paths[t.count++] = SimdPath::kAvx2;
  if (__builtin_cpu_supports("avx512f")) t.paths[t.count++] = SimdPath::kAvx512;
#endif
  return t;
}

const PathTable& table() {
  static const PathTable t = detect();
  return t;
}

}  // namespace

std::span<const SimdPath> available_paths() { return {table().paths.data(), table().count}; }

bool is_available(SimdPath path) {
  for (SimdPath p : available_paths()) {
    if (p == path) return true;
  }
  return false;
}

SimdPath best_path() { return available_paths().back(); }

std::string_view to_string(SimdPath path) {
  switch (path) {
    case SimdPath::kScalar: return "scalar";
    case SimdPath::kPortable: return "portable";
    case SimdPath::kAvx2: return "avx2";
    case SimdPath::kAvx512: return "avx512";
  }
  return "unknown";
}

std::optional<SimdPath> simd_path_from_string(std::string_view name) {
  for (SimdPath p : {SimdPath::kScalar, SimdPath::kPortable, SimdPath::kAvx2, SimdPath::kAvx512}) {
    if (to_string(p) == name) return p;
  }
  return std::nullopt;
}

}  // namespace evigrid
