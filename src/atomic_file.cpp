// Atomic file writes (include/evigrid/atomic_file.hpp).
#include "evigrid/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <charconv>
#include <cstring>
#include <string_view>
#include <system_error>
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

std::vector<std::filesystem::path> remove_abandoned_temporaries(const std::filesystem::path& file) {
  std::vector<std::filesystem::path> removed;
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  const std::string prefix = file.filename().string() + ".saving.";
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) return removed;
  for (const std::filesystem::directory_entry& e : it) {
    const std::string name = e.path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    // "<pid>.<n>", both decimal, nothing else.
    const std::string_view rest = std::string_view(name).substr(prefix.size());
    long long pid = 0;
    const auto [pid_end, pid_err] = std::from_chars(rest.data(), rest.data() + rest.size(), pid);
    if (pid_err != std::errc{} || pid <= 0 || pid_end == rest.data() + rest.size() || *pid_end != '.') continue;
    unsigned long long n = 0;
    const char* n_begin = pid_end + 1;
    const auto [n_end, n_err] = std::from_chars(n_begin, rest.data() + rest.size(), n);
    if (n_err != std::errc{} || n_begin == n_end || n_end != rest.data() + rest.size()) continue;
    if (pid == static_cast<long long>(::getpid())) continue;
    struct stat st {};
    if (::lstat(e.path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // running, or not ours to ask
    if (::unlink(e.path().c_str()) == 0) removed.push_back(e.path());
  }
  return removed;
}

}  // namespace evigrid
