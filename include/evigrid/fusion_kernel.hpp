// The grid fusion kernel: two aligned grids combined cell by cell with Dempster's rule (sensor
// fusion FG = LG ⊕ SG', DESIGN.md "Fusion") or with the unnormalised conjunctive rule (temporal
// merge), writing the four masses and, optionally, the per-cell conflict K.
//
// Every path (scalar reference, portable auto-vectorised, AVX2, AVX-512) performs the same IEEE
// operations in the same order as evigrid::dempster()/conjunctive() in bba.hpp — no FMA
// contraction, one true division per cell — so their results are bit-identical to the scalar rule
// (tests/core/test_fusion_kernel.cpp checks it), and a map does not depend on the machine that made
// it. Total conflict gives the vacuous BBA with K = 1 on every path, as dempster() does.
#pragma once

#include <span>

#include "evigrid/grid.hpp"
#include "evigrid/mass_planes.hpp"
#include "evigrid/simd_path.hpp"

namespace evigrid {

/// out = a ⊕ b (Dempster), cell by cell. All planes have the same length n; `conflict` has length n
/// or is empty (then K is not written). `out` may be exactly `a` or `b` (in place); partially
/// overlapping planes are not allowed. Throws std::invalid_argument on mismatched lengths or a path
/// this CPU cannot run (is_available()): both are programming errors, checked once per call.
/// Large grids whose output planes are 64-byte aligned (EvidenceGrid's are) are written with
/// non-temporal stores on the x86 paths.
void fuse_dempster(ConstMassPlanes a, ConstMassPlanes b, MassPlanes out, std::span<float> conflict,
                   SimdPath path = best_path());

/// out = a ∩ b (unnormalised conjunctive rule): out.empty receives K (inherited m(∅) included),
/// as evigrid::conjunctive() does. Same contract as fuse_dempster().
void fuse_conjunctive(ConstMassPlanes a, ConstMassPlanes b, MassPlanes out, std::span<float> conflict,
                      SimdPath path = best_path());

/// Grid overloads: a and b must have equal geometries (std::invalid_argument otherwise); `out` takes
/// that geometry, reallocating only if its own differs (so a reused `out` allocates once). `out` may
/// be `a` or `b`.
void fuse_dempster(const EvidenceGrid& a, const EvidenceGrid& b, EvidenceGrid& out,
                   std::span<float> conflict = {}, SimdPath path = best_path());
void fuse_conjunctive(const EvidenceGrid& a, const EvidenceGrid& b, EvidenceGrid& out,
                      std::span<float> conflict = {}, SimdPath path = best_path());

}  // namespace evigrid
