#pragma once
// The resolved configuration: configs/defaults.yaml (the schema: every key ftquad knows, with
// its default), then the user's file, then `--set a.b=c` overrides. A key that the defaults do
// not have is an error naming the file and key, so a typo never silently does nothing.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace ftquad {

// A spec's field and the key below the section that fills it (Config::read).
struct ConfigField {
  using Target = std::variant<double*, int*, int64_t*, bool*, std::string*, std::vector<double>*,
                              std::vector<std::string>*, std::pair<double, double>*>;
  template <class T>
  ConfigField(std::string key, T& field) : key(std::move(key)), field(&field) {}
  std::string key;
  Target field;
};

// A YAML file holding a mapping (an empty file is an empty one); a missing or malformed file,
// or one holding anything else, is an InputError naming it.
YAML::Node load_mapping(const std::string& path);

class Config {
 public:
  // Defaults only.
  Config();
  // Copies are deep: YAML nodes are shared handles, and a copy that changes must not change
  // its original (reset() rebinds a handle, where Node's operator= writes through it).
  Config(const Config& other) { root_.reset(YAML::Clone(other.root_)); }
  Config& operator=(const Config& other) {
    root_.reset(YAML::Clone(other.root_));
    return *this;
  }
  // Defaults overlaid with `path` (and the files it includes).
  static Config load(const std::string& path);
  // Defaults overlaid with YAML text (for example a config stored in a checkpoint); `origin`
  // names it in error messages.
  static Config parse(const std::string& text, const std::string& origin);
  // Directory holding defaults.yaml and the presets (FTQUAD_CONFIG_DIR overrides the built-in one).
  static std::string config_dir();

  // Applies "a.b=value"; value is parsed as YAML (numbers, booleans, lists such as [1, 2]).
  void set(const std::string& assignment);
  void set(const std::string& key, const YAML::Node& value);

  double num(const std::string& key) const;
  int integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  std::string str(const std::string& key) const;
  // A list of numbers; `size` > 0 requires exactly that many entries.
  std::vector<double> nums(const std::string& key, size_t size = 0) const;
  std::vector<std::string> strs(const std::string& key, size_t size = 0) const;
  // A [lo, hi] pair with lo <= hi.
  std::pair<double, double> range(const std::string& key) const;
  YAML::Node node(const std::string& key) const;
  // Fills each field from section.key, read as its type reads (num, integer, boolean, str,
  // nums, strs, range). A spec's defaults are defaults.yaml's alone: its fields hold none.
  void read(const std::string& section, std::initializer_list<ConfigField> fields) const;

  std::string dump() const;  // project paths as ${FTQUAD_ROOT}/..., which load and parse read back

 private:
  explicit Config(YAML::Node root) : root_(std::move(root)) {}
  YAML::Node root_;
};

}  // namespace ftquad
