// `evigrid ldmrs-emulator`: serves the LD-MRS protocol on loopback from a scene or a RobotCar log,
// with fault injection (tools/emulator/ldmrs_emulator.hpp). Prints the address it listens on, then
// serves until SIGINT/SIGTERM or --duration.
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "tools/cli_common.hpp"
#include "tools/emulator/ldmrs_emulator.hpp"
#include "tools/signal_wait.hpp"

namespace evigrid::cli {

namespace {

struct EmulatorArgs {
  int port = 12002;
  std::string bind = "127.0.0.1";
  std::string scene = "room";
  std::string log_dir;
  double rate_hz = 0.0;
  std::uint64_t scans = 0;
  double duration_s = 0.0;
  double clock_offset_s = 0.0;
  std::vector<std::string> faults;
};

/// "KIND:N[:M]" -> the FaultPlan fields (see --fault's help).
void apply_fault(const std::string& spec, emulator::FaultPlan& f) {
  const auto c1 = spec.find(':');
  if (c1 == std::string::npos) throw std::invalid_argument("--fault " + spec + ": expected KIND:N[:M]");
  const std::string kind = spec.substr(0, c1);
  const auto c2 = spec.find(':', c1 + 1);
  int n = 0;
  long m = -1;
  try {
    n = std::stoi(spec.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1));
    if (c2 != std::string::npos) m = std::stol(spec.substr(c2 + 1));
  } catch (const std::exception&) {
    throw std::invalid_argument("--fault " + spec + ": N and M must be integers");
  }
  if (n <= 0 || (c2 != std::string::npos && m <= 0)) throw std::invalid_argument("--fault " + spec + ": N and M must be positive");
  if (kind == "garbage") {
    f.garbage_every = n;
    if (m > 0) f.garbage_bytes = static_cast<std::size_t>(m);
  } else if (kind == "split") {
    f.split_every = n;
    if (m > 0) f.split_bytes = static_cast<std::size_t>(m);
  } else if (kind == "bad-size") {
    f.bad_size_every = n;
  } else if (kind == "error") {
    f.error_every = n;
  } else if (kind == "unknown") {
    f.unknown_every = n;
  } else if (kind == "drop") {
    f.drop_after = n;
    if (m > 0) f.drop_count = static_cast<int>(m);
  } else {
    throw std::invalid_argument("--fault " + spec + ": unknown kind '" + kind +
                                "' (garbage, split, bad-size, error, unknown, drop)");
  }
}

int run_emulator(const EmulatorArgs& a) {
  emulator::EmulatorOptions o;
  o.bind_address = a.bind;
  o.port = static_cast<std::uint16_t>(a.port);
  o.scene = a.scene;
  o.log_dir = a.log_dir;
  o.rate_hz = a.rate_hz;
  o.scan_limit = a.scans;
  o.sensor_clock_offset_us = seconds_to_micros(a.clock_offset_s).count();
  for (const auto& f : a.faults) apply_fault(f, o.faults);
  block_stop_signals();
  emulator::LdmrsEmulator emu(o);
  emu.start();
  std::printf("ldmrs-emulator listening on %s:%u\n", a.bind.c_str(), static_cast<unsigned>(emu.port()));
  std::fflush(stdout);
  wait_for_stop_signal(std::chrono::duration<double>(a.duration_s));
  emu.stop();
  spdlog::info("ldmrs-emulator: {} connections, {} scans sent, {} error messages, {} drops", emu.connections(),
               emu.scans_sent(), emu.error_messages_sent(), emu.drops_done());
  return 0;
}

}  // namespace

void register_ldmrs_emulator(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand(
      "ldmrs-emulator", "serves the LD-MRS protocol on loopback from a scene or a log, with fault injection");
  add_common_options(sub, ctx.common);
  auto args = std::make_shared<EmulatorArgs>();
  sub->add_option("--port", args->port, "TCP port (0: ephemeral; the chosen port is printed)")->check(CLI::Range(0, 65535));
  sub->add_option("--bind", args->bind, "IPv4 address to listen on");
  auto* log = sub->add_option("--log", args->log_dir, "stream the LD-MRS scans of this RobotCar log folder, in a loop")
                  ->check(CLI::ExistingDirectory);
  sub->add_option("--scene", args->scene, "built-in scene: room")->excludes(log);
  sub->add_option("--rate", args->rate_hz, "scans per second (default: the scan frequency parameter)")
      ->check(CLI::Range(0.1, 1000.0));
  sub->add_option("--scans", args->scans, "stop streaming after this many scans (0: no limit)");
  sub->add_option("--duration", args->duration_s, "exit after this many seconds (0: until SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1e7));
  sub->add_option("--clock-offset", args->clock_offset_s, "sensor clock minus host clock until the driver sets it [s]");
  sub->add_option("--fault", args->faults,
                  "inject a fault (repeatable), on every N-th scan: garbage:N[:BYTES], split:N[:BYTES], "
                  "bad-size:N, error:N, unknown:N; drop:N[:TIMES] closes the connection after N scans");
  sub->callback([&ctx, args] {
    ctx.run = [args](const config::Config&) { return run_emulator(*args); };
  });
}

}  // namespace evigrid::cli
