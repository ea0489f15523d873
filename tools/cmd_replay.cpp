// `evigrid replay LOG --out DIR [--realtime] [--speed X] [--start S] [--end S] [--map FILE]`: maps a recorded log
// (RobotCar format) end to end through the pipeline and writes OUT/map/ and OUT/trajectory.csv,
// with a progress display on stderr. `--read-only` runs helper B's reading pass instead (every
// message read and counted, nothing mapped). SIGINT/SIGTERM: the frames in flight finish, the
// outputs are written, exit 0.
#include <cstdio>
#include <memory>
#include <string>

#include "drivers/replay/replay_config.hpp"
#include "tools/cli_common.hpp"
#include "tools/output/run_manifest.hpp"
#include "tools/progress.hpp"
#include "tools/replay_pass.hpp"
#include "tools/run/replay_mapping.hpp"

namespace evigrid::cli {

void register_replay(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("replay", "maps a recorded log");
  add_common_options(sub, ctx.common);
  struct Args {
    std::string log;
    std::string out;
    bool realtime = false;
    double speed = 0.0;
    std::string map;
    double start_s = -1.0;  // < 0: replay.start_s of the config
    double end_s = -1.0;    // < 0: replay.end_s of the config
    bool read_only = false;
    int debug_stereo = 0;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("LOG", args->log, "RobotCar-format log folder")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--out", args->out, "output folder (map/, trajectory.csv); required unless --read-only");
  sub->add_flag("--realtime", args->realtime, "pace by the recorded timestamps (x --speed)");
  sub->add_option("--speed", args->speed, "with --realtime: recorded seconds per wall second")
      ->check(CLI::Range(0.001, 1000.0));
  sub->add_option("--start", args->start_s,
                  "replay from this many seconds after the log's first stamp (overrides replay.start_s)")
      ->check(CLI::Range(0.0, 1e7));
  sub->add_option("--end", args->end_s,
                  "replay up to this many seconds after the log's first stamp; 0: to the end (overrides "
                  "replay.end_s)")
      ->check(CLI::Range(0.0, 1e7));
  sub->add_option("--map", args->map, "continue a saved map (map persistence, issue 7)");
  sub->add_flag("--read-only", args->read_only, "only read and count every message (no mapping)");
  sub->add_option("--debug-stereo", args->debug_stereo,
                  "write the stereo model's intermediate images (disparity, ground and obstacle masks, V- and "
                  "U-disparity: the paper's Fig. 3) of every Nth stereo frame to OUT/debug_stereo/")
      ->expected(0, 1)
      ->default_str("10")
      ->check(CLI::Range(1, 100000));
  sub->callback([&ctx, args] {
    if (!args->read_only && args->out.empty()) throw CLI::RequiredError("--out");
    ctx.run = [args, &ctx](const config::Config& file_cfg) {
      config::Config cfg = file_cfg;
      if (args->start_s >= 0.0) cfg.replay.start_s = args->start_s;
      if (args->end_s >= 0.0) cfg.replay.end_s = args->end_s;
      // replay_options() refuses a window whose end is not after its start.
      const bool tty = stderr_is_tty();
      if (args->read_only) {
        namespace rp = drivers::replay;
        rp::RobotcarLog log = rp::RobotcarLog::open(args->log, rp::log_options(cfg.replay));
        rp::ReplayOptions ro = rp::replay_options(cfg.replay, log, &cfg.can);
        if (args->realtime) ro.paced = true;
        if (args->speed > 0.0) ro.speed = args->speed;
        const ReplayPassResult r = run_reading_pass(log, ro, stderr, tty);
        print_replay_counts(stderr, log, r.counts);
        return 0;
      }
      ReplayMapOptions o;
      o.log_dir = args->log;
      o.out_dir = args->out;
      o.manifest = output::manifest_of(ctx.argv, ctx.common.config_path, ctx.common.overrides);  // written once --map is loaded
      if (args->realtime) o.realtime = true;
      if (args->speed > 0.0) o.speed = args->speed;
      if (!args->map.empty()) o.map_file = args->map;
      o.debug_stereo_every = args->debug_stereo;
      return map_replay(cfg, o, stderr, tty);
    };
  });
}

}  // namespace evigrid::cli
