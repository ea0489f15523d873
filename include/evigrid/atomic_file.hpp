// Writing a file so that no reader ever sees it half written and an interrupted write never
// damages the previous one: the bytes go to a temporary file beside it and are renamed over it
// once complete. The temporary name is new for every write ("<file>.saving.<pid>.<n>": two writes
// of one process never share it), created exclusively and never through a symlink (a name already
// taken, by a killed process of a reused pid or by anything planted there, is skipped, never
// opened), and removed on every failure. Used by the map store, the recorder and the tools' outputs.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace evigrid {

/// Every failure of an AtomicFile, naming the file (or the temporary file) and the reason.
class AtomicFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class AtomicFile {
 public:
  /// Creates the temporary file beside `file` (its folder must exist).
  explicit AtomicFile(std::filesystem::path file);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// Without commit(): closes and removes the temporary file; the target is untouched.
  ~AtomicFile();

  [[nodiscard]] const std::filesystem::path& path() const { return file_; }
  [[nodiscard]] const std::filesystem::path& temp_path() const { return tmp_; }
  /// Appends `size` bytes (short writes and EINTR retried). Throws "<temp>: write failed: why".
  void write(const void* data, std::size_t size);
  /// Closes the file and renames it over the target. With `durable`, fsyncs the file before the
  /// rename and the folder after it. Returns a warning when only the folder could not be synced
  /// (the file is in place; a power cut might undo the rename), else empty. Throws on any other
  /// failure, with the temporary file removed and the target untouched.
  std::string commit(bool durable);

 private:
  std::filesystem::path file_;
  std::filesystem::path tmp_;
  int fd_ = -1;
  bool done_ = false;
};

/// The whole of `bytes` written to `file` through an AtomicFile; returns commit()'s warning.
std::string write_file_atomic(const std::filesystem::path& file, std::span<const std::byte> bytes, bool durable);

/// Removes the temporary files of `file` that writes of processes no longer running left behind
/// (a save killed before its rename: "<file>.saving.<pid>.<n>", a regular file, `pid` not this
/// process and no process at all now). A name of a running process (another writer, or a reused
/// pid) and anything else in the folder are left alone, symlinks too. Returns what it removed;
/// one it cannot remove is skipped (nothing is thrown: this is tidying, not saving).
std::vector<std::filesystem::path> remove_abandoned_temporaries(const std::filesystem::path& file);

}  // namespace evigrid
