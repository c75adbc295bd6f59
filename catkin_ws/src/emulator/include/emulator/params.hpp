// Declared device parameters: a device lists what it accepts; the scene loader validates against
// the list (unknown keys and wrong types are errors that name file, line, device and key).
#pragma once
#include <map>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "emulator/pose.hpp"

namespace emu {

enum class ParamType { Bool, Int, Double, String, Vec3, DoubleList, StringList, Yaml };
const char* param_type_name(ParamType t);

// Every number a scene or a request gives must lie in a declared range: a device that declares
// none gets this one (+-1e9), so that a 1e308 never reaches ODE or a device's arithmetic.
constexpr double kDefaultParamBound = 1e9;

struct ParamSpec {
  std::string name;
  ParamType type;
  std::string default_yaml;  // YAML text of the default; empty means the parameter is required
  std::string doc;           // one line
  // What a value may be: every number of an Int, Double, Vec3 or DoubleList lies in [min, max]
  // (and is > 0 when `positive`); a String or each of a StringList is one of `choices` (if any).
  double min = -kDefaultParamBound;
  double max = kDefaultParamBound;
  bool positive = false;
  std::vector<std::string> choices;
  // A String whose value names another device of the scene, of this type: that device is
  // configured first and can be found with DeviceContext::find_device ("" leaves it out).
  std::string device_type;
  bool required() const { return default_yaml.empty(); }

  // Declared at registration, e.g. {"speed", ParamType::Double, "0.2", "m/s"}.in(0, 5).
  ParamSpec& in(double lo, double hi) {
    min = lo;
    max = hi;
    return *this;
  }
  ParamSpec& at_least(double lo) {
    min = lo;
    return *this;
  }
  ParamSpec& above_zero(double hi = kDefaultParamBound) {
    positive = true;
    min = 0;
    max = hi;
    return *this;
  }
  ParamSpec& one_of(std::vector<std::string> allowed) {
    choices = std::move(allowed);
    return *this;
  }
  ParamSpec& names_device(std::string type) {
    device_type = std::move(type);
    return *this;
  }
  // "in [0, 5]", "> 0", "one of a, b": what --list-devices shows and errors quote. "" for none.
  std::string range_text() const;
  // Why `v` is out of the declared range, or "" when it is in.
  std::string check_number(double v) const;
  std::string check_choice(const std::string& s) const;
};

using ParamValue =
    std::variant<bool, long, double, std::string, Vec3, std::vector<double>, std::vector<std::string>, YAML::Node>;

// Where a piece of scene text came from, for error messages.
struct SourceLoc {
  std::string file;
  int line = 0;  // 1-based; 0 unknown
  std::string str() const { return line > 0 ? file + ":" + std::to_string(line) : file; }
};

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Params {
 public:
  // Validates `given` (a YAML map, may be null) against `specs`; throws ConfigError naming
  // `where`, `device` and the key on an unknown key, a wrong type or a missing required key.
  static Params validate(const std::vector<ParamSpec>& specs, const YAML::Node& given, const SourceLoc& where,
                         const std::string& device);

  bool has(const std::string& key) const { return values_.count(key) > 0; }
  bool get_bool(const std::string& k) const { return std::get<bool>(at(k)); }
  long get_int(const std::string& k) const { return std::get<long>(at(k)); }
  double get_double(const std::string& k) const { return std::get<double>(at(k)); }
  const std::string& get_string(const std::string& k) const { return std::get<std::string>(at(k)); }
  const Vec3& get_vec3(const std::string& k) const { return std::get<Vec3>(at(k)); }
  const std::vector<double>& get_list(const std::string& k) const { return std::get<std::vector<double>>(at(k)); }
  const std::vector<std::string>& get_strings(const std::string& k) const {
    return std::get<std::vector<std::string>>(at(k));
  }
  const YAML::Node& get_yaml(const std::string& k) const { return std::get<YAML::Node>(at(k)); }
  const ParamValue& at(const std::string& key) const;
  const std::map<std::string, ParamValue>& all() const { return values_; }
  // Where the value of `key` was written (the scene line), or the device's line for defaults.
  SourceLoc where(const std::string& key) const;
  // A runtime request's value for what `key` declares, checked against the same range as the
  // scene's: "" when it is in, else why ("must be in [0, 5], not 7"). A value refused in a
  // scene is refused the same way in a request.
  std::string check(const std::string& key, double value) const;
  std::string check(const std::string& key, const std::string& value) const;
  const ParamSpec& spec(const std::string& key) const;
  // "file:line: device 'name': why", pointing at `key`: what a device throws for a bad value.
  ConfigError error(const std::string& key, const std::string& why) const {
    return ConfigError(where(key).str() + ": device '" + device_ + "': " + why);
  }
  // The same for a value of `key` that a device refuses: "... parameter 'key': why", as the
  // validation's own errors read.
  ConfigError invalid(const std::string& key, const std::string& why) const {
    return error(key, "parameter '" + key + "': " + why);
  }

 private:
  std::map<std::string, ParamValue> values_;
  std::map<std::string, SourceLoc> where_;
  std::map<std::string, ParamSpec> specs_;
  SourceLoc device_where_;
  std::string device_;
};

}  // namespace emu
