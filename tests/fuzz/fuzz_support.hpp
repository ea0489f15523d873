// Shared by the fuzz targets: the invariant check (a broken invariant prints what broke and traps,
// which libFuzzer reports as a crash with the input that caused it) and the scratch path a target
// writes its input to for a reader that takes a file or folder.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace evigrid::fuzz {

inline void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "invariant broken: %s\n", what);
  __builtin_trap();
}

/// /dev/shm/evigrid_fuzz_<name>_<pid> (a file or a folder, as the target uses it), removed when the
/// fuzzer exits normally (a crash leaves it for inspection). One per target and process: the first
/// call's name counts.
inline std::filesystem::path scratch_path(const std::string& name) {
  // A plain array: the exit handler runs after static objects are destroyed.
  static char path[256] = {};
  if (path[0] == '\0') {
    std::snprintf(path, sizeof(path), "/dev/shm/evigrid_fuzz_%s_%d", name.c_str(), static_cast<int>(::getpid()));
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    });
  }
  return path;
}

}  // namespace evigrid::fuzz
