// `evigrid eval`: scores a run against ground truth.
#include "tools/cli_common.hpp"

namespace evigrid::cli {

void register_eval(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("eval", "scores a run against ground truth");
  add_common_options(sub, ctx.common);
  sub->callback([&ctx] {
    ctx.run = [](const config::Config&) { return not_implemented("evigrid eval", 7); };
  });
}

}  // namespace evigrid::cli
