// `evigrid bench`: measures latency per stage and end to end.
#include "tools/cli_common.hpp"

namespace evigrid::cli {

void register_bench(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("bench", "measures latency per stage and end to end");
  add_common_options(sub, ctx.common);
  sub->callback([&ctx] {
    ctx.run = [](const config::Config&) { return not_implemented("evigrid bench", 8); };
  });
}

}  // namespace evigrid::cli
