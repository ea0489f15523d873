// ConfigNode: typed, range-checked, unknown-key-refusing access to a YAML mapping.
#include "tools/config/config_node.hpp"

#include <fstream>
#include <map>
#include <sstream>

namespace evigrid::config {

ConfigNode::ConfigNode(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw ConfigError(file_ + ":" + std::to_string(node_.Mark().line + 1) + ": '" +
                      (path_.empty() ? std::string("(top level)") : path_) +
                      "' must be a mapping of keys to values");
  }
  if (!node_ || !node_.IsMap()) return;
  // Every key a plain name, each once: YAML allows a list or a mapping as a key, and a parser
  // keeps one of two equal keys, so that a value written again further down (meant as the one
  // that counts) would silently be ignored.
  std::map<std::string, int> lines;
  for (const auto& kv : node_) {
    const int line = kv.first.Mark().line + 1;
    if (!kv.first.IsScalar()) {
      throw ConfigError(file_ + ":" + std::to_string(line) + ": a key under '" +
                        (path_.empty() ? std::string("(top level)") : path_) +
                        "' is not a name (a list, a mapping or empty)");
    }
    const std::string k = kv.first.Scalar();
    const auto [it, fresh] = lines.emplace(k, line);
    if (!fresh) {
      throw ConfigError(file_ + ":" + std::to_string(line) + ": key '" + key_path(k) + "' appears twice (also at line " +
                        std::to_string(it->second) + "): keep one");
    }
  }
}

std::string ConfigNode::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

YAML::Node ConfigNode::value(const std::string& key) const {
  if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  for (const auto& kv : node_) {
    if (kv.first.as<std::string>() == key) return kv.second;
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

bool ConfigNode::has(const std::string& key) const {
  const YAML::Node v = value(key);
  return v.IsDefined();
}

ConfigNode ConfigNode::child(const std::string& key) {
  used_.insert(key);
  YAML::Node v = value(key);
  if (v && !v.IsNull() && !v.IsMap()) fail(key, "expected a mapping (a section of keys)");
  return ConfigNode(v ? v : YAML::Node(YAML::NodeType::Map), file_, key_path(key));
}

std::string ConfigNode::where(const std::string& key) const {
  int line = -1;
  if (node_ && node_.IsMap()) {
    for (const auto& kv : node_) {
      if (kv.first.as<std::string>() == key) {
        line = kv.first.Mark().line;
        break;
      }
    }
    if (line < 0) line = node_.Mark().line;
  }
  std::string s = file_;
  if (line >= 0) s += ":" + std::to_string(line + 1);
  return s;
}

void ConfigNode::fail(const std::string& key, const std::string& message) const {
  throw ConfigError(where(key) + ": key '" + key_path(key) + "': " + message);
}

void ConfigNode::get_choice(const std::string& key, std::string& out,
                            const std::vector<std::string>& choices) {
  std::string v = out;
  get(key, v);
  for (const auto& c : choices) {
    if (c == v) {
      out = v;
      return;
    }
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  fail(key, "'" + v + "' is not one of: " + list);
}

void ConfigNode::finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (used_.count(k) == 0) {
      throw ConfigError(file_ + ":" + std::to_string(kv.first.Mark().line + 1) + ": unknown key '" +
                        key_path(k) + "'");
    }
  }
}

ConfigNode parse_yaml(const std::string& text, const std::string& name) {
  try {
    YAML::Node root = YAML::Load(text);
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    return ConfigNode(root, name, "");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

ConfigNode load_yaml(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string() + ": cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_yaml(ss.str(), file.string());
}

}  // namespace evigrid::config
