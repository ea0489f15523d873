// Reading YAML config at the edge: a node that knows its file and key path, reads typed values
// with range checks, and refuses keys nobody read. Every error names the file, line and key.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace evigrid::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One `--set KEY=VALUE` of the command line: a dotted key path (`stereo.model.confidence`) and
/// the YAML text of its value (`0.5`, `true`, `[0, 1]`).
struct Override {
  std::string key;
  std::string value;
  std::string arg;  // as given, for messages
};

/// Splits "KEY=VALUE" (at the first '='). ConfigError naming the argument when there is no '=',
/// the key is empty, has an empty or non-name part ([A-Za-z0-9_] only), or the value is empty.
Override parse_override(const std::string& arg);

/// A mapping node of a config file. Read keys with get(); call finish() when done so that an
/// unknown (misspelt) key is an error rather than a silently ignored setting.
class ConfigNode {
 public:
  /// `overrides`: the command line's --set arguments applied to the tree, by key path, so that an
  /// error about one of their keys names the argument instead of a line of the file.
  ConfigNode(YAML::Node node, std::string file, std::string path,
             std::shared_ptr<const std::map<std::string, std::string>> overrides = nullptr);

  [[nodiscard]] bool has(const std::string& key) const;
  /// The sub-mapping `key`; an empty mapping when absent (so that defaults apply).
  [[nodiscard]] ConfigNode child(const std::string& key);

  /// Reads `key` into `out` when present; leaves the default otherwise. A wrong type is an error.
  template <class T>
  void get(const std::string& key, T& out);
  /// As get(), and the value must lie in [lo, hi].
  template <class T>
  void get(const std::string& key, T& out, T lo, T hi);
  /// As get() for a string that must be one of `choices`.
  void get_choice(const std::string& key, std::string& out, const std::vector<std::string>& choices);
  /// A list of values (a YAML sequence).
  template <class T>
  void get_list(const std::string& key, std::vector<T>& out);

  /// Error for an unknown key under this node (call after every get()).
  void finish() const;

  /// An error that names the file, the line of `key` (or of this node) and the key path.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  [[nodiscard]] std::string where(const std::string& key) const;
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] std::string key_path(const std::string& key) const;
  /// The --set argument that gave `key` its value, or empty when the file did.
  [[nodiscard]] std::string override_of(const std::string& key) const;

 private:
  [[nodiscard]] YAML::Node value(const std::string& key) const;
  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::shared_ptr<const std::map<std::string, std::string>> overrides_;  // key path -> argument
  std::set<std::string> used_;
};

/// Loads a YAML file as the root ConfigNode; a missing file or a syntax error names the file and line.
ConfigNode load_yaml(const std::filesystem::path& file);
/// Parses YAML text (tests, built-in defaults); `name` stands for the file in messages.
ConfigNode parse_yaml(const std::string& text, const std::string& name);
/// As load_yaml / parse_yaml, with the --set overrides written into the tree, in order (a later
/// one of the same key wins), creating the sections they name. A key through a value
/// (`laser.lambda.x` where laser.lambda is a number) or a value that is not YAML is a ConfigError
/// naming the argument; an unknown key is refused by finish() like one in the file, naming the
/// argument.
ConfigNode load_yaml(const std::filesystem::path& file, const std::vector<Override>& overrides);
ConfigNode parse_yaml(const std::string& text, const std::string& name, const std::vector<Override>& overrides);

// --- template definitions ---------------------------------------------------------------------

template <class T>
void ConfigNode::get(const std::string& key, T& out) {
  used_.insert(key);
  const YAML::Node v = value(key);
  if (!v) return;
  if (!v.IsScalar()) fail(key, "expected a single value");
  try {
    if constexpr (std::is_same_v<T, bool>) {
      const std::string s = v.as<std::string>();
      if (s == "true" || s == "yes" || s == "on") {
        out = true;
      } else if (s == "false" || s == "no" || s == "off") {
        out = false;
      } else {
        fail(key, "expected true or false, got '" + s + "'");
      }
    } else {
      out = v.as<T>();
    }
  } catch (const YAML::BadConversion&) {
    fail(key, "wrong type: cannot read '" + v.as<std::string>() + "' as " +
                  (std::is_integral_v<T> ? "an integer" : std::is_floating_point_v<T> ? "a number" : "text"));
  }
}

template <class T>
void ConfigNode::get(const std::string& key, T& out, T lo, T hi) {
  T v = out;
  get(key, v);
  if (!(v >= lo && v <= hi)) {
    fail(key, "value " + std::to_string(v) + " out of range [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
  }
  out = v;
}

template <class T>
void ConfigNode::get_list(const std::string& key, std::vector<T>& out) {
  used_.insert(key);
  const YAML::Node v = value(key);
  if (!v) return;
  if (!v.IsSequence()) fail(key, "expected a list");
  std::vector<T> result;
  for (std::size_t i = 0; i < v.size(); ++i) {
    try {
      result.push_back(v[i].as<T>());
    } catch (const YAML::BadConversion&) {
      fail(key, "wrong type in list element " + std::to_string(i));
    }
  }
  out = std::move(result);
}

}  // namespace evigrid::config
