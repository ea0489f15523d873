// `evigrid replay`: maps a recorded log.
#include "tools/cli_common.hpp"

namespace evigrid::cli {

void register_replay(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("replay", "maps a recorded log");
  add_common_options(sub, ctx.common);
  sub->callback([&ctx] {
    ctx.run = [](const config::Config&) { return not_implemented("evigrid replay", 6); };
  });
}

}  // namespace evigrid::cli
