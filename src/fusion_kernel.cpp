// Public entry points of the grid fusion kernel: argument checks, then dispatch to the path.
#include "evigrid/fusion_kernel.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

#include "evigrid/bba.hpp"
#include "src/grid_kernels.hpp"

namespace evigrid {

static_assert(detail::kTotalConflictBelow == kTotalConflictMass, "kernels and dempster() must agree on K = 1");

namespace {

// Non-temporal stores pay off once the output no longer fits in the caches; below this many cells
// (≈ 13 MB of traffic) regular stores keep the result in cache for the next stage.
constexpr std::size_t kStreamMinCells = std::size_t{1} << 18;

bool aligned64(const float* p) { return p == nullptr || (reinterpret_cast<std::uintptr_t>(p) % 64) == 0; }

void require_path(SimdPath path) {
  if (!is_available(path)) {
    throw std::invalid_argument("fusion kernel: path '" + std::string(to_string(path)) +
                                "' is not supported by this CPU");
  }
}

void fuse(ConstMassPlanes a, ConstMassPlanes b, MassPlanes out, std::span<float> conflict,
          SimdPath path, detail::Rule rule) {
  const std::size_t n = a.empty.size();
  if (!a.consistent() || !b.consistent() || !out.consistent() || b.empty.size() != n ||
      out.empty.size() != n || (!conflict.empty() && conflict.size() != n)) {
    throw std::invalid_argument("fusion kernel: mass planes and conflict span must all have the same length");
  }
  require_path(path);
  if (n == 0) return;
  detail::FusionArgs args{a.empty.data(),   a.free.data(),   a.occ.data(),   a.omega.data(),
                          b.empty.data(),   b.free.data(),   b.occ.data(),   b.omega.data(),
                          out.empty.data(), out.free.data(), out.occ.data(), out.omega.data(),
                          conflict.empty() ? nullptr : conflict.data(), n, false};
  args.stream = n >= kStreamMinCells && aligned64(args.out_empty) && aligned64(args.out_free) &&
                aligned64(args.out_occ) && aligned64(args.out_omega) && aligned64(args.conflict);
  switch (path) {
    case SimdPath::kScalar: detail::fuse_scalar(args, rule); return;
    case SimdPath::kPortable: detail::fuse_portable(args, rule); return;
#if defined(__x86_64__)
    case SimdPath::kAvx2: detail::fuse_avx2(args, rule); return;
    case SimdPath::kAvx512: detail::fuse_avx512(args, rule); return;
#else
    case SimdPath::kAvx2:
    case SimdPath::kAvx512: break;
#endif
  }
  throw std::invalid_argument("fusion kernel: unknown path");
}

void fuse_grids(const EvidenceGrid& a, const EvidenceGrid& b, EvidenceGrid& out, std::span<float> conflict,
                SimdPath path, detail::Rule rule) {
  if (!(a.geometry() == b.geometry())) {
    throw std::invalid_argument("fusion kernel: the two grids must have the same geometry");
  }
  if (!(out.geometry() == a.geometry())) out = EvidenceGrid(a.geometry());
  fuse(planes(a), planes(b), planes(out), conflict, path, rule);
}

}  // namespace

void fuse_dempster(ConstMassPlanes a, ConstMassPlanes b, MassPlanes out, std::span<float> conflict,
                   SimdPath path) {
  fuse(a, b, out, conflict, path, detail::Rule::kDempster);
}

void fuse_conjunctive(ConstMassPlanes a, ConstMassPlanes b, MassPlanes out, std::span<float> conflict,
                      SimdPath path) {
  fuse(a, b, out, conflict, path, detail::Rule::kConjunctive);
}

void fuse_dempster(const EvidenceGrid& a, const EvidenceGrid& b, EvidenceGrid& out, std::span<float> conflict,
                   SimdPath path) {
  fuse_grids(a, b, out, conflict, path, detail::Rule::kDempster);
}

void fuse_conjunctive(const EvidenceGrid& a, const EvidenceGrid& b, EvidenceGrid& out,
                      std::span<float> conflict, SimdPath path) {
  fuse_grids(a, b, out, conflict, path, detail::Rule::kConjunctive);
}

}  // namespace evigrid
