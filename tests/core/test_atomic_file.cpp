// AtomicFile: a file is replaced whole or not at all, through a temporary name no one else holds.
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <vector>

#include <atomic>
#include <cerrno>

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "evigrid/atomic_file.hpp"
#include "tests/support/file_size_limit.hpp"
#include "tests/support/files.hpp"
#include "tests/support/temp_dir.hpp"

// A disk whose flush fails (EIO from fsync: a failing device, a lost NFS server, a full thin
// volume) cannot be made here, so this executable's own fsync stands in for libc's (the core is a
// static library linked into it, so its calls come here): while `g_fsync_fail_in` is n > 0, the n-th
// call from now fails with EIO; every other call is the real system call.
namespace {
std::atomic<int> g_fsync_fail_in{0};
}  // namespace

extern "C" int fsync(int fd) {
  if (g_fsync_fail_in.load() > 0 && g_fsync_fail_in.fetch_sub(1) == 1) {
    errno = EIO;
    return -1;
  }
  return static_cast<int>(::syscall(SYS_fsync, fd));
}

namespace evigrid {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

struct TempDir : test::TempDir {
  TempDir() : test::TempDir("evigrid_atomic_file_") {}
};

/// Entries of the folder other than `keep`.
std::size_t others(const fs::path& dir, const fs::path& keep) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path() == keep ? 0U : 1U;
  return n;
}

std::string write(const fs::path& file, const std::string& text, bool durable = false) {
  return write_file_atomic(file, std::as_bytes(std::span(text.data(), text.size())), durable);
}

TEST(AtomicFile, ReplacesTheFileWholeAndLeavesNoTemporary) {
  const TempDir dir;
  const fs::path file = dir.path / "a.txt";
  std::ofstream(file) << "the previous contents, longer than the new";
  {
    AtomicFile f(file);
    EXPECT_THAT(f.temp_path().string(), StartsWith(file.string() + ".saving." + std::to_string(::getpid()) + "."));
    f.write("new ", 4);
    // Until the commit the target keeps its old bytes.
    EXPECT_EQ(test::file_bytes(file), "the previous contents, longer than the new");
    f.write("bytes", 5);
    EXPECT_EQ(f.commit(true), "");
  }
  EXPECT_EQ(test::file_bytes(file), "new bytes");
  EXPECT_EQ(others(dir.path, file), 0U);
  EXPECT_EQ(write(file, ""), "");  // an empty file is a file too
  EXPECT_TRUE(fs::exists(file));
  EXPECT_EQ(fs::file_size(file), 0U);
}

TEST(AtomicFile, WithoutACommitTheTargetIsUntouchedAndTheTemporaryGone) {
  const TempDir dir;
  const fs::path file = dir.path / "a.txt";
  std::ofstream(file) << "old";
  {
    AtomicFile f(file);
    f.write("half a fi", 9);
    EXPECT_TRUE(fs::exists(f.temp_path()));
  }  // e.g. an exception thrown while the bytes were being made
  EXPECT_EQ(test::file_bytes(file), "old");
  EXPECT_EQ(others(dir.path, file), 0U);
}

TEST(AtomicFile, NeverOpensANameSomeoneElseHoldsNorFollowsASymlinkThere) {
  const TempDir dir;
  const fs::path file = dir.path / "a.txt";
  const fs::path victim = dir.path / "victim.txt";
  std::ofstream(victim) << "not yours";
  // The name the next write would take (the counter after this one's), planted as a symlink to
  // the victim: O_TRUNC through it would empty the victim, a rename would put the link in place.
  std::string next;
  {
    AtomicFile probe(file);
    const std::string t = probe.temp_path().string();
    const auto dot = t.rfind('.');
    next = t.substr(0, dot + 1) + std::to_string(std::stoull(t.substr(dot + 1)) + 1);
  }
  fs::create_symlink(victim, next);
  EXPECT_EQ(write(file, "mine"), "");
  EXPECT_EQ(test::file_bytes(victim), "not yours");
  EXPECT_EQ(test::file_bytes(file), "mine");
  EXPECT_FALSE(fs::is_symlink(file));
  EXPECT_TRUE(fs::is_symlink(next)) << "what was planted is left alone";
}

TEST(AtomicFile, AWriteTheDiskCannotHoldFailsNamingTheFileAndKeepsThePrevious) {
  const TempDir dir;
  const fs::path file = dir.path / "full.bin";
  ASSERT_EQ(write(file, std::string(100, 'a')), "");
  std::string error;
  {
    const test::FileSizeLimit limit(150);
    ASSERT_TRUE(limit.ok());
    try {
      write(file, std::string(300, 'b'));
    } catch (const AtomicFileError& e) {
      error = e.what();
    }
  }
  EXPECT_THAT(error, HasSubstr("full.bin.saving."));
  EXPECT_THAT(error, HasSubstr("write failed: File too large"));
  EXPECT_EQ(test::file_bytes(file), std::string(100, 'a'));
  EXPECT_EQ(others(dir.path, file), 0U);
}

