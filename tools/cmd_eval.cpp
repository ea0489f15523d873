// `evigrid eval OUT --truth DIR`: scores a run against the simulator's ground truth; prints a
// table and writes JSON (OUT/eval.json unless --json says otherwise).
#include <filesystem>
#include <iostream>
#include <vector>

#include <spdlog/spdlog.h>

#include "tools/cli_common.hpp"
#include "tools/eval/eval.hpp"
#include "tools/output/npy.hpp"

namespace evigrid::cli {

namespace {

/// OUT/run.yaml's config_set (the --set arguments the run was made with); empty without the file
/// or the list (a run made before 2026-12-18's --set).
std::vector<config::Override> run_overrides(const std::filesystem::path& run_yaml) {
  std::vector<config::Override> out;
  if (!std::filesystem::exists(run_yaml)) return out;
  YAML::Node root;
  try {
    root = YAML::LoadFile(run_yaml.string());
  } catch (const YAML::Exception& e) {
    throw config::ConfigError(run_yaml.string() + ": cannot read the run's manifest: " + e.what());
  }
  const YAML::Node set = root.IsMap() ? root["config_set"] : YAML::Node();
  if (!set) return out;
  if (!set.IsSequence()) throw config::ConfigError(run_yaml.string() + ": config_set is not a list");
  for (const YAML::Node& arg : set) {
    if (!arg.IsScalar()) throw config::ConfigError(run_yaml.string() + ": config_set holds something not an argument");
    out.push_back(config::parse_override(arg.Scalar()));
  }
  return out;
}

struct EvalOptions {
  std::string out;
  std::string truth;
  std::string json;
  std::string baseline;
  double tolerance_m = -1.0;
  double occupied_threshold = -1.0;
};
}  // namespace

void register_eval(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<EvalOptions>();
  CLI::App* sub = app.add_subcommand("eval", "scores a run against ground truth");
  add_common_options(sub, ctx.common);
  sub->add_option("OUT", opts->out, "output folder of a run (holds map/)")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--truth", opts->truth, "the simulator's folder (or its ground_truth/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--json", opts->json, "where to write the JSON (default OUT/eval.json)");
  sub->add_option("--baseline", opts->baseline,
                  "another run's output folder, scored with the same truth and parameters; its headline figures "
                  "are printed beside OUT's with the change")
      ->check(CLI::ExistingDirectory);
  sub->add_option("--tolerance", opts->tolerance_m, "match distance [m] (overrides eval.tolerance_m)")
      ->check(CLI::Range(0.0, 10.0));
  sub->add_option("--occupied-threshold", opts->occupied_threshold, "m(O) threshold (overrides eval.occupied_threshold)")
      ->check(CLI::Range(0.0, 1.0));
  sub->callback([&ctx, opts] {
    ctx.run = [opts, &ctx](const config::Config& given) {
      // Without --config the run's own config (OUT/config.yaml and the --set arguments of
      // OUT/run.yaml, run_manifest.hpp) decides the eval section, so that `eval OUT` scores a run
      // as the config it was made with says; eval's own --set arguments come after the run's.
      config::Config cfg = given;
      const std::filesystem::path run_config = std::filesystem::path(opts->out) / "config.yaml";
      std::vector<config::Override> set;
      if (ctx.common.config_path.empty()) set = run_overrides(std::filesystem::path(opts->out) / "run.yaml");
      const bool has_copy = ctx.common.config_path.empty() && std::filesystem::exists(run_config);
      if (has_copy || !set.empty()) {
        for (config::Override& o : parsed_overrides(ctx.common)) set.push_back(std::move(o));
        cfg = has_copy ? config::load_config(run_config, set) : config::defaults_with(set);
        spdlog::info("eval: parameters from {} (the run's config; --config overrides)", cfg.source);
      }
      eval::EvalParams p = cfg.eval;
      if (opts->tolerance_m >= 0) p.tolerance_m = opts->tolerance_m;
      if (opts->occupied_threshold >= 0) p.occupied_threshold = opts->occupied_threshold;
      const std::filesystem::path errors = std::filesystem::path(opts->out) / "eval_fused_errors.png";
      const eval::EvalResult r = eval::evaluate(opts->out, opts->truth, p, errors);
      spdlog::info("wrote {}", errors.string());
      std::cout << eval::to_table(r, p);
      if (!opts->baseline.empty()) {
        const eval::EvalResult base = eval::evaluate(opts->baseline, opts->truth, p);
        std::cout << "\nagainst the baseline " << opts->baseline << " (the same truth and eval parameters):\n"
                  << eval::compare_table(base, r, p);
      }
      const std::filesystem::path json = opts->json.empty() ? std::filesystem::path(opts->out) / "eval.json"
                                                            : std::filesystem::path(opts->json);
      const std::string text = eval::to_json(r, p);
      output::write_file_atomic(json, std::span<const char>(text.data(), text.size()));
      spdlog::info("wrote {}", json.string());
      return 0;
    };
  });
}

}  // namespace evigrid::cli
