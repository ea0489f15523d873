// `evigrid record`: writes live sensors as a RobotCar-format log.
#include "tools/cli_common.hpp"

namespace evigrid::cli {

void register_record(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("record", "writes live sensors as a RobotCar-format log");
  add_common_options(sub, ctx.common);
  sub->callback([&ctx] {
    ctx.run = [](const config::Config&) { return not_implemented("evigrid record", 4); };
  });
}

}  // namespace evigrid::cli
