// The reading pass of `evigrid replay`, its progress display and its counts table.
#include <cstdio>

#include <gtest/gtest.h>

#include "drivers/replay/replay_config.hpp"
#include "tests/drivers/replay/log_fixture.hpp"
#include "tools/replay_pass.hpp"

namespace evigrid::cli {
namespace {
namespace fs = std::filesystem;
using evigrid::testing::TempDir;

std::string read_back(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

TEST(ProgressBar, FormatsRateAndEta) {
  ProgressBar::Options o;
  o.label = "replay";
  o.unit = "msgs";
  o.tty = false;
  // 250 of 1000 in 5 s: 50 msgs/s, 750 left: 15 s.
  EXPECT_EQ(ProgressBar::format_line(o, 250, 1000, 5.0, "log 1.0/4.0 s"),
            "replay  25.0% 250/1000 msgs, 50.0 msgs/s, ETA 15s, log 1.0/4.0 s");
  o.tty = true;
  o.bar_width = 10;
  const std::string bar = ProgressBar::format_line(o, 500, 1000, 100.0, "");
  EXPECT_EQ(bar.rfind("replay [#####.....]  50.0%", 0), 0U) << bar;
  EXPECT_NE(bar.find("ETA 1m40s"), std::string::npos) << bar;
  EXPECT_NE(ProgressBar::format_line(o, 1000, 1000, 1.0, "").find("ETA 0s"), std::string::npos);
  EXPECT_NE(ProgressBar::format_line(o, 0, 1000, 0.0, "").find("ETA ?"), std::string::npos);
}

TEST(ProgressBar, PlainLinesWhenNotATtyAndInPlaceRedrawOnATty) {
  std::FILE* plain = std::tmpfile();
  ASSERT_NE(plain, nullptr);
  ProgressBar::Options o;
  o.tty = false;
  o.line_interval = std::chrono::hours(1);  // only the first update and finish() print
  {
    ProgressBar bar(plain, 10, o);
    bar.update(1);
    bar.update(5);
    bar.finish(10);
  }
  const std::string p = read_back(plain);
  EXPECT_EQ(std::count(p.begin(), p.end(), '\n'), 2) << p;
  EXPECT_EQ(p.find('\r'), std::string::npos) << p;
  std::fclose(plain);

  std::FILE* tty = std::tmpfile();
  o.tty = true;
  {
    ProgressBar bar(tty, 10, o);
    bar.update(3);
    bar.finish(10);
  }
  const std::string t = read_back(tty);
  EXPECT_EQ(std::count(t.begin(), t.end(), '\r'), 2) << t;
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 1) << t;
  EXPECT_NE(t.find("100.0%"), std::string::npos) << t;
  std::fclose(tty);
}

TEST(ReplayPass, ReadsTheWholeLogAndPrintsCountsPerStream) {
  TempDir dir("replay_pass");
  testing::write_fixture_log(dir.path);
  {
    drivers::replay::RobotcarLog probe = drivers::replay::RobotcarLog::open(dir.path);
    fs::remove(probe.ldmrs_file(4));
  }
  drivers::replay::RobotcarLog log = drivers::replay::RobotcarLog::open(dir.path);
  std::FILE* progress = std::tmpfile();
  const ReplayPassResult r = run_reading_pass(log, {}, progress, false);
  EXPECT_EQ(r.counts[drivers::replay::ReplayStream::kLdmrs].published, 4U);
  EXPECT_EQ(r.counts[drivers::replay::ReplayStream::kLdmrs].skipped_missing, 1U);
  EXPECT_EQ(r.counts[drivers::replay::ReplayStream::kStereo].published, 6U);
  EXPECT_EQ(r.counts[drivers::replay::ReplayStream::kIns].published, 30U);
  EXPECT_NEAR(r.log_span_s, 0.58, 1e-9);  // INS 0 … 580 ms is the widest stream
  const std::string p = read_back(progress);
  EXPECT_NE(p.find("100.0% 41/41 msgs"), std::string::npos) << p;
  std::fclose(progress);

  std::FILE* table = std::tmpfile();
  print_replay_counts(table, log, r.counts);
  const std::string t = read_back(table);
  EXPECT_NE(t.find("ldmrs             5          4          1          0            0"), std::string::npos) << t;
  EXPECT_NE(t.find("stereo            6          6          0          0            0"), std::string::npos) << t;
  EXPECT_NE(t.find("ins              30         30"), std::string::npos) << t;
  // The fault summary under the table: each kind per stream, its count, the first file.
  EXPECT_NE(t.find("ldmrs    chunk 1 not found: 1 files (first: " + log.ldmrs_file(4).string()), std::string::npos) << t;
  std::fclose(table);
}

TEST(ReplayPass, ConfigWindowIsRelativeToTheLogStart) {
  TempDir dir("replay_pass_window");
  testing::write_fixture_log(dir.path);
  drivers::replay::RobotcarLog log = drivers::replay::RobotcarLog::open(dir.path);
  drivers::replay::ReplayConfig c;
  c.start_s = 0.1;
  c.end_s = 0.2;
  const drivers::replay::ReplayOptions o = drivers::replay::replay_options(c, log);
  ASSERT_TRUE(o.start && o.end);
  EXPECT_EQ(to_micros(*o.start), testing::kT0us + 100'000);
  EXPECT_EQ(to_micros(*o.end), testing::kT0us + 200'000);
  const ReplayPassResult r = run_reading_pass(log, o, nullptr, false);
  EXPECT_EQ(r.counts[drivers::replay::ReplayStream::kIns].published, 6U);  // 100, 120, … 200 ms
  EXPECT_EQ(r.counts[drivers::replay::ReplayStream::kLdmrs].published, 1U);  // 170 ms
  EXPECT_EQ(r.counts[drivers::replay::ReplayStream::kStereo].published, 2U);  // 130, 192.5 ms
}

}  // namespace
}  // namespace evigrid::cli
