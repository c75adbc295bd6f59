#include "number_text.hpp"
#include "emulator/params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <mutex>
#include <unordered_map>

#include "emulator/scene.hpp"

namespace emu {

const char* param_type_name(ParamType t) {
  switch (t) {
    case ParamType::Bool:
      return "bool";
    case ParamType::Int:
      return "int";
    case ParamType::Double:
      return "double";
    case ParamType::String:
      return "string";
    case ParamType::Vec3:
      return "vec3";
    case ParamType::DoubleList:
      return "list of double";
    case ParamType::StringList:
      return "list of string";
    case ParamType::Yaml:
      return "yaml";
  }
  return "?";
}

namespace {

bool is_numeric(ParamType t) {
  return t == ParamType::Int || t == ParamType::Double || t == ParamType::Vec3 || t == ParamType::DoubleList;
}

}  // namespace

std::string ParamSpec::range_text() const {
  if (!choices.empty()) {
    std::string s = "one of ";
    for (size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + (choices[i].empty() ? "''" : choices[i]);
    return s;
  }
  if (!device_type.empty()) return "names a " + device_type;
  if (!is_numeric(type)) return "";
  const bool lo = min > -kDefaultParamBound, hi = max < kDefaultParamBound;
  if (positive) return hi ? "in (0, " + num(max) + "]" : "> 0";
  if (lo && hi) return "in [" + num(min) + ", " + num(max) + "]";
  if (lo) return ">= " + num(min);
  if (hi) return "<= " + num(max);
  return "";
}

std::string ParamSpec::check_number(double v) const {
  if (!std::isfinite(v)) return "must be finite, not " + num(v);
  if (positive && !(v > 0))
    return "must be positive" + std::string(max < kDefaultParamBound ? " and at most " + num(max) : "") + ", not " +
           num(v);
  if (v < min || v > max) {
    const std::string r = range_text();
    return (r.empty() ? "must be in [" + num(min) + ", " + num(max) + "]" : "must be " + r) + ", not " + num(v);
  }
  return "";
}

std::string ParamSpec::check_choice(const std::string& s) const {
  if (choices.empty() || std::find(choices.begin(), choices.end(), s) != choices.end()) return "";
  return "must be " + range_text() + ", not '" + s + "'";
}

namespace {

double to_double(const YAML::Node& n, bool& ok) {
  ok = false;
  if (!n.IsScalar()) return 0;
  double v;
  if (!YAML::convert<double>::decode(n, v)) return 0;
  ok = std::isfinite(v);
  return v;
}

ParamValue convert_type(const ParamSpec& s, const YAML::Node& n, std::string& why) {
  bool ok = false;
  switch (s.type) {
    case ParamType::Bool: {
      bool b;
      if (n.IsScalar() && YAML::convert<bool>::decode(n, b)) return b;
      break;
    }
    case ParamType::Int: {
      long v;
      if (n.IsScalar() && YAML::convert<long>::decode(n, v)) return v;
      break;
    }
    case ParamType::Double: {
      double v = to_double(n, ok);
      if (ok) return v;
      if (n.IsScalar() && YAML::convert<double>::decode(n, v)) why = "must be finite";
      break;
    }
    case ParamType::String:
      if (n.IsScalar()) return n.Scalar();
      break;
    case ParamType::Vec3:
      if (n.IsSequence() && n.size() == 3) {
        Vec3 v;
        for (int i = 0; i < 3; ++i) {
          v[i] = to_double(n[i], ok);
          if (!ok) break;
        }
        if (ok) return v;
      }
      break;
    case ParamType::DoubleList:
      if (n.IsSequence()) {
        std::vector<double> v;
        ok = true;
        for (const auto& e : n) {
          v.push_back(to_double(e, ok));
          if (!ok) break;
        }
        if (ok) return v;
      }
      break;
    case ParamType::StringList:
      if (n.IsSequence()) {
        std::vector<std::string> v;
        ok = true;
        for (const auto& e : n) {
          if (!e.IsScalar()) {
            ok = false;
            break;
          }
          v.push_back(e.Scalar());
        }
        if (ok) return v;
      }
      break;
    case ParamType::Yaml:
      return n;  // not cloned: a clone loses the line marks that devices' errors point at
  }
  if (why.empty()) why = std::string("expected ") + param_type_name(s.type);
  throw ConfigError(why);
}

// The declared range, checked on every number (and choice) of the converted value.
ParamValue convert(const ParamSpec& s, const YAML::Node& n) {
  std::string why;
  ParamValue v = convert_type(s, n, why);
  auto number = [&](double x, const char* what) {
    const std::string bad = s.check_number(x);
    if (!bad.empty()) throw ConfigError(std::string(what) + bad);
  };
  auto choice = [&](const std::string& x) {
    const std::string bad = s.check_choice(x);
    if (!bad.empty()) throw ConfigError(bad);
  };
  if (auto* i = std::get_if<long>(&v))
    number(double(*i), "");
  else if (auto* d = std::get_if<double>(&v))
    number(*d, "");
  else if (auto* x = std::get_if<Vec3>(&v))
    for (int k = 0; k < 3; ++k) number((*x)[k], "each value ");
  else if (auto* l = std::get_if<std::vector<double>>(&v))
    for (double e : *l) number(e, "each value ");
  else if (auto* str = std::get_if<std::string>(&v))
    choice(*str);
  else if (auto* sl = std::get_if<std::vector<std::string>>(&v))
    for (const auto& e : *sl) choice(e);
  return v;
}

// A default's YAML parsed once per text, not once per device: 10,000 AGVs of twenty-odd
// defaults each parsed them 200,000 times (6 % of a 5 s fleet run, all of it in configure, and
// again for every device added while running). Converted values do not share the nodes.
YAML::Node parsed_default(const std::string& text) {
  static std::mutex m;
  static std::unordered_map<std::string, YAML::Node> parsed;
  std::lock_guard<std::mutex> lk(m);
  auto it = parsed.find(text);
  if (it == parsed.end()) it = parsed.emplace(text, YAML::Load(text)).first;
  return it->second;
}
}  // namespace

Params Params::validate(const std::vector<ParamSpec>& specs, const YAML::Node& given, const SourceLoc& where,
                        const std::string& device) {
  Params p;
  p.device_where_ = where;
  p.device_ = device;
  auto fail = [&](const SourceLoc& at, const std::string& key, const std::string& msg) {
    throw ConfigError(at.str() + ": device '" + device + "': parameter '" + key + "': " + msg);
  };
  std::set<std::string> known;
  for (const auto& s : specs) known.insert(s.name);
  if (given && !given.IsNull() && !given.IsMap())
    throw ConfigError(where.str() + ": device '" + device + "': params must be a map of key: value");
  if (given && given.IsMap()) {
    for (const auto& kv : given) {
      const std::string key = kv.first.Scalar();
      SourceLoc at = loc_of(kv.first, where.file);
      if (!known.count(key)) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        fail(at, key, "unknown parameter (this type takes: " + (list.empty() ? "none" : list) + ")");
      }
    }
  }
  for (const auto& s : specs) {
    // const lookups: yaml-cpp's mutable operator[] would add the key, and a missing key's node
    // is a zombie that cannot be assigned to.
    const YAML::Node found = (given && given.IsMap()) ? given[s.name] : YAML::Node(YAML::NodeType::Undefined);
    YAML::Node v;
    SourceLoc at = where;
    if (found && found.IsNull()) {
      // `key:` with nothing after it is a value left out by mistake, not a wish for the default
      const SourceLoc null_at = loc_of(found, where.file);
      fail(null_at.line ? null_at : where, s.name,
           "no value given (null): write one, or leave the key out for the default" +
               (s.required() ? std::string() : " (" + s.default_yaml + ")"));
    } else if (found) {
      v = found;
      at = loc_of(v, where.file);
    } else if (s.required()) {
      fail(where, s.name, "required, no default (" + s.doc + ")");
    } else {
      // a Yaml value is a node a device may hold and change: its own copy
      v = s.type == ParamType::Yaml ? YAML::Clone(parsed_default(s.default_yaml)) : parsed_default(s.default_yaml);
    }
    try {
      p.values_[s.name] = convert(s, v);
    } catch (const ConfigError& e) {
      fail(at, s.name, e.what());
    }
    p.where_[s.name] = at;
    p.specs_[s.name] = s;
  }
  return p;
}

const ParamSpec& Params::spec(const std::string& key) const {
  auto it = specs_.find(key);
  if (it == specs_.end()) throw ConfigError("device '" + device_ + "': no parameter '" + key + "' was declared");
  return it->second;
}

std::string Params::check(const std::string& key, double value) const {
  const std::string why = spec(key).check_number(value);
  return why.empty() ? why : key + ": " + why;
}

std::string Params::check(const std::string& key, const std::string& value) const {
  const std::string why = spec(key).check_choice(value);
  return why.empty() ? why : key + ": " + why;
}

const ParamValue& Params::at(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw ConfigError("device '" + device_ + "': no parameter '" + key + "' was declared");
  return it->second;
}

SourceLoc Params::where(const std::string& key) const {
  auto it = where_.find(key);
  return it == where_.end() ? device_where_ : it->second;
}

}  // namespace emu
