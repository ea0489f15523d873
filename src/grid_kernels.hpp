// Private interface between the public grid kernels (fusion_kernel.cpp, quality.cpp) and their
// per-instruction-set implementations. The AVX2/AVX-512 translation units are compiled with their
// own -m flags, so they must not emit out-of-line copies of any inline function shared with other
// units (the linker could pick the AVX copy for a non-AVX caller): they include only this header
// and <immintrin.h>, and use intrinsics and plain arithmetic.
#pragma once

#include <cstddef>
#include <cstdint>

namespace evigrid::detail {

/// Raw plane pointers of one fusion call. conflict may be null (not written). out may equal a or b.
struct FusionArgs {
  const float* a_empty;
  const float* a_free;
  const float* a_occ;
  const float* a_omega;
  const float* b_empty;
  const float* b_free;
  const float* b_occ;
  const float* b_omega;
  float* out_empty;
  float* out_free;
  float* out_occ;
  float* out_omega;
  float* conflict;
  std::size_t n;
  bool stream;  // non-temporal stores allowed (x86 paths; output planes 64-byte aligned)
};

enum class Rule : std::uint8_t { kDempster, kConjunctive };

void fuse_scalar(const FusionArgs& args, Rule rule);
void fuse_portable(const FusionArgs& args, Rule rule);
#if defined(__x86_64__)
void fuse_avx2(const FusionArgs& args, Rule rule);
void fuse_avx512(const FusionArgs& args, Rule rule);
#endif

/// Raw sums of one quality reduction (means are formed by the caller).
struct QualitySums {
  double entropy = 0.0;
  double specificity = 0.0;
  double observed_entropy = 0.0;
  double observed_specificity = 0.0;
  std::size_t observed = 0;
};

struct QualityArgs {
  const float* empty;
  const float* free;
  const float* occ;
  const float* omega;
  std::size_t n;
};

QualitySums quality_scalar(const QualityArgs& args);
QualitySums quality_portable(const QualityArgs& args);
#if defined(__x86_64__)
QualitySums quality_avx2(const QualityArgs& args);
QualitySums quality_avx512(const QualityArgs& args);
#endif

/// Observed: m(Ω) < 1 − 1e-6 (quality.hpp, kObservedMargin), as a float constant for the kernels.
inline constexpr float kObservedOmegaBelow = 1.0F - 1e-6F;
/// Dempster's total-conflict threshold (bba.hpp, kTotalConflictMass): the smallest normal float.
inline constexpr float kTotalConflictBelow = 1.17549435e-38F;

}  // namespace evigrid::detail
