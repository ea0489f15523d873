// `evigrid run`: maps from live sensors.
#include "tools/cli_common.hpp"

namespace evigrid::cli {

void register_run(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("run", "maps from live sensors");
  add_common_options(sub, ctx.common);
  sub->callback([&ctx] {
    ctx.run = [](const config::Config&) { return not_implemented("evigrid run", 6); };
  });
}

}  // namespace evigrid::cli
