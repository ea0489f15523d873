// AVX-512F path of the grid fusion kernel (the template in fusion_kernel_simd.hpp). Compiled with
// -mavx512f -ffp-contract=off (src/algebra.cmake) and only called when the CPU reports it.
#include "src/fusion_kernel_simd.hpp"

namespace evigrid::detail {

void fuse_avx512(const FusionArgs& args, Rule rule) { fuse_simd<Avx512Ops>(args, rule); }

}  // namespace evigrid::detail
