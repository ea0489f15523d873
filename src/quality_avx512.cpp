// AVX-512F path of the grid quality reduction (the template in quality_simd.hpp). Compiled with
// -mavx512f (src/algebra.cmake) and only called when the CPU reports it.
#include "src/quality_simd.hpp"

namespace evigrid::detail {

QualitySums quality_avx512(const QualityArgs& args) { return quality_simd<Avx512Ops>(args); }

}  // namespace evigrid::detail
