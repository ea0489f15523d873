// `evigrid sim`: writes a simulated drive as a RobotCar-format log with ground truth.
#include "tools/cli_common.hpp"

namespace evigrid::cli {

void register_sim(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("sim", "writes a simulated drive as a RobotCar-format log with ground truth");
  add_common_options(sub, ctx.common);
  sub->callback([&ctx] {
    ctx.run = [](const config::Config&) { return not_implemented("evigrid sim", 3); };
  });
}

}  // namespace evigrid::cli
