// The command line's --set KEY=VALUE over a config file (tools/config/config_node.hpp): keys in the
// file and keys it leaves out, sections it does not have, lists, the order of repeated keys, and
// errors that name the argument rather than a line of the file.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tools/config/config.hpp"

namespace evigrid::config {
namespace {

const char* kFile =
    "laser:\n"
    "  lambda: 0.7\n"
    "  max_range_m: 40.0\n"
    "eval:\n"
    "  tolerance_m: 0.5\n";

Config read_with(const std::vector<std::string>& args, const std::string& yaml = kFile) {
  std::vector<Override> set;
  for (const std::string& a : args) set.push_back(parse_override(a));
  ConfigNode root = parse_yaml(yaml, "t.yaml", set);
  Config cfg = default_config();
  read_config(root, cfg);
  return cfg;
}

std::string error_with(const std::vector<std::string>& args, const std::string& yaml = kFile) {
  try {
    (void)read_with(args, yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigSet, AKeyOfTheFileTakesTheArgumentsValueAndTheOthersKeepTheFiles) {
  const Config cfg = read_with({"laser.lambda=0.9"});
  EXPECT_FLOAT_EQ(static_cast<float>(cfg.laser.lambda), 0.9F);
  EXPECT_DOUBLE_EQ(cfg.laser.max_range_m, 40.0);  // the file's, beside it
  EXPECT_DOUBLE_EQ(cfg.eval.tolerance_m, 0.5);
}

TEST(ConfigSet, AKeyOrASectionTheFileLeavesOutIsCreated) {
  const Config defaults = default_config();
  const Config cfg = read_with({"laser.min_range_m=1.5", "lifelong.release_s=0.8", "stereo.model.see_through_slices=7"});
  EXPECT_DOUBLE_EQ(cfg.laser.min_range_m, 1.5);
  EXPECT_NE(defaults.laser.min_range_m, 1.5);
  EXPECT_DOUBLE_EQ(cfg.lifelong.release_s, 0.8);
  EXPECT_EQ(cfg.stereo.model.see_through_slices, 7);
  EXPECT_FLOAT_EQ(static_cast<float>(cfg.laser.lambda), 0.7F);
}

TEST(ConfigSet, AValueIsYamlSoAListIsOne) {
  const Config cfg = read_with({"laser.layers=[0, 2]"});
  EXPECT_EQ(cfg.laser.layer_mask, 0b101U);
}

TEST(ConfigSet, ALaterArgumentForTheSameKeyWins) {
  EXPECT_DOUBLE_EQ(read_with({"eval.tolerance_m=0.3", "eval.tolerance_m=0.4"}).eval.tolerance_m, 0.4);
  EXPECT_DOUBLE_EQ(read_with({"eval.tolerance_m=0.4", "eval.tolerance_m=0.3"}).eval.tolerance_m, 0.3);
}

TEST(ConfigSet, WithoutAFileTheArgumentsGoOverTheDefaults) {
  const Config cfg = defaults_with({parse_override("eval.tolerance_m=0.8")});
  EXPECT_DOUBLE_EQ(cfg.eval.tolerance_m, 0.8);
  EXPECT_EQ(cfg.laser.lambda, default_config().laser.lambda);
  EXPECT_NE(cfg.source.find("--set eval.tolerance_m=0.8"), std::string::npos) << cfg.source;
}

TEST(ConfigSet, AValueOutOfRangeOrOfTheWrongTypeNamesTheArgumentNotTheFile) {
  const std::string range = error_with({"laser.lambda=2"});
  EXPECT_NE(range.find("--set laser.lambda=2: key 'laser.lambda': value 2"), std::string::npos) << range;
  EXPECT_EQ(range.find("t.yaml"), std::string::npos) << "the file holds 0.7, not 2: " << range;
  const std::string type = error_with({"eval.tolerance_m=far"});
  EXPECT_NE(type.find("--set eval.tolerance_m=far: key 'eval.tolerance_m': wrong type"), std::string::npos) << type;
  // A key of the file that no argument touched still names its line.
  const std::string file = error_with({"eval.tolerance_m=0.4"}, "laser:\n  lambda: 5\n");
  EXPECT_NE(file.find("t.yaml:2: key 'laser.lambda'"), std::string::npos) << file;
}

TEST(ConfigSet, AnUnknownKeyOrSectionNamesTheArgument) {
  const std::string key = error_with({"laser.lamda=0.8"});
  EXPECT_NE(key.find("--set laser.lamda=0.8: unknown key 'laser.lamda'"), std::string::npos) << key;
  const std::string section = error_with({"stereo.modle.confidence=0.5"});
  EXPECT_NE(section.find("--set stereo.modle.confidence=0.5: unknown key 'stereo.modle'"), std::string::npos) << section;
  const std::string top = error_with({"lazer.lambda=0.8"});
  EXPECT_NE(top.find("--set lazer.lambda=0.8: unknown key 'lazer'"), std::string::npos) << top;
}

TEST(ConfigSet, ASectionGivenWholeIsOneArgumentForEveryKeyInIt) {
  const Config cfg = read_with({"laser={lambda: 0.8, min_range_m: 1.0}"});
  EXPECT_FLOAT_EQ(static_cast<float>(cfg.laser.lambda), 0.8F);
  EXPECT_DOUBLE_EQ(cfg.laser.max_range_m, default_config().laser.max_range_m) << "the whole section is the argument's";
  const std::string range = error_with({"laser={lambda: 2}"});
  EXPECT_NE(range.find("--set laser={lambda: 2}: key 'laser.lambda': value 2"), std::string::npos) << range;
  const std::string unknown = error_with({"laser={lamda: 0.8}"});
  EXPECT_NE(unknown.find("--set laser={lamda: 0.8}: unknown key 'laser.lamda'"), std::string::npos) << unknown;
}

TEST(ConfigSet, AKeyThroughAValueAndAValueWhereASectionGoesAreRefused) {
  const std::string through = error_with({"laser.lambda.x=1"});
  EXPECT_NE(through.find("--set laser.lambda.x=1: 'laser.lambda' is a value, not a section of keys"), std::string::npos)
      << through;
  const std::string section = error_with({"laser=3"});
  EXPECT_NE(section.find("--set laser=3: key 'laser': expected a mapping"), std::string::npos) << section;
}

TEST(ConfigSet, AMalformedArgumentIsRefusedSayingWhatIsWrong) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"laser.lambda", "no '='"},
      {"=0.8", "no key before '='"},
      {"laser..lambda=0.8", "an empty part in the key 'laser..lambda'"},
      {".lambda=0.8", "an empty part"},
      {"laser.lambda.=0.8", "an empty part"},
      {"laser.lam bda=0.8", "'lam bda' is not a key name"},
      {"laser.lambda=", "no value after '='"},
      {"laser.lambda=  ", "no value after '='"},
  };
  for (const auto& [arg, why] : cases) {
    try {
      (void)parse_override(arg);
      ADD_FAILURE() << arg << " accepted";
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("--set " + arg + ": " + why, 0), 0U) << m;
      EXPECT_NE(m.find("expected KEY=VALUE"), std::string::npos) << m;
    }
  }
  const Override o = parse_override("stereo.image.calibration=a=b.yaml");  // the first '=' splits
  EXPECT_EQ(o.key, "stereo.image.calibration");
  EXPECT_EQ(o.value, "a=b.yaml");
  const std::string yaml = error_with({"laser.layers=[0, 1"});
  EXPECT_NE(yaml.find("--set laser.layers=[0, 1: the value is not YAML"), std::string::npos) << yaml;
}

TEST(ConfigSet, AFileThatIsNotAMappingIsStillRefusedAsSuch) {
  const std::string e = error_with({"laser.lambda=0.8"}, "[1, 2]\n");
  EXPECT_NE(e.find("t.yaml:1: '(top level)' must be a mapping"), std::string::npos) << e;
}

}  // namespace
}  // namespace evigrid::config
