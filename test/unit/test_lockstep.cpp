// Lockstep: free mode never runs a frame past a client's next cycle; silent clients are dropped;
// the pacer waits for the clients it was told to wait for. A real client thread acks here the way
// a rospy controller does on /lockstep (without ROS: the bridge only forwards the acks).
#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <filesystem>
#include <fstream>
#include <thread>

#include "emulator/emulator.hpp"
#include "emulator/pacer.hpp"

#include "scene_text.hpp"

using namespace emu;
using emu::testing::scene_of;
namespace fs = std::filesystem;

TEST(Lockstep, TheHorizonIsTheEarliestNextCycle) {
  Lockstep ls(5.0);
  EXPECT_TRUE(std::isinf(ls.horizon(0)));
  EXPECT_TRUE(ls.ack("arms", 1.0, 0.008, false, 0));
  EXPECT_TRUE(ls.ack("agv_1", 0.95, 0.05, false, 0));
  EXPECT_DOUBLE_EQ(ls.horizon(0), 1.0);  // agv_1's next cycle (1.00) before the arms' (1.008)
  EXPECT_TRUE(ls.ack("agv_1", 1.0, 0.05, false, 0));
  EXPECT_DOUBLE_EQ(ls.horizon(0), 1.008);
  std::vector<Lockstep::Change> changes;
  ls.horizon(0, &changes);
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0].client, "arms");
  EXPECT_EQ(changes[0].what, "joined");
  EXPECT_TRUE(ls.ack("arms", 0, 0, true, 0));  // leaving
  EXPECT_DOUBLE_EQ(ls.horizon(0), 1.05);
  EXPECT_EQ(ls.clients(), 1u);
}

TEST(Lockstep, BadAcksAreRefusedAndSilentClientsDropped) {
  Lockstep ls(2.0);
  EXPECT_FALSE(ls.ack("x", 1.0, 0, false, 0));
  EXPECT_FALSE(ls.ack("x", 1.0, -1, false, 0));
  EXPECT_FALSE(ls.ack("x", std::nan(""), 0.01, false, 0));
  EXPECT_EQ(ls.clients(), 0u);
  ls.ack("hung", 3.0, 0.01, false, 10.0);
  EXPECT_DOUBLE_EQ(ls.horizon(11.9), 3.01);
  std::vector<Lockstep::Change> changes;
  EXPECT_TRUE(std::isinf(ls.horizon(12.1, &changes)));  // silent for more than 2 s of wall time
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[1].what, "dropped");
  ls.ack("hung", 3.5, 0.01, false, 13.0);  // back: a client again
  EXPECT_DOUBLE_EQ(ls.horizon(13.0), 3.51);
}

namespace {
Scene empty_scene() { return emu::testing::scene_of("scene: {frame_rate: 100}\n"); }

double wall_now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// An empty 100 Hz world in free mode, waiting for one lockstep client.
struct FreeWorld {
  DeviceRegistry reg;
  Emulator emu{empty_scene(), reg, EmulatorOptions()};
  Lockstep ls{5.0};
  Pacer pacer{emu, PaceMode::Free};
  FreeWorld() {
    emu.configure();
    pacer.set_lockstep(&ls, 1);
  }
};
}  // namespace

TEST(Lockstep, FreeModeWaitsForItsClientsEveryCycle) {
  // a client cycling every 35 ms of sim time that takes 2 ms of wall time per cycle: in free mode
  // the world would otherwise run ~100 frames ahead during each of its cycles
  FreeWorld w;
  auto& [reg, emu, ls, pacer] = w;
  std::atomic<int> cycles{0}, late{0};
  const double period = 0.035;  // not a whole number of 10 ms frames
  std::thread client([&] {
    double next = 0.0;
    while (cycles < 20) {
      // wait for the clock to reach the cycle's time, like rospy.Rate on /clock
      double now;
      while ((now = emu.sim_time()) + 1e-6 < next) std::this_thread::yield();
      if (now > next + 0.01 + 1e-9) ++late;  // the world ran more than a frame past the cycle
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      ls.ack("client", now, period, false, wall_now());
      next = now + period;
      ++cycles;
    }
    ls.ack("client", 0, 0, true, 0);
  });
  std::thread stopper([&] {
    while (cycles < 20) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    pacer.stop();
  });
  pacer.run(0);
  client.join();
  stopper.join();
  EXPECT_EQ(late.load(), 0);
  EXPECT_GE(emu.sim_time(), 20 * period);
}

