// AVX2 + FMA path of the grid fusion kernel (the template in fusion_kernel_simd.hpp). Compiled with
// -mavx2 -mfma -ffp-contract=off (src/algebra.cmake) and only called when the CPU reports it.
#include "src/fusion_kernel_simd.hpp"

namespace evigrid::detail {

void fuse_avx2(const FusionArgs& args, Rule rule) { fuse_simd<Avx2Ops>(args, rule); }

}  // namespace evigrid::detail
