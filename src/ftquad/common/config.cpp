#include "ftquad/common/config.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <type_traits>

#include "ftquad/common/error.h"

namespace fs = std::filesystem;

namespace ftquad {
namespace {

// Keys whose values are file paths: made absolute relative to the file that sets them.
const char* const kPathKeys[] = {"robot.model"};

// A path inside the project (the folder above configs/) is stored as kRoot/<path in it>,
// so that a config kept in a checkpoint or run folder finds the project's files wherever
// it is checked out.
const std::string kRoot = "${FTQUAD_ROOT}";

std::string project_root() { return fs::path(Config::config_dir()).parent_path().lexically_normal().string(); }

std::string expand_root(const std::string& path) {
  return path.rfind(kRoot + "/", 0) == 0 ? project_root() + path.substr(kRoot.size()) : path;
}

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (part.empty()) throw InputError("malformed config key '" + key + "'");
    parts.push_back(part);
  }
  if (parts.empty()) throw InputError("empty config key");
  return parts;
}

// Follows a dotted key; returns an undefined node if any part is missing.
YAML::Node find(const YAML::Node& root, const std::string& key) {
  YAML::Node node = root;
  for (const auto& part : split_key(key)) {
    if (!node.IsMap() || !node[part]) return YAML::Node(YAML::NodeType::Undefined);
    node.reset(node[part]);  // reset, not '=': assignment would overwrite the node in the tree
  }
  return node;
}

std::string describe(const YAML::Node& node) {
  if (!node || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  return node.IsSequence() ? "a list" : "a mapping";
}

// Copies `overlay` onto `base`. With `strict`, a key `base` lacks is an error (the defaults are
// the schema); maps merge key by key, anything else (scalars, lists) replaces.
void merge(YAML::Node base, const YAML::Node& overlay, bool strict, const std::string& prefix,
           const std::string& source) {
  for (const auto& kv : overlay) {
    if (!kv.first.IsScalar())  // YAML allows a list or mapping as a key ("? ..."); no config key is one
      throw InputError("a config key " + (prefix.empty() ? "" : "under '" + prefix + "' ") + "in " + source + " is " +
                       describe(kv.first) + ", not a name");
    const std::string name = kv.first.Scalar();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    if (strict && !base[name]) throw InputError("unknown config key '" + key + "' in " + source);
    if (kv.second.IsMap() && base[name] && base[name].IsMap()) {
      merge(base[name], kv.second, strict, key, source);
    } else {
      if (strict && base[name].IsMap())
        throw InputError("config key '" + key + "' in " + source + " must be a mapping");
      base[name] = YAML::Clone(kv.second);
    }
  }
}

// Reads a file with its `include:` list (paths relative to it) resolved: included files
// first, in order, then the file's own keys on top.
YAML::Node load_with_includes(const std::string& path, int depth) {
  if (depth > 8) throw InputError("config includes nest too deeply at '" + path + "'");
  YAML::Node own = load_mapping(path);
  const fs::path dir = fs::absolute(path).parent_path();
  for (const char* key : kPathKeys) {
    YAML::Node value = find(own, key);
    if (!value || !value.IsScalar()) continue;
    const std::string path = expand_root(value.as<std::string>());
    value = fs::path(path).is_relative() ? (dir / path).lexically_normal().string() : path;
  }
  YAML::Node result(YAML::NodeType::Map);
  if (YAML::Node inc = own["include"]) {
    std::vector<std::string> files;
    if (inc.IsScalar()) files.push_back(inc.as<std::string>());
    else if (inc.IsSequence()) {
      for (const auto& f : inc) {
        if (!f.IsScalar()) throw InputError("'include' in '" + path + "' lists " + describe(f) + ", not a path");
        files.push_back(f.Scalar());
      }
    } else throw InputError("'include' in '" + path + "' must be a path or a list of paths");
    for (const auto& f : files) merge(result, load_with_includes((dir / f).string(), depth + 1), false, "", f);
    own.remove("include");
  }
  merge(result, own, false, "", path);
  return result;
}

}  // namespace

YAML::Node load_mapping(const std::string& path) {
  if (!fs::exists(path)) throw InputError("config file '" + path + "' does not exist");
  try {
    YAML::Node node = YAML::LoadFile(path);
    if (node.IsNull()) return YAML::Node(YAML::NodeType::Map);
    if (!node.IsMap()) throw InputError("config file '" + path + "' must hold a YAML mapping");
    return node;
  } catch (const YAML::Exception& e) {
    throw InputError("malformed YAML in '" + path + "': " + e.what());
  }
}

std::string Config::config_dir() {
  if (const char* env = std::getenv("FTQUAD_CONFIG_DIR")) return env;
  return FTQUAD_CONFIG_DIR;
}

Config::Config() : root_(load_with_includes(config_dir() + "/defaults.yaml", 0)) {}

Config Config::load(const std::string& path) {
  Config cfg;
  merge(cfg.root_, load_with_includes(path, 0), true, "", "'" + path + "'");
  return cfg;
}

