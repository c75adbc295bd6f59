// The RTDE protocol without sockets: framing across reads, recipes and their replies, data
// packages byte for byte, inputs checked against their ranges and applied through their masks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "rtde_protocol.hpp"

using namespace emu::robot::rtde;

TEST(RtdeProtocol, PackagesAreCutFromAStreamHoweverItArrives) {
  std::vector<std::uint8_t> stream;
  for (int k = 0; k < 50; ++k) {
    const auto f = frame(kDataPackage, std::vector<std::uint8_t>(std::size_t(k % 7), std::uint8_t(k)));
    stream.insert(stream.end(), f.begin(), f.end());
  }
  std::mt19937 rnd(7);
  FrameReader r;
  Package p;
  bool broken = false;
  int got = 0;
  for (std::size_t at = 0; at < stream.size();) {
    const std::size_t n = std::min<std::size_t>(stream.size() - at, 1 + rnd() % 9);
    r.feed(stream.data() + at, n);
    at += n;
    while (r.next(p, broken)) {
      EXPECT_EQ(p.type, kDataPackage);
      EXPECT_EQ(p.payload, std::vector<std::uint8_t>(std::size_t(got % 7), std::uint8_t(got)));
      ++got;
    }
    ASSERT_FALSE(broken);
  }
  EXPECT_EQ(got, 50);
  const std::uint8_t bad[] = {0, 2, 'U'};  // a size below the header
  r.feed(bad, 3);
  EXPECT_FALSE(r.next(p, broken));
  EXPECT_TRUE(broken);
}

TEST(RtdeProtocol, RecipesNameTheirTypesAndWhatIsMissing) {
  const Recipe out = output_recipe("timestamp,actual_q,robot_mode,nope,actual_digital_output_bits");
  EXPECT_FALSE(out.valid());
  EXPECT_EQ(output_types(out), "DOUBLE,VECTOR6D,INT32,NOT_FOUND,UINT64");
  const Recipe in = input_recipe("standard_digital_output_mask,standard_digital_output,input_double_register_47");
  EXPECT_TRUE(in.valid());
  EXPECT_EQ(input_types(in, {false, true, false}), "UINT8,IN_USE,DOUBLE");
  EXPECT_FALSE(input_recipe("").valid());
  EXPECT_FALSE(input_recipe("input_double_register_48").valid());  // 0 to 47, as on the controller
}

TEST(RtdeProtocol, ADataPackageIsTheSnapshotBigEndian) {
  ArmSnapshot s;
  s.timestamp = 1.5;
  s.actual_q = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
  s.safety_mode = 3;
  ControllerOutputs o;
  o.digital_output_bits = 0x10001;
  Writer w;
  encode_outputs(output_recipe("timestamp,actual_q,safety_mode,actual_digital_output_bits"), s, o, w);
  ASSERT_EQ(w.bytes.size(), 8u + 48 + 4 + 8);
  Reader r{w.bytes.data(), w.bytes.size()};
  EXPECT_EQ(r.f64(), 1.5);
  for (double q : s.actual_q) EXPECT_EQ(r.f64(), q);
  EXPECT_EQ(r.u32(), 3u);
  EXPECT_EQ(r.un(8), 0x10001u);
  EXPECT_FALSE(r.short_read);
  EXPECT_EQ(w.bytes[0], 0x3f);  // 1.5 = 0x3FF8000000000000, most significant byte first
  EXPECT_EQ(w.bytes[1], 0xf8);
}

TEST(RtdeProtocol, InputsOutsideTheirRangeOrShortAreRefusedWhole) {
  const Recipe r = input_recipe("speed_slider_mask,speed_slider_fraction");
  auto decode = [&](std::uint32_t mask, double f, bool truncate, std::string& why) {
    Writer w;
    w.u32(mask);
    w.f64(f);
    if (truncate) w.bytes.pop_back();
    Reader in{w.bytes.data(), w.bytes.size()};
    return decode_inputs(r, in, why);
  };
  std::string why;
  EXPECT_EQ(decode(1, 0.25, false, why), (std::vector<double>{1, 0.25}));
  EXPECT_EQ(why, "");
  for (double bad : {1.5, -0.1, std::nan(""), HUGE_VAL}) {
    why.clear();
    decode(1, bad, false, why);
    EXPECT_NE(why.find("speed_slider_fraction"), std::string::npos) << bad;
  }
  why.clear();
  decode(7, 0.5, false, why);
  EXPECT_NE(why.find("speed_slider_mask = 7"), std::string::npos) << why;
  why.clear();
  decode(1, 0.5, true, why);
  EXPECT_NE(why.find("shorter"), std::string::npos);
}

TEST(RtdeProtocol, DigitalOutputsChangeOnlyWhereTheirMaskIsSet) {
  ControllerOutputs o;
  const Recipe std_do = input_recipe("standard_digital_output_mask,standard_digital_output");
  const Recipe tool_do = input_recipe("tool_digital_output_mask,tool_digital_output");
  apply_inputs(std_do, {0b0101, 0b1111}, o);  // only bits 0 and 2 are masked in
  EXPECT_EQ(o.digital_output_bits, 0b0101u);
  apply_inputs(std_do, {0b0001, 0}, o);
  EXPECT_EQ(o.digital_output_bits, 0b0100u);
  apply_inputs(tool_do, {0b10, 0b10}, o);  // the tool's outputs are bits 16 and 17
  EXPECT_EQ(o.digital_output_bits, 0b0100u | 1u << 17);
  const Recipe slider = input_recipe("speed_slider_mask,speed_slider_fraction");
  apply_inputs(slider, {0, 0.3}, o);  // mask off: the slider stays
  EXPECT_EQ(o.speed_slider_fraction, 1.0);
  apply_inputs(slider, {1, 0.3}, o);
  EXPECT_EQ(o.speed_slider_fraction, 0.3);
  apply_inputs(input_recipe("input_int_register_5,input_double_register_47"), {-12, 2.5}, o);
  EXPECT_EQ(o.int_register[5], -12);
  EXPECT_EQ(o.double_register[47], 2.5);
}
