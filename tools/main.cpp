// evigrid: the composition root. Parses the command line and the config, sets up logging and the
// thread count, and runs one subcommand. Exit 0 on success, non-zero with a one-line reason.
#include <csignal>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>

#include "tools/cli_common.hpp"
#include "tools/output/run_manifest.hpp"

namespace evigrid::cli {

void add_common_options(CLI::App* sub, CommonOptions& opts) {
  sub->add_option("--config", opts.config_path, "YAML config file (see config/)")->check(CLI::ExistingFile);
  sub->add_option("--set", opts.overrides,
                  "KEY=VALUE: one config key over the file's (dotted path, YAML value; repeatable), "
                  "e.g. --set stereo.model.see_through_slices=7")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false)  // one value per --set: `--set K=V LOG` leaves LOG to the positional
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("--log-level", opts.log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  sub->add_option("--threads", opts.threads, "worker threads (0: all cores)")->check(CLI::Range(0, 256));
}

std::vector<config::Override> parsed_overrides(const CommonOptions& opts) {
  std::vector<config::Override> out;
  out.reserve(opts.overrides.size());
  for (const std::string& arg : opts.overrides) out.push_back(config::parse_override(arg));
  return out;
}

int not_implemented(const std::string& what, int issue) {
  spdlog::error("{} is not implemented yet (issue {})", what, issue);
  return 2;
}

}  // namespace evigrid::cli

int main(int argc, char** argv) {
  using namespace evigrid;
  // A file-size limit (ulimit -f) makes a write fail with EFBIG, which every writer reports naming
  // its file, instead of killing the process (SIGXFSZ's default) with the map unsaved.
  std::signal(SIGXFSZ, SIG_IGN);
  auto logger = spdlog::stderr_color_mt("evigrid");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

  CLI::App app{"evigrid: evidential occupancy grid maps from a SICK LD-MRS and a stereo camera"};
  app.require_subcommand(1, 1);
  app.set_version_flag("--version", std::string("evigrid ") + evigrid::output::kEvigridVersion);
  cli::Context ctx;
  ctx.argv.assign(argv, argv + argc);
  cli::register_sim(app, ctx);
  cli::register_replay(app, ctx);
  cli::register_run(app, ctx);
  cli::register_record(app, ctx);
  cli::register_ldmrs_emulator(app, ctx);
  cli::register_eval(app, ctx);
  cli::register_bench(app, ctx);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    const std::vector<config::Override> overrides = cli::parsed_overrides(ctx.common);
    config::Config cfg = ctx.common.config_path.empty() ? config::defaults_with(overrides)
                                                         : config::load_config(ctx.common.config_path, overrides);
    if (!ctx.common.log_level.empty()) cfg.general.log_level = ctx.common.log_level;
    if (ctx.common.threads >= 0) cfg.general.threads = ctx.common.threads;
    spdlog::set_level(spdlog::level::from_str(cfg.general.log_level));

    // The one place the thread count is set; nothing below hides its own global_control.
    std::unique_ptr<tbb::global_control> threads;
    if (cfg.general.threads > 0) {
      threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      static_cast<std::size_t>(cfg.general.threads));
    }
    if (!ctx.run) return cli::not_implemented("this subcommand", 0);
    return ctx.run(cfg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "evigrid: error: %s\n", e.what());
    return 1;
  }
}
