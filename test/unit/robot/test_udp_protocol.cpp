// The UDP packets byte by byte, as README.md documents them.
#include <gtest/gtest.h>

#include <cstring>

#include "udp_protocol.hpp"

using namespace emu::robot::udp;

TEST(UdpProtocol, CommandLayoutIsTheDocumentedOne) {
  Command c;
  c.joints = 6;
  c.seq = 0x01020304;
  c.target[0] = 1.5;
  c.target[5] = -2.0;
  std::array<std::uint8_t, kCommandSize> b;
  encode(c, b);
  EXPECT_EQ(b.size(), 80u);
  const std::uint8_t magic[4] = {'E', 'R', 'M', 'C'};
  EXPECT_EQ(std::memcmp(b.data(), magic, 4), 0);
  EXPECT_EQ(b[4], 1);     // version, little-endian
  EXPECT_EQ(b[6], 6);     // joints
  EXPECT_EQ(b[8], 0x04);  // sequence, least significant byte first
  EXPECT_EQ(b[11], 0x01);
  double d;
  std::memcpy(&d, &b[16], 8);
  EXPECT_EQ(d, 1.5);
  std::memcpy(&d, &b[16 + 5 * 8], 8);
  EXPECT_EQ(d, -2.0);
  Command back;
  std::string why;
  ASSERT_TRUE(decode(b.data(), b.size(), back, why)) << why;
  EXPECT_EQ(back.seq, c.seq);
  EXPECT_EQ(back.target, c.target);
}

TEST(UdpProtocol, StateLayoutIsTheDocumentedOne) {
  State s;
  s.joints = 6;
  s.seq = 7;
  s.applied_seq = 5;
  s.mode = Mode::ProtectiveStop;
  s.sim_time = 12.5;
  s.position[2] = 0.25;
  s.velocity[3] = -0.5;
  s.dropped = 3;
  s.clamped_frames = 9;
  std::array<std::uint8_t, kStateSize> b;
  encode(s, b);
  EXPECT_EQ(b.size(), 168u);
  const std::uint8_t magic[4] = {'E', 'R', 'R', 'S'};
  EXPECT_EQ(std::memcmp(b.data(), magic, 4), 0);
  EXPECT_EQ(b[16], 2);
  double d;
  std::memcpy(&d, &b[24], 8);
  EXPECT_EQ(d, 12.5);
  std::memcpy(&d, &b[32 + 2 * 8], 8);
  EXPECT_EQ(d, 0.25);
  std::memcpy(&d, &b[96 + 3 * 8], 8);
  EXPECT_EQ(d, -0.5);
  EXPECT_EQ(b[160], 3);
  EXPECT_EQ(b[164], 9);
  State back;
  std::string why;
  ASSERT_TRUE(decode(b.data(), b.size(), back, why)) << why;
  EXPECT_EQ(back.mode, Mode::ProtectiveStop);
  EXPECT_EQ(back.applied_seq, 5u);
}

TEST(UdpProtocol, MalformedPacketsAreRefusedWithAReason) {
  Command c;
  c.joints = 6;
  std::array<std::uint8_t, kCommandSize> b;
  encode(c, b);
  Command out;
  std::string why;
  EXPECT_FALSE(decode(b.data(), 40, out, why));
  EXPECT_NE(why.find("short"), std::string::npos);
  std::vector<std::uint8_t> big(b.begin(), b.end());
  big.resize(200);
  EXPECT_FALSE(decode(big.data(), big.size(), out, why));
  EXPECT_NE(why.find("oversized"), std::string::npos);
  auto bad = b;
  bad[0] = 'X';
  EXPECT_FALSE(decode(bad.data(), bad.size(), out, why));
  EXPECT_EQ(why, "bad magic");
  bad = b;
  bad[4] = 9;
  EXPECT_FALSE(decode(bad.data(), bad.size(), out, why));
  EXPECT_NE(why.find("version"), std::string::npos);
  bad = b;
  bad[6] = 20;
  EXPECT_FALSE(decode(bad.data(), bad.size(), out, why));
}
