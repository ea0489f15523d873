// Atomic file writes (include/evigrid/atomic_file.hpp).
#include "evigrid/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <utility>

namespace evigrid {

namespace {
std::string why(int err) { return std::strerror(err); }
}  // namespace

AtomicFile::AtomicFile(std::filesystem::path file) : file_(std::move(file)) {
  static std::atomic<std::uint64_t> writes{0};
  for (int attempt = 0; attempt < 8 && fd_ < 0; ++attempt) {
    tmp_ = file_.string() + ".saving." + std::to_string(::getpid()) + "." + std::to_string(writes.fetch_add(1));
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd_ < 0 && errno != EEXIST) break;
  }
  if (fd_ < 0) throw AtomicFileError(tmp_.string() + ": cannot create: " + why(errno));
}

AtomicFile::~AtomicFile() {
  if (done_) return;
  if (fd_ >= 0) ::close(fd_);
  ::unlink(tmp_.c_str());
}

void AtomicFile::write(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd_, p + written, size - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw AtomicFileError(tmp_.string() + ": write failed: " + why(errno));
    }
    written += static_cast<std::size_t>(n);
  }
}

std::string AtomicFile::commit(bool durable) {
  const int synced = !durable || ::fsync(fd_) == 0 ? 0 : errno;
  const int closed = ::close(fd_) == 0 ? 0 : errno;  // closed whether or not fsync failed
  fd_ = -1;
  if (synced != 0 || closed != 0) {
    throw AtomicFileError(tmp_.string() + ": cannot flush to disk: " + why(synced != 0 ? synced : closed));
  }
  if (::rename(tmp_.c_str(), file_.c_str()) != 0) {
    throw AtomicFileError(file_.string() + ": cannot move the new file into place: " + why(errno));
  }
  done_ = true;
  if (!durable) return {};
  // Make the rename itself durable. The new file is in place either way; a folder that cannot be
  // synced only means the rename might not survive a power cut, which is worth a line in the log.
  const std::filesystem::path dir = file_.has_parent_path() ? file_.parent_path() : std::filesystem::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  const int dir_err = dfd < 0 ? errno : ::fsync(dfd) == 0 ? 0 : errno;
  if (dfd >= 0) ::close(dfd);
  if (dir_err == 0) return {};
  return dir.string() + ": cannot sync the folder after writing " + file_.filename().string() + ": " + why(dir_err) +
         " (the file is in place; a power cut might undo the rename)";
}

std::string write_file_atomic(const std::filesystem::path& file, std::span<const std::byte> bytes, bool durable) {
  AtomicFile f(file);
  f.write(bytes.data(), bytes.size());
  return f.commit(durable);
}

}  // namespace evigrid
