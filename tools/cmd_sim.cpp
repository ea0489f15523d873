// `evigrid sim --out DIR [--duration S] [--seed N] [--scenario NAME]`: writes a simulated drive as a
// RobotCar-format log (extrinsics/ and models/ inside) with ground truth under DIR/ground_truth/.
// Flags override the config section `sim`.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include "evigrid/stereo_model.hpp"
#include "tools/cli_common.hpp"
#include "tools/sim/simulate.hpp"

namespace evigrid::cli {

void register_sim(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("sim", "writes a simulated drive as a RobotCar-format log with ground truth");
  add_common_options(sub, ctx.common);
  struct Args {
    std::string out;
    double duration_s = -1.0;
    long long seed = -1;
    std::string scenario;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("--out", args->out, "output log folder (created)")->required();
  sub->add_option("--duration", args->duration_s, "simulated seconds (default: the scenario's, urban 35 s)")
      ->check(CLI::Range(0.1, 3600.0));
  sub->add_option("--seed", args->seed, "random seed (same seed, same files)")->check(CLI::Range(0LL, 1LL << 62));
  sub->add_option("--scenario", args->scenario, "urban (default drive), wall, box or empty")
      ->check(CLI::IsMember(sim::scenario_names()));
  sub->callback([&ctx, args] {
    ctx.run = [args](const config::Config& cfg) {
      sim::SimOptions o = cfg.sim;
      // The truth observes what the mapping can use: echoes within laser.max_range_m, camera pixels
      // at the depths the stereo model's U-disparity counts (with this config's camera and scale) and
      // in the image rows it processes.
      const DepthRange stereo_depths = u_disparity_depth_range(
          scale_camera(cfg.stereo.camera, cfg.stereo.image.scale), cfg.stereo.model, cfg.stereo.disparity.num_disparities);
      o.truth_ranges = {cfg.laser.max_range_m, stereo_depths.near_m, stereo_depths.far_m,
                        cfg.stereo.model.roi_top_frac, cfg.stereo.model.roi_bottom_frac};
      if (args->duration_s > 0.0) o.duration_s = args->duration_s;
      if (args->seed >= 0) o.seed = static_cast<std::uint64_t>(args->seed);
      if (!args->scenario.empty()) o.scenario = args->scenario;
      const sim::Scene scene = sim::scene_from_options(o);
      spdlog::info("sim: scenario '{}', seed {}, {:.1f} s, {}x{} images, {} obstacles -> {}", scene.name, scene.seed,
                   scene.duration_s, scene.calib.stereo_model.width, scene.calib.stereo_model.height,
                   scene.objects.size(), args->out);
      const bool tty = isatty(fileno(stderr)) != 0;
      const auto start = std::chrono::steady_clock::now();
      double last_report = -1.0;
      const sim::SimSummary sum = sim::write_simulation(
          scene, args->out, o.png_compression, [&](double fraction, double sim_t) {
            const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            const double rate = el > 0 ? sim_t / el : 0.0;
            const double eta = fraction > 0 ? el * (1.0 - fraction) / fraction : 0.0;
            if (tty) {
              std::fprintf(stderr, "\r  sim %5.1f %%  %.1f s simulated, %.2fx real time, ETA %.0f s   ", 100.0 * fraction,
                           sim_t, rate, eta);
              if (fraction >= 1.0) std::fputc('\n', stderr);
            } else if (el - last_report >= 5.0 || fraction >= 1.0) {
              last_report = el;
              spdlog::info("sim: {:.0f} % ({:.1f} s simulated, {:.2f}x real time, ETA {:.0f} s)", 100.0 * fraction, sim_t,
                           rate, eta);
            }
          });
      std::printf("wrote %s: %llu LD-MRS scans (%llu points), %llu stereo pairs, %llu INS rows; ground truth with %llu "
                  "obstacles (%llu static ones in view never hit by the laser) in %s/ground_truth; %.1f s\n",
                  args->out.c_str(), static_cast<unsigned long long>(sum.ldmrs_scans),
                  static_cast<unsigned long long>(sum.ldmrs_points), static_cast<unsigned long long>(sum.stereo_pairs),
                  static_cast<unsigned long long>(sum.ins_rows), static_cast<unsigned long long>(sum.obstacles),
                  static_cast<unsigned long long>(sum.obstacles_never_hit), args->out.c_str(), sum.seconds);
      return 0;
    };
  });
}

}  // namespace evigrid::cli