TEST(Lockstep, ACycleAFloatHairAfterAFrameStopsTheWorldThere) {
  // 26.62 + 0.04 is 26.660000000000004: the world must stop at the frame starting at 26.66 (the
  // client takes itself as due there), not run one more because 26.66 < 26.660000000000004
  FreeWorld w;
  auto& [reg, emu, ls, pacer] = w;
  ls.ack("agv", 0.02, 0.04 + 4e-15, false, wall_now());
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    pacer.stop();
  });
  pacer.run(0);
  stopper.join();
  EXPECT_NEAR(emu.sim_time(), 0.06, 1e-12);
}

namespace {
// A client cycling every `period` of sim time that computes `work` of wall time per cycle, and
// acks through `ack` (straight to the lockstep, or through a mailbox the sim thread empties).
void cycle_client(Emulator& emu, const std::function<void(double, double)>& ack, double first, double period,
                  std::chrono::milliseconds work, int cycles, std::atomic<int>& late) {
  double next = first;
  for (int c = 0; c < cycles; ++c) {
    double now;
    while ((now = emu.sim_time()) + 1e-6 < next) std::this_thread::yield();
    if (now > next + 0.01 + 1e-9) ++late;
    std::this_thread::sleep_for(work);
    ack(now, period);
    next = now + period;
  }
}
}  // namespace

TEST(Lockstep, TheWaitsAreChargedToTheClientThatHeldTheFrameBack) {
  // a slow client (3 ms of wall time a cycle) and one that acks once for a long time ahead: every
  // wait is the slow one's, and together the waits are most of the run
  FreeWorld w;
  auto& [reg, emu, ls, pacer] = w;
  ls.ack("slow", 0.0, 0.02, false, wall_now());  // before the other: the world waits from the start
  ls.ack("ahead", 0.0, 100.0, false, wall_now());
  std::atomic<int> late{0};
  const auto t0 = std::chrono::steady_clock::now();
  std::thread client([&] {
    cycle_client(
        emu, [&](double now, double p) { ls.ack("slow", now, p, false, wall_now()); }, 0.02, 0.02,
        std::chrono::milliseconds(3), 30, late);
    pacer.stop();
  });
  pacer.run(0);
  client.join();
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto waited = ls.waited();
  ASSERT_EQ(waited.count("slow"), 1u);
  EXPECT_EQ(waited.count("ahead"), 0u);      // never the earliest next cycle
  EXPECT_GE(waited.at("slow").frames, 29u);  // every cycle but the first held a frame back
  EXPECT_GE(waited.at("slow").seconds, 29 * 0.003 * 0.9);
  EXPECT_LE(waited.at("slow").seconds, run_s);
  EXPECT_EQ(late.load(), 0);
}

TEST(Lockstep, AcksTakenOnTheSimThreadHoldTheWorldTheSameWay) {
  // the ROS node hands the acks to the sim thread through a callback queue it serves while it
  // waits; here a mailbox stands for that queue
  FreeWorld w;
  auto& [reg, emu, ls, pacer] = w;
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::pair<double, double>> mailbox;
  std::atomic<int> taken_on_other_threads{0};
  const auto sim_thread = std::this_thread::get_id();
  pacer.set_lockstep(&ls, 1, [&](double max_wait_s) {
    if (std::this_thread::get_id() != sim_thread) ++taken_on_other_threads;
    std::unique_lock<std::mutex> lk(m);
    cv.wait_for(lk, std::chrono::duration<double>(max_wait_s), [&] { return !mailbox.empty(); });
    for (auto [done, period] : mailbox) ls.ack("client", done, period, false, wall_now());
    mailbox.clear();
  });
  std::atomic<int> late{0};
  std::atomic<double> last_horizon{0};
  std::thread client([&] {
    cycle_client(
        emu,
        [&](double now, double p) {
          last_horizon = now + p;
          {
            std::lock_guard<std::mutex> lk(m);
            mailbox.emplace_back(now, p);
          }
          cv.notify_all();
        },
        0.0, 0.035, std::chrono::milliseconds(2), 20, late);
    pacer.stop();
  });
  pacer.run(0);
  client.join();
  EXPECT_EQ(late.load(), 0);
  EXPECT_EQ(taken_on_other_threads.load(), 0);
  EXPECT_GE(emu.sim_time(), 19 * 0.035);
  // never a frame that starts at or after the last ack's next cycle
  EXPECT_LE(emu.sim_time(), last_horizon + 0.01 + 1e-9);
}