TEST(AtomicFile, ARenameThatFailsNamesTheFileAndRemovesTheTemporary) {
  const TempDir dir;
  const fs::path busy = dir.path / "busy";  // a folder with something in it cannot be replaced by a file
  fs::create_directories(busy / "x");
  try {
    write(busy, "data");
    FAIL() << "expected AtomicFileError";
  } catch (const AtomicFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr(busy.string() + ": cannot move the new file into place: "));
  }
  EXPECT_EQ(others(dir.path, busy), 0U);
  // A folder that does not exist: the temporary cannot be created.
  try {
    write(dir.path / "missing" / "a.txt", "data");
    FAIL() << "expected AtomicFileError";
  } catch (const AtomicFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr((dir.path / "missing" / "a.txt").string() + ".saving."));
    EXPECT_THAT(e.what(), HasSubstr("cannot create: No such file or directory"));
  }
}

TEST(AtomicFile, AFlushToDiskThatFailsKeepsThePreviousFileAndSaysSoNamingTheFile) {
  const TempDir dir;
  const fs::path file = dir.path / "map.bin";
  ASSERT_EQ(write(file, "the previous map", /*durable=*/true), "");
  g_fsync_fail_in = 1;  // the new file's fsync
  std::string error;
  try {
    write(file, "the new map", /*durable=*/true);
  } catch (const AtomicFileError& e) {
    error = e.what();
  }
  EXPECT_EQ(g_fsync_fail_in.load(), 0);  // it was asked
  EXPECT_THAT(error, HasSubstr((dir.path / "map.bin.saving.").string()));
  EXPECT_THAT(error, HasSubstr("cannot flush to disk: Input/output error"));
  EXPECT_EQ(test::file_bytes(file), "the previous map");
  EXPECT_EQ(others(dir.path, file), 0U);  // the temporary is gone
  // Not durable: no fsync asked, nothing to fail.
  g_fsync_fail_in = 1;
  EXPECT_EQ(write(file, "the new map"), "");
  EXPECT_EQ(test::file_bytes(file), "the new map");
  g_fsync_fail_in = 0;
}

TEST(AtomicFile, AFolderThatCannotBeSyncedLeavesTheNewFileInPlaceAndSaysWhy) {
  const TempDir dir;
  const fs::path file = dir.path / "map.bin";
  ASSERT_EQ(write(file, "the previous map", /*durable=*/true), "");
  g_fsync_fail_in = 2;  // the file's fsync passes, the folder's fails
  const std::string said = write(file, "the new map", /*durable=*/true);
  EXPECT_EQ(g_fsync_fail_in.load(), 0);
  EXPECT_THAT(said, HasSubstr(dir.path.string() + ": cannot sync the folder after writing map.bin: Input/output error"));
  EXPECT_THAT(said, HasSubstr("the file is in place"));
  EXPECT_EQ(test::file_bytes(file), "the new map");
  EXPECT_EQ(others(dir.path, file), 0U);
}

/// A pid no process has now: a child that has exited and been reaped (until the kernel reuses it,
/// which takes a wrap of the pid space).
pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST(AtomicFile, TemporariesOfProcessesNoLongerRunningAreRemovedAndNothingElse) {
  const TempDir dir;
  const fs::path file = dir.path / "map.evigmap";
  ASSERT_EQ(write(file, "the map"), "");
  const pid_t dead = dead_pid();
  const std::string stem = file.string() + ".saving.";
  const fs::path abandoned = stem + std::to_string(dead) + ".0";
  const fs::path abandoned2 = stem + std::to_string(dead) + ".17";
  const fs::path own = stem + std::to_string(::getpid()) + ".3";  // a write of this process
  const fs::path running = stem + std::to_string(::getppid()) + ".0";  // of a running process
  const fs::path other_file = dir.path / ("other.evigmap.saving." + std::to_string(dead) + ".0");
  const fs::path odd = stem + std::to_string(dead) + ".0.bak";
  const fs::path no_count = stem + std::to_string(dead);
  const fs::path link = stem + std::to_string(dead) + ".1";
  for (const fs::path& p : {abandoned, abandoned2, own, running, other_file, odd, no_count}) std::ofstream(p) << "x";
  fs::create_symlink(file, link);
  std::vector<fs::path> removed = remove_abandoned_temporaries(file);
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<fs::path>{abandoned, abandoned2}));
  EXPECT_FALSE(fs::exists(abandoned));
  EXPECT_FALSE(fs::exists(abandoned2));
  for (const fs::path& p : {own, running, other_file, odd, no_count, file}) EXPECT_TRUE(fs::exists(p)) << p;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(test::file_bytes(file), "the map");
  EXPECT_TRUE(remove_abandoned_temporaries(file).empty());  // nothing more
  EXPECT_TRUE(remove_abandoned_temporaries(dir.path / "missing" / "m.evigmap").empty());  // no folder: nothing
}

}  // namespace
}  // namespace evigrid
