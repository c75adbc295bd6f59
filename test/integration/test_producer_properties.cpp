// Issue 15, producers as a property: over seeded random configurations (workpiece type, outlet
// height, rate, max_alive, frame rate, and a picker that takes workpieces from the outlet at
// random moments), a workpiece_producer in rate mode
//  - never makes a workpiece inside another (at the frame it appears it reaches into nothing),
//  - loses none (every workpiece it made is there until the picker took it),
//  - keeps max_alive,
//  - and is not blocked for nothing: once the outlet is clear (no workpiece's bounding sphere
//    within reach of the new one's) and it is under max_alive, the next is made within one
//    period of its rate and a frame.
// A failure prints the seed and the case.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>
#include <sstream>

#include "plant.hpp"

using namespace emu;

namespace {

struct Case {
  unsigned seed;
  int frame_rate;
  std::string type;
  double z, rate, pick_chance;
  int max_alive;
  std::string str() const {
    std::ostringstream s;
    s << "seed " << seed << ": " << type << " at z " << z << ", rate " << rate << "/s, max_alive " << max_alive << ", "
      << frame_rate << " Hz, picked with chance " << pick_chance << " a frame";
    return s.str();
  }
};

Case random_case(unsigned seed) {
  std::mt19937 r(seed);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(r); };
  const std::vector<std::string> types{"plate", "bracket", "bent_tube", "o_ring"};
  const std::vector<int> rates{50, 100, 200, 250};
  Case c;
  c.seed = seed;
  c.type = types[r() % types.size()];
  c.frame_rate = rates[r() % rates.size()];
  c.z = uniform(0.12, 0.5);
  c.rate = std::exp(uniform(std::log(0.5), std::log(40.0)));
  c.pick_chance = r() % 4 == 0 ? 0.0 : uniform(0.005, 0.2);
  c.max_alive = r() % 3 == 0 ? 0 : 1 + int(r() % 8);
  return c;
}

std::string scene_of(const Case& c) {
  std::ostringstream s;
  s << "include: [" EMULATOR_MODELS_DIR "/workpieces/types.yaml]\n"
    << "scene: {frame_rate: " << c.frame_rate << ", seed: " << c.seed << "}\n"
    << "entities:\n  - {name: floor, shapes: [{box: [4, 4, 0.1], pose: {xyz: [0, 0, -0.05]}}]}\n"
    << "devices:\n  - {type: workpiece_producer, name: feed, pose: {xyz: [0, 0, " << c.z
    << "]}, params: {type: " << c.type << ", rate: " << c.rate << ", max_alive: " << c.max_alive << "}}\n";
  return s.str();
}

}  // namespace

TEST(ProducerProperty, NoneInsideAnotherNoneLostNoneHeldBackForNothing) {
  std::mt19937 seeds(15);
  for (int k = 0; k < 24; ++k) {
    const Case c = random_case(seeds());
    SCOPED_TRACE(c.str());
    emu::testing::Plant plant(scene_of(c));
    auto& wp = plant.workpieces();
    auto& world = plant.world();
    const Vec3 outlet(0, 0, c.z);
    const double mine = wp.type(c.type)->body_radius();
    std::mt19937 picker(c.seed);
    std::set<std::uint32_t> seen, picked;
    const double dt = 1.0 / c.frame_rate;
    const double allowed_wait = 1.0 / c.rate + 2 * dt;
    double free_since = -1;  // sim time the outlet has been clear and the cap not reached since
    for (int f = 0; f < int(3.0 * c.frame_rate); ++f) {
      const double t = f * dt;
      // the invariant's own view of the outlet, before the frame
      bool clear = true;
      for (auto id : wp.ids()) {
        const auto* w = wp.get(id);
        if ((world.world_pose(w->skin).p - outlet).norm() < mine + wp.type(w->type)->body_radius()) clear = false;
      }
      const bool under_cap = c.max_alive == 0 || int(wp.ids().size()) < c.max_alive;
      if (clear && under_cap) {
        if (free_since < 0) free_since = t;
      } else {
        free_since = -1;
      }
      plant.emu->step();
      size_t made = 0;
      for (auto id : wp.ids()) {
        if (seen.count(id)) continue;
        seen.insert(id);
        ++made;
        const auto overlap = world.deepest_overlap(wp.get(id)->skin);
        ASSERT_LE(overlap.depth, 1e-3) << "frame " << f << ": workpiece " << id << " was made " << overlap.depth
                                       << " m inside " << world.get(overlap.other)->name();
      }
      if (made) free_since = -1;
      ASSERT_LE(made, 1u) << "frame " << f << ": two made in one frame at one outlet";
      if (free_since >= 0) {
        ASSERT_LE(t + dt - free_since, allowed_wait + 1e-9)
            << "frame " << f << ": the outlet was clear since " << free_since << " s and nothing was made";
      }
      if (c.max_alive) {
        ASSERT_LE(int(wp.ids().size()), c.max_alive) << "frame " << f;
      }
      // nothing lost: every workpiece made is there, or the picker took it
      ASSERT_EQ(wp.ids().size() + picked.size(), seen.size()) << "frame " << f;
      // the picker takes the workpiece nearest the outlet, now and then (a robot clearing it)
      if (!wp.ids().empty() && std::uniform_real_distribution<double>(0, 1)(picker) < c.pick_chance) {
        std::uint32_t nearest = 0;
        double best = 1e9;
        for (auto id : wp.ids()) {
          const double d = (world.world_pose(wp.get(id)->skin).p - outlet).norm();
          if (d < best) best = d, nearest = id;
        }
        wp.destroy(nearest, "picked");
        picked.insert(nearest);
      }
    }
    EXPECT_GE(seen.size(), 1u);
    // the event log says each one
    size_t produced = 0;
    for (const auto& e : plant.event_names("feed")) produced += e == "produced";
    EXPECT_EQ(produced, seen.size());
  }
}