Config Config::parse(const std::string& text, const std::string& origin) {
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError("malformed YAML in " + origin + ": " + e.what());
  }
  if (!node.IsMap()) throw InputError(origin + " must hold a YAML mapping");
  Config cfg;
  merge(cfg.root_, node, true, "", origin);
  for (const char* key : kPathKeys)
    if (YAML::Node value = find(cfg.root_, key); value && value.IsScalar())
      value = expand_root(value.as<std::string>());
  return cfg;
}

void Config::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--set expects key=value, got '" + assignment + "'");
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError("malformed value in --set '" + assignment + "': " + e.what());
  }
  set(assignment.substr(0, eq), value);
}

void Config::set(const std::string& key, const YAML::Node& value) {
  const auto parts = split_key(key);
  YAML::Node overlay = value;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    YAML::Node wrap(YAML::NodeType::Map);
    wrap[*it] = overlay;
    overlay.reset(wrap);
  }
  merge(root_, overlay, true, "", "--set");
}

YAML::Node Config::node(const std::string& key) const {
  YAML::Node n = find(root_, key);
  if (!n) throw InputError("missing config key '" + key + "'");
  return n;
}

namespace {

// A scalar of type T at `key`, or an InputError saying what was expected.
template <class T>
T scalar(const YAML::Node& n, const std::string& key, const char* expected) {
  try {
    if (n.IsScalar()) return n.as<T>();
  } catch (const YAML::Exception&) {
  }
  throw InputError("config key '" + key + "': expected " + expected + ", got " + describe(n));
}

}  // namespace

double Config::num(const std::string& key) const {
  const double v = scalar<double>(node(key), key, "a number");
  if (!std::isfinite(v))
    throw InputError("config key '" + key + "': expected a finite number, got " + describe(node(key)));
  return v;
}

int Config::integer(const std::string& key) const { return scalar<int>(node(key), key, "an integer"); }

bool Config::boolean(const std::string& key) const { return scalar<bool>(node(key), key, "true or false"); }

std::string Config::str(const std::string& key) const {
  const YAML::Node n = node(key);
  if (!n.IsScalar()) throw InputError("config key '" + key + "': expected a string, got " + describe(n));
  return n.Scalar();
}

std::vector<double> Config::nums(const std::string& key, size_t size) const {
  const YAML::Node n = node(key);
  if (!n.IsSequence()) throw InputError("config key '" + key + "': expected a list of numbers, got " + describe(n));
  if (size > 0 && n.size() != size)
    throw InputError("config key '" + key + "': expected " + std::to_string(size) + " numbers, got " +
                     std::to_string(n.size()));
  std::vector<double> out;
  for (const auto& v : n) {
    out.push_back(scalar<double>(v, key, "numbers"));
    if (!std::isfinite(out.back()))
      throw InputError("config key '" + key + "': expected finite numbers, got " + describe(v));
  }
  return out;
}

std::vector<std::string> Config::strs(const std::string& key, size_t size) const {
  const YAML::Node n = node(key);
  if (!n.IsSequence()) throw InputError("config key '" + key + "': expected a list of names, got " + describe(n));
  if (size > 0 && n.size() != size)
    throw InputError("config key '" + key + "': expected " + std::to_string(size) + " names, got " +
                     std::to_string(n.size()));
  std::vector<std::string> out;
  for (const auto& v : n) {
    if (!v.IsScalar()) throw InputError("config key '" + key + "': expected names, got " + describe(v));
    out.push_back(v.Scalar());
  }
  return out;
}

std::pair<double, double> Config::range(const std::string& key) const {
  const auto v = nums(key, 2);
  if (v[0] > v[1])
    throw InputError("config key '" + key + "': range [" + std::to_string(v[0]) + ", " + std::to_string(v[1]) +
                     "] has its low end above its high end");
  return {v[0], v[1]};
}

std::string Config::dump() const {
  const YAML::Node copy = YAML::Clone(root_);
  const std::string root = project_root() + "/";
  for (const char* key : kPathKeys)
    if (YAML::Node value = find(copy, key); value && value.IsScalar() && value.as<std::string>().rfind(root, 0) == 0)
      value = kRoot + "/" + value.as<std::string>().substr(root.size());
  YAML::Emitter out;
  out << copy;
  return std::string(out.c_str()) + "\n";
}

void Config::read(const std::string& section, std::initializer_list<ConfigField> fields) const {
  for (const ConfigField& f : fields) {
    const std::string key = section + "." + f.key;
    std::visit(
        [&](auto* field) {
          using T = std::remove_pointer_t<decltype(field)>;
          if constexpr (std::is_same_v<T, double>) *field = num(key);
          else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, int64_t>) *field = integer(key);
          else if constexpr (std::is_same_v<T, bool>) *field = boolean(key);
          else if constexpr (std::is_same_v<T, std::string>) *field = str(key);
          else if constexpr (std::is_same_v<T, std::vector<double>>) *field = nums(key);
          else if constexpr (std::is_same_v<T, std::vector<std::string>>) *field = strs(key);
          else *field = range(key);
        },
        f.field);
  }
}

}  // namespace ftquad
