// NumPy .npy files (format version 1.0): what evigrid writes its float rasters as, so that a user
// reads them with numpy alone (np.load). Little-endian float32 or uint8, C order.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace evigrid::output {

/// An array read from a .npy file: float32 data with its shape (uint8 files are widened).
struct NpyArray {
  std::vector<std::size_t> shape;
  std::vector<float> data;
};

/// Writes `data` (C order) with `shape` as '<f4'. Atomic: a temporary file renamed over `file`.
/// Throws std::runtime_error naming the file on failure.
void write_npy(const std::filesystem::path& file, std::span<const float> data,
               const std::vector<std::size_t>& shape);
/// Same for '|u1'.
void write_npy(const std::filesystem::path& file, std::span<const std::uint8_t> data,
               const std::vector<std::size_t>& shape);
/// Reads a '<f4' or '|u1' C-order .npy. Throws std::runtime_error naming the file and what is wrong.
NpyArray read_npy(const std::filesystem::path& file);

/// Writes `bytes` to `file` through an AtomicFile (evigrid/atomic_file.hpp), fsynced: an
/// interrupted write never leaves a half file under the final name. Throws AtomicFileError (a
/// std::runtime_error) naming the file; a folder that cannot be synced is logged.
void write_file_atomic(const std::filesystem::path& file, std::span<const char> bytes);

}  // namespace evigrid::output
