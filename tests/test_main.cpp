// The main of every test binary: the tests run with a temporary folder of their own.
//
// Tests write their logs, maps and outputs under std::filesystem::temp_directory_path(), and the
// evigrid processes they start inherit the environment. This main makes a private folder under the
// system's temporary folder (mkdtemp, evigrid_test_XXXXXX), points TMPDIR at it for the whole run
// and removes it when every test passed, so a test run leaves nothing behind (they used to leave
// their folders in /tmp: tens of GB after a few hundred runs). A run with a failure keeps the folder
// and prints its path; EVIGRID_KEEP_TEST_TMP=1 keeps it always.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  std::error_code ec;
  std::filesystem::path base = std::filesystem::temp_directory_path(ec);
  if (ec) base = "/tmp";
  const std::string pattern = (base / "evigrid_test_XXXXXX").string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const char* dir = ::mkdtemp(name.data());
  if (dir == nullptr) {
    std::fprintf(stderr, "cannot create a private test folder under %s; the tests use it directly\n", base.c_str());
  } else {
    ::setenv("TMPDIR", dir, 1);
  }
  const int rc = RUN_ALL_TESTS();
  if (dir != nullptr) {
    const char* keep = std::getenv("EVIGRID_KEEP_TEST_TMP");
    const bool keep_always = keep != nullptr && *keep != '\0' && std::string(keep) != "0";
    if (rc == 0 && !keep_always) {
      std::filesystem::remove_all(dir, ec);
      if (ec) std::fprintf(stderr, "could not remove the test folder %s: %s\n", dir, ec.message().c_str());
    } else {
      std::fprintf(stderr, "test files kept in %s\n", dir);
    }
  }
  return rc;
}
