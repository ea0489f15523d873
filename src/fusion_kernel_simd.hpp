// The vector fusion kernel, written once over the Ops of simd_ops.hpp and instantiated by
// fusion_kernel_avx2.cpp and fusion_kernel_avx512.cpp. Same operations, in the same order, as
// evigrid::dempster()/conjunctive() in bba.hpp (no FMA, a true division: the units are compiled with
// -ffp-contract=off), hence bit-identical to the scalar reference; the tail uses masked loads and
// stores. Internal linkage only (see simd_ops.hpp).
#pragma once

#include "src/grid_kernels.hpp"
#include "src/simd_ops.hpp"

namespace evigrid::detail {
namespace {

template <class Ops, Rule kRule, bool kConflict, bool kStream, bool kTail>
inline void fuse_step(const FusionArgs& p, std::size_t i, typename Ops::M lanes) {
  using V = typename Ops::V;
  const auto load = [&](const float* src) {
    if constexpr (kTail) {
      return Ops::load(src + i, lanes);
    } else {
      return Ops::load(src + i);
    }
  };
  const auto store = [&](float* dst, V v) {
    if constexpr (kTail) {
      Ops::store(dst + i, v, lanes);
    } else if constexpr (kStream) {
      Ops::stream(dst + i, v);
    } else {
      Ops::store(dst + i, v);
    }
  };
  const V ae = load(p.a_empty), af = load(p.a_free), ao = load(p.a_occ), aw = load(p.a_omega);
  const V be = load(p.b_empty), bf = load(p.b_free), bo = load(p.b_occ), bw = load(p.b_omega);
  const V one = Ops::set1(1.0F);
  const V f = Ops::add(Ops::mul(af, bf), Ops::add(Ops::mul(af, bw), Ops::mul(aw, bf)));
  const V o = Ops::add(Ops::mul(ao, bo), Ops::add(Ops::mul(ao, bw), Ops::mul(aw, bo)));
  const V w = Ops::mul(aw, bw);
  const V k_raw = Ops::add(Ops::add(Ops::mul(af, bo), Ops::mul(ao, bf)), Ops::sub(Ops::add(ae, be), Ops::mul(ae, be)));
  const V k = Ops::select(Ops::gt(k_raw, one), one, k_raw);  // std::min(k, 1.0F)
  if constexpr (kRule == Rule::kConjunctive) {
    store(p.out_empty, k);
    store(p.out_free, f);
    store(p.out_occ, o);
    store(p.out_omega, w);
    if constexpr (kConflict) store(p.conflict, k);
  } else {
    const V kept = Ops::add(Ops::add(f, o), w);
    const auto ok = Ops::ge(kept, Ops::set1(kTotalConflictBelow));
    const V r = Ops::div(one, Ops::select(ok, kept, one));
    const V zero = Ops::zero();
    store(p.out_empty, zero);
    store(p.out_free, Ops::select(ok, Ops::mul(f, r), zero));
    store(p.out_occ, Ops::select(ok, Ops::mul(o, r), zero));
    store(p.out_omega, Ops::select(ok, Ops::mul(w, r), one));  // total conflict: vacuous, K = 1
    if constexpr (kConflict) store(p.conflict, Ops::select(ok, k, one));
  }
}

template <class Ops, Rule kRule, bool kConflict, bool kStream>
void fuse_loop(const FusionArgs& p) {
  std::size_t i = 0;
  for (; i + Ops::kWidth <= p.n; i += Ops::kWidth) fuse_step<Ops, kRule, kConflict, kStream, false>(p, i, Ops::all());
  if (i < p.n) fuse_step<Ops, kRule, kConflict, kStream, true>(p, i, Ops::first(p.n - i));
  if constexpr (kStream) _mm_sfence();  // order the non-temporal stores before any later load
}

template <class Ops, Rule kRule>
void fuse_rule(const FusionArgs& p) {
  const bool c = p.conflict != nullptr;
  if (p.stream) {
    c ? fuse_loop<Ops, kRule, true, true>(p) : fuse_loop<Ops, kRule, false, true>(p);
  } else {
    c ? fuse_loop<Ops, kRule, true, false>(p) : fuse_loop<Ops, kRule, false, false>(p);
  }
}

template <class Ops>
void fuse_simd(const FusionArgs& p, Rule rule) {
  if (rule == Rule::kDempster) {
    fuse_rule<Ops, Rule::kDempster>(p);
  } else {
    fuse_rule<Ops, Rule::kConjunctive>(p);
  }
}

}  // namespace
}  // namespace evigrid::detail
