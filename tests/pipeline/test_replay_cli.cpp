// `evigrid replay` as a user runs it: bit-identical outputs for --threads 1 and 2, and SIGINT
// mid-run finishes the frames in flight, writes the outputs and exits 0; --start/--end replay a window.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "small_log.hpp"
#include "tests/support/cli_process.hpp"
#include "tests/support/files.hpp"

namespace evigrid::cli {
namespace {

using namespace test;
using ::evigrid::test::file_bytes;
using ::evigrid::test::run_cli_all_output;
using ::evigrid::test::spawn_cli;
using ::evigrid::test::wait_exit;

const char* kConfig = R"(
pipeline:
  stereo_max_width: 160
  stereo_max_height: 120
stereo:
  camera:
    width: 160
    height: 120
replay:
  stereo_format: mono
)";

class ReplayCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest -j runs this suite's tests as parallel processes.
    dir_ = fs::temp_directory_path() / ("evigrid_test_replay_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write_log(dir_ / "log");
    std::ofstream(dir_ / "small.yaml") << kConfig;
  }
  static fs::path dir_;
};
fs::path ReplayCli::dir_;

TEST_F(ReplayCli, ThreadCountDoesNotChangeAByteOfTheOutput) {
  for (const char* t : {"1", "2"}) {
    const pid_t pid = spawn_cli({"replay", (dir_ / "log").string(), "--out", (dir_ / (std::string("t") + t)).string(),
                             "--threads", t, "--config", (dir_ / "small.yaml").string()},
                            dir_ / (std::string("t") + t + ".log"));
    ASSERT_EQ(wait_exit(pid), 0) << file_bytes(dir_ / (std::string("t") + t + ".log"));
  }
  for (const char* f : {"map/geometry.json", "map/fused.npy", "map/laser.npy", "map/stereo.npy", "map/lifelong.png",
                        "trajectory.csv"}) {
    const std::string a = file_bytes(dir_ / "t1" / f), b = file_bytes(dir_ / "t2" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between --threads 1 and --threads 2";
  }
}

TEST_F(ReplayCli, ReadOnlyCountsEveryMessageAndWritesNothing) {
  // Every stream of the log read and counted, nothing mapped: no --out needed, and none made.
  const fs::path log = dir_ / "read_only.log";
  const auto before = std::distance(fs::directory_iterator(dir_), fs::directory_iterator{});
  ASSERT_EQ(run_cli_all_output({"replay", (dir_ / "log").string(), "--read-only", "--config", (dir_ / "small.yaml").string()},
                               log),
            0)
      << file_bytes(log);
  const std::string said = file_bytes(log);
  EXPECT_NE(said.find("stream    scheduled  published"), std::string::npos) << said;
  for (const char* stream : {"ins", "ldmrs", "stereo"}) {
    const std::size_t at = said.find(std::string("\n") + stream + " ");
    ASSERT_NE(at, std::string::npos) << stream << "\n" << said;
    // scheduled = published, nothing missing or corrupt.
    std::istringstream row(said.substr(at + 1, said.find('\n', at + 1) - at - 1));
    std::string name;
    long scheduled = -1, published = -2, missing = -1, corrupt = -1;
    row >> name >> scheduled >> published >> missing >> corrupt;
    EXPECT_GT(scheduled, 0) << stream;
    EXPECT_EQ(published, scheduled) << stream;
    EXPECT_EQ(missing, 0) << stream;
    EXPECT_EQ(corrupt, 0) << stream;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}), before + 1);  // the log file only
  // Without --read-only, --out is required.
  EXPECT_NE(run_cli_all_output({"replay", (dir_ / "log").string()}, log), 0);
  EXPECT_NE(file_bytes(log).find("--out"), std::string::npos) << file_bytes(log);
}

TEST_F(ReplayCli, SigintFinishesFramesInFlightWritesOutputsAndExitsZero) {
  // Paced at half speed the 2 s log takes 4 s; interrupt it after about one second of log.
  const pid_t pid = spawn_cli({"replay", (dir_ / "log").string(), "--out", (dir_ / "int").string(), "--realtime",
                           "--speed", "0.5", "--config", (dir_ / "small.yaml").string()},
                          dir_ / "int.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  kill(pid, SIGINT);
  ASSERT_EQ(wait_exit(pid), 0) << file_bytes(dir_ / "int.log");
  EXPECT_TRUE(fs::exists(dir_ / "int" / "map" / "fused.npy"));
  EXPECT_TRUE(fs::exists(dir_ / "int" / "map" / "lifelong.png"));
  std::ifstream traj(dir_ / "int" / "trajectory.csv");
  std::size_t rows = 0;
  for (std::string line; std::getline(traj, line);) ++rows;
  EXPECT_GE(rows, 1U) << "the trajectory file is written (with its header) even when interrupted";
  EXPECT_LT(rows, 1U + 57U) << "the replay stopped early";
}

TEST_F(ReplayCli, StartAndEndReplayOnlyThatWindowOfTheLog) {
  const fs::path out = dir_ / "window";
  const pid_t pid = spawn_cli({"replay", (dir_ / "log").string(), "--out", out.string(), "--start", "0.5", "--end",
                               "1.5", "--config", (dir_ / "small.yaml").string()},
                              dir_ / "window.log");
  ASSERT_EQ(wait_exit(pid), 0) << file_bytes(dir_ / "window.log");
  const auto rows = ::evigrid::test::read_csv(out / "trajectory.csv");
  ASSERT_GT(rows.size(), 10U) << "header and the units of one second of log";
  const std::int64_t start = kT0 + 500'000, end = kT0 + 1'500'000;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::int64_t t = std::stoll(rows[i].at(0));
    EXPECT_GE(t, start) << "row " << i;
    EXPECT_LE(t, end) << "row " << i;
  }
  // Nothing inside the window is lost at its edges: the first and last units lie within one
  // laser period (80 ms) of them.
  EXPECT_LT(std::stoll(rows[1].at(0)) - start, 80'000);
  EXPECT_LT(end - std::stoll(rows.back().at(0)), 80'000);
}

TEST_F(ReplayCli, EndBeforeStartIsRefusedSayingWhichFlags) {
  const pid_t pid = spawn_cli({"replay", (dir_ / "log").string(), "--out", (dir_ / "bad_window").string(), "--start",
                               "1.5", "--end", "0.5", "--config", (dir_ / "small.yaml").string()},
                              dir_ / "bad_window.log");
  EXPECT_EQ(wait_exit(pid), 1);
  const std::string log = file_bytes(dir_ / "bad_window.log");
  EXPECT_NE(log.find("--end"), std::string::npos) << log;
  EXPECT_NE(log.find("--start"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir_ / "bad_window" / "trajectory.csv"));
}

}  // namespace
}  // namespace evigrid::cli
