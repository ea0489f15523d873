// Which instruction set a grid kernel (fusion, quality reduction) runs with. One binary runs on any
// x86-64: the AVX2 and AVX-512 paths are separate translation units compiled with their own flags
// and chosen at run time from what the CPU reports (__builtin_cpu_supports).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace evigrid {

enum class SimdPath : std::uint8_t {
  kScalar,    // plain reference loop, compiled so that the compiler does not vectorise it
  kPortable,  // auto-vectorised loop for the baseline ISA (SSE2 on x86-64, NEON/… elsewhere)
  kAvx2,      // x86-64 AVX2 + FMA intrinsics
  kAvx512,    // x86-64 AVX-512F intrinsics
};

/// The paths this CPU can run, in the order of the enum (scalar and portable always).
[[nodiscard]] std::span<const SimdPath> available_paths();
[[nodiscard]] bool is_available(SimdPath path);
/// The fastest available path (AVX-512 > AVX2 > portable).
[[nodiscard]] SimdPath best_path();

/// "scalar", "portable", "avx2", "avx512".
[[nodiscard]] std::string_view to_string(SimdPath path);
/// Inverse of to_string(); std::nullopt for any other text (config readers add "auto").
[[nodiscard]] std::optional<SimdPath> simd_path_from_string(std::string_view name);

}  // namespace evigrid
