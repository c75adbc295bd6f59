// Which IO point sits at which Modbus address: the `points` parameter of a modbus_server,
// checked (every key known, every table fitting its point's type and direction, no address
// used twice in a table), and the conversion of a point's value to and from its table's words.
// No sockets and no libmodbus here: unit-tested alone.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "emulator/io_points.hpp"
#include "emulator/params.hpp"

namespace modbus_server {

// The four Modbus data tables: bits (coils read/write, discrete inputs read-only) and 16-bit
// words (holding registers read/write, input registers read-only).
enum class Table { Coil, DiscreteInput, HoldingRegister, InputRegister };
constexpr int kTables = 4;
const char* table_name(Table t);
inline bool is_bit(Table t) { return t == Table::Coil || t == Table::DiscreteInput; }
inline bool is_writable(Table t) { return t == Table::Coil || t == Table::HoldingRegister; }

struct MappedPoint {
  std::string device, point;
  Table table = Table::Coil;
  int address = 0;       // 0..65535, the protocol's address (not the 1-based "40001" notation)
  double scale = 0;      // a register holds round(value * scale) as a signed 16-bit word; 0: not given
  emu::SourceLoc where;  // the scene line of its entry
};

// The entries of `points` (a YAML list) of device `device`, or a ConfigError naming the entry's
// file and line, and the device.
std::vector<MappedPoint> parse_points(const YAML::Node& points, const emu::SourceLoc& where, const std::string& device);

// "" when `spec` may sit in `table`, else why not: bits hold bools, registers ints and floats;
// the read/write tables hold writable points, the read-only ones outputs.
std::string fits(const emu::IoPointSpec& spec, Table table);

// A point's value as its table holds it: a bit 0 or 1, a register round(value * scale) as a
// signed 16-bit word, saturated at its ends (`saturated` says it was). NaN (the device is
// down) reads 0.
std::uint16_t encode(const MappedPoint& m, emu::IoType type, double value, bool* saturated = nullptr);
// A word a client wrote, as the point's value: the signed word / scale (a bit: 0 or 1).
double decode(const MappedPoint& m, std::uint16_t word);

}  // namespace modbus_server
