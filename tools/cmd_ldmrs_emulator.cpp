// `evigrid ldmrs-emulator`: serves the LD-MRS protocol on loopback from a scene or a log, with fault injection.
#include "tools/cli_common.hpp"

namespace evigrid::cli {

void register_ldmrs_emulator(CLI::App& app, Context& ctx) {
  CLI::App* sub = app.add_subcommand("ldmrs-emulator", "serves the LD-MRS protocol on loopback from a scene or a log, with fault injection");
  add_common_options(sub, ctx.common);
  sub->callback([&ctx] {
    ctx.run = [](const config::Config&) { return not_implemented("evigrid ldmrs-emulator", 4); };
  });
}

}  // namespace evigrid::cli
