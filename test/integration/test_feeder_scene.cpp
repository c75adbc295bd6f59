// The vibrating feeder from its scene (models/feeder/feeder.yaml), stepped headless: O-rings
// produced at the feed end hop to the far end and into the consumer box, none falls through the
// plate, an inserted barrier holds them back, and two runs with one seed end the same.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "plant.hpp"

using namespace emu;

namespace {

constexpr double kTop = 0.8;  // the plate's top in the scene

std::string scene_with(const std::string& from, const std::string& to) {
  std::ifstream f(EMULATOR_MODELS_DIR "/feeder/feeder.yaml");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  s = std::regex_replace(s, std::regex(R"(\.\./workpieces/types\.yaml)"), EMULATOR_MODELS_DIR "/workpieces/types.yaml");
  if (!from.empty()) s = std::regex_replace(s, std::regex(from), to);
  return s;
}

struct Feeder : emu::testing::Plant {
  explicit Feeder(const std::string& scene) : Plant(scene) {}
  // Where every O-ring is now (its skin: the body's pose while it moves).
  std::vector<Vec3> rings() {
    std::vector<Vec3> v;
    for (auto id : workpieces().ids()) v.push_back(world().world_pose(workpieces().get(id)->skin).p);
    return v;
  }
  // Runs, watching for rings under the plate's top surface within its footprint.
  int run_watching(double seconds) {
    int through = 0;
    const int frames = int(seconds * 100 + 0.5);
    for (int i = 0; i < frames; ++i) {
      emu->step();
      for (const Vec3& p : rings())
        if (p.x() > 0.01 && p.x() < 1.19 && std::abs(p.y()) < 0.1 && p.z() < kTop - 0.001 && p.z() > kTop - 0.05)
          ++through;
    }
    return through;
  }
  size_t consumed() {
    size_t n = 0;
    for (const auto& l : events())
      if (l.find(R"("event":"consumed")") != std::string::npos) ++n;
    return n;
  }
};

}  // namespace

TEST(FeederScene, RingsHopToTheFarEndAndIntoTheBoxWithoutFallingThrough) {
  Feeder f(scene_with("", ""));
  const int through = f.run_watching(40.0);
  EXPECT_EQ(through, 0);
  EXPECT_GT(f.consumed(), 10u) << f.events_text().substr(0, 2000);
  // every ring still alive is on the plate, between the side plates
  for (const Vec3& p : f.rings()) {
    EXPECT_GT(p.z(), kTop - 0.001) << p.transpose();
    EXPECT_LT(std::abs(p.y()), 0.16);
  }
}

TEST(FeederScene, AnInsertedBarrierHoldsThemBack) {
  Feeder f(scene_with(R"(params: \{size: \[0.004, 0.29, 0.05\]\}\n  - type: feeder_barrier)",
                      "params: {size: [0.004, 0.29, 0.05], inserted: true}\n  - type: feeder_barrier"));
  EXPECT_EQ(f.run_watching(30.0), 0);
  EXPECT_EQ(f.consumed(), 0u);
  const auto rings = f.rings();
  ASSERT_GT(rings.size(), 30u);
  for (const Vec3& p : rings) EXPECT_LT(p.x(), 0.45);  // all in the first pocket
}

TEST(FeederScene, TwoRunsWithOneSeedEndTheSame) {
  auto run = [] {
    Feeder f(scene_with("", ""));
    f.run(15.0);
    return std::make_pair(f.consumed(), f.rings());
  };
  const auto a = run(), b = run();
  EXPECT_EQ(a.first, b.first);
  ASSERT_EQ(a.second.size(), b.second.size());
  for (size_t i = 0; i < a.second.size(); ++i) EXPECT_EQ(a.second[i], b.second[i]) << i;
}
