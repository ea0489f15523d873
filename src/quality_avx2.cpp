// AVX2 + FMA path of the grid quality reduction (the template in quality_simd.hpp). Compiled with
// -mavx2 -mfma (src/algebra.cmake) and only called when the CPU reports it.
#include "src/quality_simd.hpp"

namespace evigrid::detail {

QualitySums quality_avx2(const QualityArgs& args) { return quality_simd<Avx2Ops>(args); }

}  // namespace evigrid::detail
