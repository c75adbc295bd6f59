// The pacer's step requests from other threads (a ROS service thread in the node): each returns
// when its frames have run, none is lost, and a request outside step mode or pause is refused.
// Run under ThreadSanitizer by scripts/sanitize (the lost wakeup of issue 14 was a race there).
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include "emulator/emulator.hpp"
#include "emulator/pacer.hpp"

#include "scene_text.hpp"

using namespace emu;
using emu::testing::scene_of;
namespace fs = std::filesystem;

namespace {

struct StepWorld {
  DeviceRegistry reg;
  Emulator emu{scene_of("scene: {frame_rate: 1000}\nentities:\n  - {name: floor, shapes: [{box: [1, 1, 0.1]}]}\n"), reg,
               EmulatorOptions()};
  StepWorld() { emu.configure(); }
};

}  // namespace

TEST(Pacer, StepRequestsFromOtherThreadsEachRunTheirFrames) {
  StepWorld w;
  Pacer pacer(w.emu, PaceMode::Step);
  std::thread loop([&] { pacer.run(0); });
  std::atomic<int> failed{0};
  auto client = [&] {
    for (int i = 0; i < 300; ++i) {
      std::uint64_t frame = 0;
      double t = 0;
      // a lost wakeup would leave a call waiting out its whole timeout: 5 s is a failure here
      if (!pacer.step(1 + i % 3, 5.0, frame, t)) ++failed;
    }
  };
  std::thread a(client), b(client);
  a.join();
  b.join();
  pacer.stop();
  loop.join();
  EXPECT_EQ(failed.load(), 0);
  EXPECT_EQ(w.emu.frame(), 2u * (100 * (1 + 2 + 3)));  // every frame asked for, and no more
}

TEST(Pacer, StepIsRefusedWhileTheLoopRunsByItselfAndBounded) {
  StepWorld w;
  Pacer pacer(w.emu, PaceMode::Realtime);
  EXPECT_NE(pacer.refuse_step(1).find("only in step mode or while paused"), std::string::npos);
  std::uint64_t frame;
  double t;
  EXPECT_FALSE(pacer.step(1, 1.0, frame, t));
  pacer.pause();
  EXPECT_EQ(pacer.refuse_step(1), "");
  EXPECT_EQ(pacer.refuse_step(0), "frames must be at least 1");
  EXPECT_NE(pacer.refuse_step(4294967295u).find("more than one hour of sim time (3600000 frames"), std::string::npos);
  EXPECT_EQ(pacer.refuse_step(3600000), "");
}
