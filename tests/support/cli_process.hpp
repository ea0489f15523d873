// Running the built evigrid executable (EVIGRID_CLI, tests/CMakeLists.txt) as a child process.
#pragma once

#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace evigrid::test {

/// Starts `evigrid args...` with its stderr in `log` (and stdout too unless quiet_stdout, which
/// sends it to /dev/null); returns the child's pid. file_size_limit > 0: the child's RLIMIT_FSIZE
/// (ulimit -f), a disk that is full for every file past that size, the log included.
inline pid_t spawn_cli(const std::vector<std::string>& args, const std::filesystem::path& log,
                       bool quiet_stdout = false, rlim_t file_size_limit = 0) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (file_size_limit > 0) {
      rlimit lim{};
      if (::getrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(125);
      lim.rlim_cur = file_size_limit;
      if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(125);
    }
    if (std::freopen(log.c_str(), "w", stderr) == nullptr) _exit(126);
    if (quiet_stdout ? std::freopen("/dev/null", "w", stdout) == nullptr : ::dup2(STDERR_FILENO, STDOUT_FILENO) < 0) {
      _exit(126);
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(EVIGRID_CLI));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(EVIGRID_CLI, argv.data());
    _exit(127);
  }
  return pid;
}

/// Waits for the child; its exit code, or 128 + the signal that ended it.
inline int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// Runs `evigrid args...` to its end (stderr in `log`, stdout discarded); its exit code.
inline int run_cli(const std::vector<std::string>& args, const std::filesystem::path& log) {
  return wait_exit(spawn_cli(args, log, true));
}

/// As run_cli, with stdout in `log` too (after stderr's lines as they come).
inline int run_cli_all_output(const std::vector<std::string>& args, const std::filesystem::path& log) {
  return wait_exit(spawn_cli(args, log, false));
}

}  // namespace evigrid::test
