// The invariant check of the fuzz targets: a broken invariant prints what broke and traps, which
// libFuzzer reports as a crash with the input that caused it.
#pragma once

#include <cstdio>

namespace evigrid::fuzz {

inline void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "invariant broken: %s\n", what);
  __builtin_trap();
}

}  // namespace evigrid::fuzz
