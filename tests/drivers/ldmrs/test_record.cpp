// `evigrid record --ldmrs 127.0.0.1:PORT` against the emulator writes a RobotCar-format log that the
// replay reader reads back with the points the emulator sent, within the 1 cm wire resolution.
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/ldmrs/client.hpp"
#include "drivers/ldmrs/protocol.hpp"
#include "drivers/replay/robotcar_reader.hpp"
#include "evigrid/publisher.hpp"
#include "tools/emulator/ldmrs_emulator.hpp"
#include "tests/support/cli_process.hpp"
#include "tests/support/files.hpp"

namespace evigrid::drivers::ldmrs {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("evigrid_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// `evigrid ARGS...` to its end, its stderr in `log`.
int run_cli(const std::vector<std::string>& args, const fs::path& log) { return evigrid::test::run_cli(args, log); }

TEST(LdmrsRecord, RecordedLogReadsBackWithTheSentPointsWithinOneCentimetre) {
  emulator::EmulatorOptions o;
  o.rate_hz = 50.0;
  o.scan_limit = 15;
  emulator::LdmrsEmulator emu(o);
  emu.start();
  const fs::path out = fresh_dir("record");
  // Exits by itself after --duration; the emulator stops streaming after 15 scans.
  const fs::path cli_log = fresh_dir("record_log");
  ASSERT_EQ(run_cli({"record", "--log-level", "warn", "--out", out.string(), "--ldmrs",
                     "127.0.0.1:" + std::to_string(emu.port()), "--duration", "4"},
                    cli_log),
            0)
      << evigrid::test::file_bytes(cli_log);
  fs::remove(cli_log);
  emu.stop();
  EXPECT_FALSE(emu.measuring());  // the recorder sent Stop Measure

  replay::RobotcarLog log = replay::RobotcarLog::open(out);
  const std::size_t n = log.ldmrs_stamps().size();
  ASSERT_GE(n, 1U);
  // Every scan sent before Stop Measure reached the recorder (TCP keeps order).
  EXPECT_EQ(n, emu.scans_sent());
  std::vector<WirePoint> sent;
  LaserScan s;
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(log.read_ldmrs(i, s), replay::ReadStatus::kOk);
    emu.scan_points(i + 1, sent);  // file i is scan k = i + 1 (the pillar moves every scan)
    ASSERT_EQ(s.points.size(), sent.size()) << "scan " << i;
    for (std::size_t j = 0; j < sent.size(); ++j) {
      const WirePoint back = to_wire_point(s.points[j].x_m, s.points[j].y_m, s.points[j].z_m);
      ASSERT_EQ(back.angle_ticks, sent[j].angle_ticks) << i << "/" << j;
      ASSERT_NEAR(back.distance_cm, sent[j].distance_cm, 1) << i << "/" << j;
      ASSERT_EQ(back.layer, sent[j].layer) << i << "/" << j;
      EXPECT_EQ(s.points[j].layer, sent[j].layer);  // recovered from the elevation by the reader
    }
    if (i > 0) {
      EXPECT_GT(log.ldmrs_stamps()[i], log.ldmrs_stamps()[i - 1]);
    }
  }
  // A second recording into the same folder is refused: it would overwrite this one's index and
  // leave its scans unlisted. The log stays as it was.
  const std::string index = evigrid::test::file_bytes(out / "ldmrs.timestamps");
  EXPECT_EQ(run_cli({"record", "--out", out.string(), "--ldmrs", "127.0.0.1:9", "--duration", "1"}, cli_log), 1);
  EXPECT_NE(evigrid::test::file_bytes(cli_log).find(out.string() + ": already holds a log (ldmrs.timestamps)"),
            std::string::npos)
      << evigrid::test::file_bytes(cli_log);
  EXPECT_EQ(evigrid::test::file_bytes(out / "ldmrs.timestamps"), index);
  fs::remove(cli_log);
  fs::remove_all(out);
}

TEST(LdmrsRecord, NothingToRecordIsAnError) {
  const fs::path dir = fresh_dir("record_cfg");
  fs::create_directories(dir);
  const fs::path cfg = dir / "c.yaml";
  {
    std::FILE* f = std::fopen(cfg.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("record:\n  ldmrs: false\n", f);
    std::fclose(f);
  }
  EXPECT_EQ(run_cli({"record", "--config", cfg.string(), "--out", (dir / "out").string(), "--duration", "1"},
                    dir / "err.txt"),
            2);
  fs::remove_all(dir);
}

TEST(CanRecord, MissingInterfaceStopsTheRecordingNamingIt) {
  // No vcan here: the CAN path of `record` can only be shown to refuse what it cannot open, and
  // to do so before any other sensor starts (the LD-MRS address below is never contacted).
  const fs::path dir = fresh_dir("record_can");
  fs::create_directories(dir);
  const fs::path err = dir / "err.txt";
  EXPECT_EQ(run_cli({"record", "--out", (dir / "out").string(), "--can", "evicannope0", "--ldmrs", "127.0.0.1:9",
                     "--duration", "1"},
                    err),
            1);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("'evicannope0' does not exist"), std::string::npos) << text;
  EXPECT_EQ(text.find("LD-MRS"), std::string::npos) << "the LD-MRS was started: " << text;
  fs::remove_all(dir);
}

TEST(LdmrsEmulatorCli, ServesForTheGivenDurationAndExitsZero) {
  const fs::path log = fresh_dir("emulator_cli_log");
  EXPECT_EQ(run_cli({"ldmrs-emulator", "--port", "0", "--duration", "0.3", "--fault", "garbage:3", "--fault", "drop:5:2",
                     "--log-level", "warn"},
                    log),
            0)
      << evigrid::test::file_bytes(log);
  EXPECT_NE(run_cli({"ldmrs-emulator", "--port", "0", "--duration", "0.3", "--fault", "bogus:3"}, log), 0);
  EXPECT_NE(evigrid::test::file_bytes(log).find("bogus"), std::string::npos) << "the bad fault is named";
  fs::remove(log);
}

TEST(LdmrsEmulatorCli, ADriverGetsTheScansTheCommandLineAsksFor) {
  // --bind, --port 0 (the port printed), --scene, --rate, --scans and --clock-offset, seen by a
  // driver that connects: exactly 6 scans, stamped by a sensor clock 100 s ahead of the host's.
  const fs::path log = fresh_dir("emulator_cli_serve_log");
  const pid_t pid = evigrid::test::spawn_cli({"ldmrs-emulator", "--bind", "127.0.0.1", "--port", "0", "--scene", "room",
                                              "--rate", "40", "--scans", "6", "--clock-offset", "100", "--duration", "20"},
                                             log);
  // The address line, printed once it listens.
  std::uint16_t port = 0;
  for (int i = 0; i < 500 && port == 0; ++i) {
    const std::string text = evigrid::test::file_bytes(log);
    const std::string head = "ldmrs-emulator listening on 127.0.0.1:";
    const std::size_t at = text.find(head);
    if (at != std::string::npos && text.find('\n', at) != std::string::npos) {
      port = static_cast<std::uint16_t>(std::stoi(text.substr(at + head.size())));
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  ASSERT_NE(port, 0) << evigrid::test::file_bytes(log);
  RecordingPublisher<LaserScan> rec;
  LdmrsConfig cfg;
  cfg.host = "127.0.0.1";
  cfg.port = port;
  cfg.sync_clock = false;  // keep the sensor's own clock, to see the offset
  cfg.data_timeout_s = 60.0;
  LdmrsClient client(cfg, rec);
  client.start();
  for (int i = 0; i < 1000 && rec.size() < 6; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // a 7th scan would have come by now at 40 Hz
  client.stop();
  ::kill(pid, SIGTERM);
  EXPECT_EQ(evigrid::test::wait_exit(pid), 0) << evigrid::test::file_bytes(log);
  ASSERT_EQ(rec.size(), 6U) << evigrid::test::file_bytes(log);
  EXPECT_GT(rec.messages().front()->points.size(), 100U);  // the room's walls
  EXPECT_NEAR(static_cast<double>(client.clock_offset().count()), -100e6, 30e6);
  fs::remove(log);
}

}  // namespace
}  // namespace evigrid::drivers::ldmrs
