// Issue 15, item 1, as a property: over seeded random configurations of a closed loop (a queue
// of 1 to 20 trolleys held at a stop, trolley lengths, the stop's presence sensor placed and
// sized anywhere from before the beam to well past it, dog pitches with 0 among them, chain
// speeds and frame rates) each accepted release_one lets exactly one trolley past the beam;
// trolleys never overlap and keep their order. A failure prints the seed.
#include <gtest/gtest.h>

#include <random>

#include "line.hpp"

using namespace pnf;

namespace {

struct Case {
  unsigned seed;
  int trolleys;
  double length, pitch, speed, dt, sensor_from, sensor_length;
  std::string str() const {
    return "seed " + std::to_string(seed) + ": " + std::to_string(trolleys) + " trolleys of " + std::to_string(length) +
           " m, dog pitch " + std::to_string(pitch) + ", chain " + std::to_string(speed) + " m/s, frames of " +
           std::to_string(dt) + " s, sensor from beam + " + std::to_string(sensor_from) + " for " +
           std::to_string(sensor_length) + " m";
  }
};

Case random_case(unsigned seed) {
  std::mt19937 r(seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(r); };
  Case c;
  c.seed = seed;
  c.trolleys = 1 + int(r() % 20);
  c.length = uni(0.2, 1.2);
  c.pitch = (r() % 3 == 0) ? 0.0 : uni(c.length * 1.1, 3.0);  // dogs farther apart than a trolley
  c.speed = uni(0.05, 1.0);
  c.dt = std::vector<double>{0.002, 0.005, 0.01, 0.02, 1 / 60.0}[r() % 5];
  c.sensor_from = uni(-c.length, 0.5);
  c.sensor_length = uni(0.05, 1.5);
  return c;
}

// The front of a trolley as one number along the loop (the loop has one segment).
double front(const Line& l, int i) { return l.trolley(i).s; }

}  // namespace

TEST(PnfLineProperty, EachReleaseLetsExactlyOneTrolleyPastTheBeam) {
  std::mt19937 seeds(151);
  for (int n = 0; n < 60; ++n) {
    const Case c = random_case(seeds());
    SCOPED_TRACE(c.str());
    // time for a released trolley to clear the beam and the sensor, and for the next to wait for
    // a dog and come up to the beam
    const double clear_s =
        (2 * c.length + std::max(0.0, c.sensor_from + c.sensor_length) + 2 * c.pitch + 1.0) / c.speed + 1.0;
    // a loop on whose second leg neither the queue nor the released trolleys wrap round
    const double side = c.trolleys * (c.speed * clear_s + c.length) + 20;
    Network net;
    const int loop =
        net.add(Segment("loop", {Vec3(0, 0, 3), Vec3(side, 0, 3), Vec3(side, 10, 3), Vec3(0, 10, 3)}, true, 0.5));
    net.connect(loop, loop);
    Line line(std::move(net), c.length, c.pitch);
    line.set_speed(c.speed);
    const double beam = c.trolleys * c.length + 5;  // the queue behind it on the first leg
    // queued touching, the first at the beam
    for (int i = 0; i < c.trolleys; ++i) line.add_trolley("t" + std::to_string(i + 1), 0, beam - i * c.length);
    const int stop = line.add_stop("stop", 0, beam, nullptr);
    const int zone = line.add_zone("sensor", 0, beam + c.sensor_from, c.sensor_length, nullptr);
    line.link_zone(stop, zone);
    line.block(stop, true);
    for (int k = 0; k < 10; ++k) line.step(c.dt);
    ASSERT_EQ(line.stop(stop).held, 0) << "the first trolley is held at the beam";
    int crossed = 0;
    auto step = [&] {
      std::vector<double> before(c.trolleys);
      for (int i = 0; i < c.trolleys; ++i) before[i] = front(line, i);
      line.step(c.dt);
      for (int i = 0; i < c.trolleys; ++i) {
        // crossed the beam: its front went from at or before the beam to beyond it (once round
        // the loop is far more than the run lasts)
        if (before[i] <= beam + 1e-9 && front(line, i) > beam + 1e-9) ++crossed;
      }
      // never overlapping, order kept: each front at or behind the rear of the one ahead
      for (int i = 1; i < c.trolleys; ++i)
        ASSERT_LE(front(line, i), front(line, i - 1) - c.length + 1e-6)
            << "trolley " << i + 1 << " overlaps the one ahead";
    };
    for (int released = 1; released <= c.trolleys; ++released) {
      ASSERT_TRUE(line.release_one(stop).ok) << "release " << released;
      for (int k = 0; k < int(clear_s / c.dt); ++k) {
        step();
        if (HasFatalFailure()) return;
      }
      ASSERT_EQ(crossed, released) << "after release " << released;
      if (released < c.trolleys) {
        ASSERT_TRUE(line.stop(stop).inserted) << "the beam is back in after release " << released;
        ASSERT_EQ(line.stop(stop).held, released) << "the next trolley is held after release " << released;
      }
    }
  }
}
