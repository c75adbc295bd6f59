#include "point_map.hpp"

#include <cmath>
#include <map>
#include <set>

namespace modbus_server {
namespace {

emu::SourceLoc at(const YAML::Node& n, const emu::SourceLoc& fallback) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? emu::SourceLoc{fallback.file, m.line + 1} : fallback;
}

// What is wrong with an entry, and where; parse_points adds the device's name.
struct EntryError {
  emu::SourceLoc where;
  std::string why;
};

[[noreturn]] void fail(const emu::SourceLoc& where, const std::string& why) { throw EntryError{where, why}; }

std::string scalar(const YAML::Node& entry, const char* key, const emu::SourceLoc& where, const std::string& what) {
  const YAML::Node n = entry[key];
  if (!n) fail(where, what + ": '" + key + "' is missing");
  if (!n.IsScalar() || n.Scalar().empty()) fail(at(n, where), what + ": '" + key + "' must be a name");
  return n.Scalar();
}

double number(const YAML::Node& n, const emu::SourceLoc& where, const std::string& what, double lo, double hi) {
  double v = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v) || v < lo || v > hi) {
    char range[64];
    std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
    fail(at(n, where), what + ": must be a number in " + range + ", not '" + (n.IsScalar() ? n.Scalar() : "?") + "'");
  }
  return v;
}

}  // namespace

const char* table_name(Table t) {
  switch (t) {
    case Table::Coil:
      return "coil";
    case Table::DiscreteInput:
      return "discrete_input";
    case Table::HoldingRegister:
      return "holding_register";
    case Table::InputRegister:
      return "input_register";
  }
  return "?";
}

namespace {

std::vector<MappedPoint> read_points(const YAML::Node& points, const emu::SourceLoc& where) {
  if (!points.IsSequence()) fail(at(points, where), "points: must be a list of {device, point, table, address, scale}");
  const std::set<std::string> keys = {"device", "point", "table", "address", "scale"};
  std::vector<MappedPoint> out;
  std::map<std::pair<int, int>, std::size_t> used;  // (table, address) -> entry
  for (std::size_t i = 0; i < points.size(); ++i) {
    const YAML::Node e = points[i];
    const emu::SourceLoc loc = at(e, where);
    const std::string what = "points[" + std::to_string(i) + "]";
    if (!e.IsMap()) fail(loc, what + ": must be a map {device, point, table, address, scale}");
    for (const auto& kv : e)
      if (!keys.count(kv.first.Scalar()))
        fail(at(kv.first, loc),
             what + ": unknown key '" + kv.first.Scalar() + "' (allowed: device, point, table, address, scale)");
    MappedPoint m;
    m.where = loc;
    m.device = scalar(e, "device", loc, what);
    m.point = scalar(e, "point", loc, what);
    const std::string table = scalar(e, "table", loc, what);
    bool known = false;
    for (Table t : {Table::Coil, Table::DiscreteInput, Table::HoldingRegister, Table::InputRegister})
      if (table == table_name(t)) m.table = t, known = true;
    if (!known)
      fail(at(e["table"], loc),
           what + ": table '" + table + "' is none of coil, discrete_input, holding_register, input_register");
    if (!e["address"]) fail(loc, what + ": 'address' is missing");
    const double address = number(e["address"], loc, what + ": address", 0, 65535);
    if (address != std::floor(address)) fail(at(e["address"], loc), what + ": address: must be whole");
    m.address = int(address);
    if (e["scale"]) {
      if (is_bit(m.table)) fail(at(e["scale"], loc), what + ": scale: a " + table + " holds a bit, it has no scale");
      m.scale = number(e["scale"], loc, what + ": scale", 1e-9, 1e9);
    }
    const auto key = std::make_pair(int(m.table), m.address);
    if (auto f = used.find(key); f != used.end())
      fail(loc, what + ": " + table + " " + std::to_string(m.address) + " is taken by points[" +
                    std::to_string(f->second) + "] (" + out[f->second].device + "/" + out[f->second].point + ")");
    used[key] = i;
    out.push_back(m);
  }
  return out;
}

}  // namespace

std::vector<MappedPoint> parse_points(const YAML::Node& points, const emu::SourceLoc& where,
                                      const std::string& device) {
  try {
    return read_points(points, where);
  } catch (const EntryError& e) {
    throw emu::ConfigError(e.where.str() + ": device '" + device + "': " + e.why);
  }
}

std::string fits(const emu::IoPointSpec& spec, Table table) {
  const bool bit = spec.type == emu::IoType::Bool;
  if (bit != is_bit(table))
    return std::string("a ") + emu::io_type_name(spec.type) + " point goes in " +
           (bit ? "a coil or a discrete_input" : "a holding_register or an input_register") + ", not a " +
           table_name(table);
  if (spec.writable() != is_writable(table))
    return std::string("an '") + emu::io_direction_name(spec.direction) + "' point goes in " +
           (spec.writable() ? (bit ? "a coil" : "a holding_register")
                            : (bit ? "a discrete_input" : "an input_register")) +
           ", not a " + table_name(table) + (spec.writable() ? " (the PLC writes it)" : " (the PLC only reads it)");
  return "";
}

std::uint16_t encode(const MappedPoint& m, emu::IoType type, double value, bool* saturated) {
  if (saturated) *saturated = false;
  if (!std::isfinite(value)) return 0;
  if (type == emu::IoType::Bool || is_bit(m.table)) return value != 0 ? 1 : 0;
  double w = std::round(value * m.scale);
  if (w < -32768 || w > 32767) {
    if (saturated) *saturated = true;
    w = w < 0 ? -32768 : 32767;
  }
  return static_cast<std::uint16_t>(static_cast<std::int16_t>(w));
}

double decode(const MappedPoint& m, std::uint16_t word) {
  if (is_bit(m.table)) return word != 0 ? 1 : 0;
  return static_cast<std::int16_t>(word) / m.scale;
}

}  // namespace modbus_server
