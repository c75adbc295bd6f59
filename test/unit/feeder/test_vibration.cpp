// The feeder plate's motion: toggling between two poses, and its velocity.
#include <gtest/gtest.h>

#include <cmath>

#include "vibration.hpp"

using emu::Vec3;
using namespace emu::feeder;

TEST(Vibration, AtHalfTheFrameRateItTogglesBetweenTwoPosesEveryFrame) {
  Vibration v;
  v.direction = Vec3(std::cos(0.4), 0, std::sin(0.4));
  v.amplitude = 0.001;
  v.frequency = 50;  // 100 Hz frames
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 0.01;
    EXPECT_NEAR((v.offset(t) - (k % 2 ? Vec3(v.direction * 0.001) : Vec3(Vec3::Zero()))).norm(), 0, 1e-12) << k;
    // the constant velocity of the frame ahead takes it exactly to the other pose
    const Vec3 vel = v.velocity(t, t + 0.01);
    EXPECT_NEAR(vel.norm(), 0.1, 1e-9);
    EXPECT_NEAR((v.offset(t) + vel * 0.01 - v.offset(t + 0.01)).norm(), 0, 1e-12);
  }
}

TEST(Vibration, SlowerTrianglesAndSinesStayWithinTheAmplitude) {
  for (Pattern p : {Pattern::Triangle, Pattern::Sine}) {
    Vibration v;
    v.pattern = p;
    v.frequency = 10;
    v.amplitude = 0.002;
    double top = 0;
    for (int k = 0; k <= 1000; ++k) {
      const double s = v.phase_offset(k * 0.001);
      EXPECT_GE(s, 0.0);
      EXPECT_LE(s, 1.0);
      top = std::max(top, s);
    }
    EXPECT_NEAR(top, 1.0, 1e-9);
    EXPECT_NEAR(v.phase_offset(0.05), 1.0, 1e-9);   // half a period: the far pose
    EXPECT_NEAR(v.phase_offset(100.0), 0.0, 1e-9);  // whole periods: back at rest, no drift
  }
  Pattern p;
  EXPECT_TRUE(parse_pattern("sine", p));
  EXPECT_FALSE(parse_pattern("square", p));
}
