// `evigrid run --out DIR [--ldmrs HOST[:PORT]] [--camera LEFT,RIGHT] [--can IFACE] [--duration S]`:
// maps from live sensors until SIGINT/SIGTERM (or the duration); the frames in flight finish and
// OUT/map/ and OUT/trajectory.csv are written; exit 0.
#include <memory>
#include <string>

#include "tools/cli_common.hpp"
#include "tools/output/run_manifest.hpp"
#include "tools/run/live_mapping.hpp"

namespace evigrid::cli {

void register_run(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("run", "maps from live sensors");
  add_common_options(sub, ctx.common);
  struct Args {
    std::string out, ldmrs, camera, can, map;
    double duration_s = 0.0;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("--out", args->out, "output folder (map/, trajectory.csv)")->required();
  sub->add_option("--ldmrs", args->ldmrs, "SICK LD-MRS address HOST[:PORT]");
  sub->add_option("--camera", args->camera, "GigE Vision stereo cameras LEFT,RIGHT (device id, serial or address)");
  sub->add_option("--can", args->can, "SocketCAN interface for odometry (speed, yaw rate)");
  sub->add_option("--map", args->map, "continue a saved map (OUT/map.evigmap of an earlier run)");
  sub->add_option("--duration", args->duration_s, "stop after this many seconds (0: at SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1e7));
  sub->callback([&ctx, args] {
    ctx.run = [args, &ctx](const config::Config& cfg) {
      LiveMapOptions o;
      o.out_dir = args->out;
      o.manifest = output::manifest_of(ctx.argv, ctx.common.config_path, ctx.common.overrides);  // written once --map is loaded
      if (!args->ldmrs.empty()) o.ldmrs = args->ldmrs;
      if (!args->camera.empty()) o.camera = args->camera;
      if (!args->can.empty()) o.can = args->can;
      o.duration_s = args->duration_s;
      if (!args->map.empty()) o.map_file = args->map;
      return map_live(cfg, o);
    };
  });
}

}  // namespace evigrid::cli
