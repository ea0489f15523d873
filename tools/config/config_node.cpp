// ConfigNode: typed, range-checked, unknown-key-refusing access to a YAML mapping.
#include "tools/config/config_node.hpp"

#include <cctype>
#include <fstream>
#include <map>
#include <sstream>

namespace evigrid::config {

ConfigNode::ConfigNode(YAML::Node node, std::string file, std::string path,
                       std::shared_ptr<const std::map<std::string, std::string>> overrides)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)), overrides_(std::move(overrides)) {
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
  return ConfigNode(v ? v : YAML::Node(YAML::NodeType::Map), file_, key_path(key), overrides_);
}

std::string ConfigNode::override_of(const std::string& key) const {
  if (!overrides_) return {};
  // The argument for this key or for a section above it (--set laser={lambda: 2} gave lambda).
  std::string path = key_path(key);
  while (true) {
    if (const auto it = overrides_->find(path); it != overrides_->end()) return it->second;
    const std::size_t dot = path.rfind('.');
    if (dot == std::string::npos) return {};
    path.resize(dot);
  }
}

std::string ConfigNode::where(const std::string& key) const {
  if (const std::string arg = override_of(key); !arg.empty()) return "--set " + arg;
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
      const std::string path = key_path(k);
      if (const std::string arg = override_of(k); !arg.empty()) {
        throw ConfigError("--set " + arg + ": unknown key '" + path + "'");
      }
      if (overrides_ && kv.first.Mark().is_null()) {  // no file line holds it: a section a --set made on its way
        for (const auto& [key, arg] : *overrides_) {
          if (key.starts_with(path + ".")) throw ConfigError("--set " + arg + ": unknown key '" + path + "'");
        }
      }
      throw ConfigError(file_ + ":" + std::to_string(kv.first.Mark().line + 1) + ": unknown key '" +
                        key_path(k) + "'");
    }
  }
}

Override parse_override(const std::string& arg) {
  const auto bad = [&arg](const std::string& why) {
    return ConfigError("--set " + arg + ": " + why + " (expected KEY=VALUE, e.g. --set laser.lambda=0.8)");
  };
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos) throw bad("no '='");
  Override o{arg.substr(0, eq), arg.substr(eq + 1), arg};
  if (o.key.empty()) throw bad("no key before '='");
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = o.key.find('.', begin);
    const std::string part = o.key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    if (part.empty()) throw bad("an empty part in the key '" + o.key + "'");
    for (const char c : part) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') {
        throw bad("'" + part + "' is not a key name (letters, digits and _)");
      }
    }
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  if (o.value.find_first_not_of(" \t") == std::string::npos) throw bad("no value after '='");
  return o;
}

namespace {

/// Writes each override into `root` (a mapping), creating the sections on its path.
void apply_overrides(YAML::Node& root, const std::vector<Override>& overrides) {
  for (const Override& o : overrides) {
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::ParserException& e) {
      throw ConfigError("--set " + o.arg + ": the value is not YAML: " + e.msg);
    }
    YAML::Node section = root;  // yaml-cpp: reset() rebinds a handle, = would overwrite the node
    std::string path;
    std::size_t begin = 0;
    for (std::size_t dot = o.key.find('.'); dot != std::string::npos; dot = o.key.find('.', begin)) {
      const std::string part = o.key.substr(begin, dot - begin);
      path += (path.empty() ? "" : ".") + part;
      YAML::Node next = section[part];
      if (!next || next.IsNull()) {
        section[part] = YAML::Node(YAML::NodeType::Map);
      } else if (!next.IsMap()) {
        throw ConfigError("--set " + o.arg + ": '" + path + "' is a value, not a section of keys");
      }
      YAML::Node child = section[part];
      section.reset(child);
      begin = dot + 1;
    }
    section[o.key.substr(begin)] = value;
  }
}

YAML::Node parse_root(const std::string& text, const std::string& name) {
  try {
    YAML::Node root = YAML::Load(text);
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    return root;
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string() + ": cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

ConfigNode parse_yaml(const std::string& text, const std::string& name) { return ConfigNode(parse_root(text, name), name, ""); }

ConfigNode parse_yaml(const std::string& text, const std::string& name, const std::vector<Override>& overrides) {
  YAML::Node root = parse_root(text, name);
  if (overrides.empty()) return ConfigNode(root, name, "");
  // Checked here as the file's top level is by ConfigNode: a list or a value cannot take keys.
  ConfigNode{root, name, ""};
  apply_overrides(root, overrides);
  auto by_key = std::make_shared<std::map<std::string, std::string>>();
  for (const Override& o : overrides) (*by_key)[o.key] = o.arg;  // the last of one key wins
  return ConfigNode(root, name, "", std::move(by_key));
}

ConfigNode load_yaml(const std::filesystem::path& file) { return parse_yaml(read_text(file), file.string()); }

ConfigNode load_yaml(const std::filesystem::path& file, const std::vector<Override>& overrides) {
  return parse_yaml(read_text(file), file.string(), overrides);
}

}  // namespace evigrid::config
