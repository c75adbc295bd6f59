// The modbus_server's point map: every entry checked with its line, tables fitting their points,
// and values to and from the tables' words.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "point_map.hpp"

namespace {

using modbus_server::MappedPoint;
using modbus_server::Table;

std::string error_of(const std::string& yaml) {
  try {
    modbus_server::parse_points(YAML::Load(yaml), {"scene.yaml", 7}, "plc");
  } catch (const emu::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PointMap, ParsesEntriesWithTheirLines) {
  const auto map = modbus_server::parse_points(YAML::Load(R"(
- {device: stop_1, point: block, table: coil, address: 0}
- {device: pnf, point: speed, table: holding_register, address: 10, scale: 100}
)"),
                                               {"scene.yaml", 7}, "plc");
  ASSERT_EQ(map.size(), 2u);
  EXPECT_EQ(map[1].device, "pnf");
  EXPECT_EQ(map[1].table, Table::HoldingRegister);
  EXPECT_EQ(map[1].address, 10);
  EXPECT_EQ(map[1].scale, 100);
  EXPECT_EQ(map[0].scale, 0);  // not given: the device picks its type's default
  EXPECT_EQ(map[1].where.line, 3);
}

TEST(PointMap, EveryBadEntryIsAnErrorNamingItsEntryAndLine) {
  EXPECT_NE(error_of("{a: 1}").find("must be a list"), std::string::npos);
  EXPECT_NE(error_of("- {device: s, point: p, table: coil, address: 0, colour: red}").find("unknown key 'colour'"),
            std::string::npos);
  EXPECT_NE(error_of("- {point: p, table: coil, address: 0}").find("'device' is missing"), std::string::npos);
  EXPECT_NE(error_of("- {device: s, point: p, table: drum, address: 0}").find("table 'drum'"), std::string::npos);
  EXPECT_NE(error_of("- {device: s, point: p, table: coil, address: 65536}").find("address"), std::string::npos);
  EXPECT_NE(error_of("- {device: s, point: p, table: coil, address: 1.5}").find("whole"), std::string::npos);
  EXPECT_NE(error_of("- {device: s, point: p, table: coil, address: -1}").find("address"), std::string::npos);
  EXPECT_NE(error_of("- {device: s, point: p, table: coil, address: 0, scale: 10}").find("no scale"),
            std::string::npos);
  EXPECT_NE(error_of("- {device: s, point: p, table: input_register, address: 0, scale: .nan}").find("scale"),
            std::string::npos);
  const std::string twice = error_of(R"(
- {device: a, point: p, table: coil, address: 3}
- {device: b, point: q, table: coil, address: 3}
)");
  EXPECT_NE(twice.find("scene.yaml:3: device 'plc': points[1]: coil 3 is taken by points[0] (a/p)"), std::string::npos)
      << twice;
  // the same address in another table is another point
  EXPECT_EQ(error_of(R"(
- {device: a, point: p, table: coil, address: 3}
- {device: b, point: q, table: discrete_input, address: 3}
)"),
            "");
}

TEST(PointMap, TablesFitTypeAndDirection) {
  const emu::IoPointSpec cmd{"block", emu::IoType::Bool, emu::IoDirection::In, ""};
  const emu::IoPointSpec state{"beam_in", emu::IoType::Bool, emu::IoDirection::Out, ""};
  const emu::IoPointSpec speed{"speed", emu::IoType::Float, emu::IoDirection::In, ""};
  const emu::IoPointSpec route{"route", emu::IoType::Int, emu::IoDirection::InOut, ""};
  EXPECT_EQ(fits(cmd, Table::Coil), "");
  EXPECT_EQ(fits(state, Table::DiscreteInput), "");
  EXPECT_EQ(fits(speed, Table::HoldingRegister), "");
  EXPECT_EQ(fits(route, Table::HoldingRegister), "");
  EXPECT_NE(fits(cmd, Table::DiscreteInput).find("goes in a coil"), std::string::npos);
  EXPECT_NE(fits(state, Table::Coil).find("the PLC only reads it"), std::string::npos);
  EXPECT_NE(fits(speed, Table::Coil).find("holding_register or an input_register"), std::string::npos);
  EXPECT_NE(fits(speed, Table::InputRegister).find("the PLC writes it"), std::string::npos);
}

TEST(PointMap, RegistersHoldScaledSignedWordsAndSaturate) {
  MappedPoint m;
  m.table = Table::HoldingRegister;
  m.scale = 1000;
  EXPECT_EQ(encode(m, emu::IoType::Float, 0.5), 500);
  EXPECT_EQ(std::int16_t(encode(m, emu::IoType::Float, -1.25)), -1250);
  bool saturated = false;
  EXPECT_EQ(encode(m, emu::IoType::Float, 40.0, &saturated), 32767);
  EXPECT_TRUE(saturated);
  EXPECT_EQ(std::int16_t(encode(m, emu::IoType::Float, -40.0, &saturated)), -32768);
  EXPECT_TRUE(saturated);
  EXPECT_EQ(encode(m, emu::IoType::Float, std::nan("")), 0);  // a device that is down reads 0
  EXPECT_DOUBLE_EQ(decode(m, 500), 0.5);
  EXPECT_DOUBLE_EQ(decode(m, std::uint16_t(-1250)), -1.25);
  MappedPoint bit;
  bit.table = Table::Coil;
  EXPECT_EQ(encode(bit, emu::IoType::Bool, 1), 1);
  EXPECT_EQ(decode(bit, 0xFF00), 1);
}

TEST(PointMap, EveryWordInRangeRoundTrips) {
  // property: over seeded random scales, decode(encode(x)) is x to within half a step, and
  // encode(decode(w)) is w for every word
  for (unsigned seed = 0; seed < 50; ++seed) {
    std::mt19937 rng(seed);
    MappedPoint m;
    m.table = Table::InputRegister;
    m.scale = std::pow(10.0, std::uniform_real_distribution<double>(-2, 4)(rng));
    std::uniform_int_distribution<int> words(-32768, 32767);
    for (int k = 0; k < 200; ++k) {
      const auto w = std::uint16_t(std::int16_t(words(rng)));
      EXPECT_EQ(encode(m, emu::IoType::Float, decode(m, w)), w) << "seed " << seed;
      const double x = std::uniform_real_distribution<double>(-32768, 32767)(rng) / m.scale;
      EXPECT_LE(std::abs(decode(m, encode(m, emu::IoType::Float, x)) - x), 0.5 / m.scale + 1e-12) << "seed " << seed;
    }
  }
}
