// The robot plugin from a scene, stepped headless, driven over real UDP sockets on loopback:
// commands move the links by forward kinematics, bad packets are counted and dropped while
// another robot runs on, the watchdog stops an arm whose commands cease, collisions are events.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <algorithm>
#include <cstdio>
#include <random>

#include "plant.hpp"
#include "udp_protocol.hpp"

using namespace emu;
namespace udp = emu::robot::udp;

namespace {

const std::vector<double> kHome = {0, -1.5708, 1.5708, -1.5708, -1.5708, 0};

// below the demonstrator's fixed robot ports (50101 on), whose scenarios may run meanwhile
int base_port() { return 42000 + int(::getpid() % 3500) * 2; }

// Two robots on loopback ports; `more_entities`: list items added to the scene's entities.
std::string robot_entry(const std::string& name, const std::string& xyz, int port) {
  return "  - type: robot\n    name: " + name + "\n    pose: {xyz: " + xyz + ", rpy: [0, 0, 3.14159265]}\n" +
         "    params: {urdf: " EMULATOR_MODELS_DIR "/robots/arm5_finger_gripper.urdf, " +
         "initial: [0, -1.5708, 1.5708, -1.5708, -1.5708, 0], udp_port: " + std::to_string(port) + "}\n";
}

std::string scene(int port_a, int port_b, const std::string& more_entities = "") {
  return "scene: {frame_rate: 125, substeps: 4}\nentities:\n"
         "  - {name: floor, shapes: [{box: [6, 6, 0.1], pose: {xyz: [0, 0, -0.05]}}]}\n" +
         more_entities + "devices:\n" + robot_entry("robot_a", "[0, 0, 0.5]", port_a) +
         robot_entry("robot_b", "[0, 2, 0.5]", port_b);
}

// A motion controller's end of the link: a real UDP socket on loopback.
struct Client {
  explicit Client(int robot_port) {
    fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    to.sin_family = AF_INET;
    to.sin_port = htons(std::uint16_t(robot_port));
    ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  }
  ~Client() { ::close(fd); }
  void send_raw(const void* data, size_t n) { ::sendto(fd, data, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof to); }
  void send(std::uint32_t seq, const std::vector<double>& q, std::uint16_t joints = 6) {
    udp::Command c;
    c.joints = joints;
    c.seq = seq;
    for (size_t i = 0; i < q.size(); ++i) c.target[i] = q[i];
    std::array<std::uint8_t, udp::kCommandSize> b;
    udp::encode(c, b);
    send_raw(b.data(), b.size());
  }
  // Every reply waiting; the last one decoded into `last`.
  int receive() {
    int n = 0;
    std::uint8_t buf[512];
    for (ssize_t got; (got = ::recv(fd, buf, sizeof buf, 0)) > 0;) {
      std::string why;
      EXPECT_TRUE(udp::decode(buf, size_t(got), last, why)) << why;
      ++n;
    }
    return n;
  }
  int fd;
  sockaddr_in to{};
  udp::State last;
};

}  // namespace

TEST(RobotScene, UdpCommandsMoveTheLinksByForwardKinematics) {
  const int port = base_port();
  emu::testing::Plant plant(scene(port, port + 1));
  Client c(port);
  std::vector<double> q = kHome;
  const Vec3 tcp0 = plant.at("robot_a/tcp");
  for (std::uint32_t seq = 1; seq <= 50; ++seq) {
    q[0] += 0.004 * std::min(1.0, seq / 25.0);  // up to 0.5 rad/s at 5 rad/s^2: within the limits
    c.send(seq, q);
    plant.emu->step();
    ASSERT_EQ(c.receive(), 1) << seq;
    EXPECT_EQ(c.last.applied_seq, seq);
    EXPECT_EQ(c.last.mode, udp::Mode::Running);
    EXPECT_NEAR(c.last.position[0], q[0], 1e-12);  // reached in the frame that applied it
  }
  EXPECT_NEAR(c.last.sim_time, 50 / 125.0, 1e-9);
  // the tcp swung about the base's vertical axis by q[0], at the same height
  const Vec3 tcp1 = plant.at("robot_a/tcp");
  const Vec3 base = plant.at("robot_a/base_link");
  EXPECT_NEAR((tcp1 - base).head<2>().norm(), (tcp0 - base).head<2>().norm(), 1e-9);
  EXPECT_NEAR(std::atan2((tcp1 - base).y(), (tcp1 - base).x()) - std::atan2((tcp0 - base).y(), (tcp0 - base).x()), q[0],
              1e-9);
  EXPECT_NEAR(tcp1.z(), tcp0.z(), 1e-9);
}

TEST(RobotScene, BadPacketsAreCountedAndDroppedWhileTheOtherRobotRunsOn) {
  const int port = base_port();
  emu::testing::Plant plant(scene(port, port + 1));
  Client a(port), b(port + 1);
  std::vector<double> qa = kHome, qb = kHome;
  std::uint32_t seq_b = 0;
  auto frame = [&] {
    qb[1] += 0.0001 * std::min(20.0, double(++seq_b));  // ramping up to 0.25 rad/s
    b.send(seq_b, qb);
    plant.emu->step();
    b.receive();
  };
  a.send(10, qa);
  frame();
  ASSERT_EQ(a.receive(), 1);
  const std::uint8_t junk[40] = {1, 2, 3};
  a.send_raw(junk, sizeof junk);  // short
  std::vector<std::uint8_t> big(4000, 0x45);
  a.send_raw(big.data(), big.size());  // oversized
  udp::Command bad;
  std::array<std::uint8_t, udp::kCommandSize> raw;
  udp::encode(bad, raw);
  raw[0] = 'X';
  a.send_raw(raw.data(), raw.size());  // bad magic
  a.send(11, qa, 5);                   // wrong joint count
  a.send(9, qa);                       // out of order
  std::vector<double> nan_q = qa;
  nan_q[2] = std::nan("");
  a.send(12, nan_q);  // NaN
  frame();
  a.receive();
  EXPECT_EQ(a.last.dropped, 6u);
  EXPECT_EQ(a.last.applied_seq, 10u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(a.last.position[i], qa[i]);  // nothing bad was applied
  a.send(13, qa);                                                    // and good ones still are
  frame();
  ASSERT_EQ(a.receive(), 1);
  EXPECT_EQ(a.last.applied_seq, 13u);
  EXPECT_EQ(b.last.applied_seq, seq_b);  // robot_b never missed a frame
  EXPECT_NEAR(b.last.position[1], qb[1], 1e-12);
  const std::string ev = plant.events_text();
  EXPECT_NE(ev.find(R"("event":"udp_dropped")"), std::string::npos);
  EXPECT_NE(ev.find("out of order"), std::string::npos);
  EXPECT_NE(ev.find("short packet"), std::string::npos);
  EXPECT_NE(ev.find("oversized"), std::string::npos);
  EXPECT_NE(ev.find("not finite"), std::string::npos);
}

TEST(RobotScene, TheWatchdogStopsAnArmWhoseCommandsCease) {
  const int port = base_port();
  emu::testing::Plant plant(scene(port, port + 1));
  Client a(port);
  std::vector<double> q = kHome;
  std::uint32_t seq = 0;
  for (int i = 0; i < 40; ++i) {
    q[0] += 0.006;
    a.send(++seq, q);
    plant.emu->step();
  }
  a.receive();
  ASSERT_EQ(a.last.mode, udp::Mode::Running);
  ASSERT_GT(a.last.velocity[0], 0.5);  // it is moving when the commands stop
  const Vec3 tcp = plant.at("robot_a/tcp");
  // 50 ms watchdog at 125 Hz: 6 silent frames are within it, the 7th starts the stop
  plant.run(0.2);
  const std::string ev = plant.events_text();
  ASSERT_NE(ev.find(R"("event":"protective_stop")"), std::string::npos) << ev;
  EXPECT_LT((plant.at("robot_a/tcp") - tcp).norm(), 0.7 * 0.056 + 1e-9);  // at most 7 frames more at 0.75 rad/s
  const Vec3 stopped = plant.at("robot_a/tcp");
  q[0] += 0.006;
  a.send(++seq, q);  // refused until a reset, and the reply says why
  plant.emu->step();
  ASSERT_EQ(a.receive(), 1);
  EXPECT_EQ(a.last.mode, udp::Mode::ProtectiveStop);
  EXPECT_EQ(plant.at("robot_a/tcp"), stopped);
}

TEST(RobotScene, LinkCollisionsAreEventsAndTheMountIsNot) {
  const int port = base_port();
  emu::testing::Plant plant(
      scene(port, port + 1, R"(  - {name: pedestal, pose: {xyz: [0, 0, 0.25]}, shapes: [{box: [0.2, 0.2, 0.5]}]}
  - {name: pillar, pose: {xyz: [0.0, 0.45, 0.8]}, shapes: [{box: [0.1, 0.1, 0.6]}]}
)"));
  Client a(port);
  std::vector<double> q = kHome;
  for (std::uint32_t seq = 1; seq <= 150; ++seq) {  // pan a quarter turn: the forearm sweeps into the pillar
    q[0] = std::min(1.5708, q[0] + 0.012);
    a.send(seq, q);
    plant.emu->step();
  }
  const std::string ev = plant.events_text();
  EXPECT_NE(ev.find(R"("event":"collision")"), std::string::npos) << ev;
  EXPECT_NE(ev.find(R"("with":"pillar")"), std::string::npos) << ev;
  EXPECT_EQ(ev.find(R"("with":"pedestal")"), std::string::npos) << ev;
  EXPECT_EQ(ev.find(R"("with":"robot_a/)"), std::string::npos) << ev;
}

TEST(RobotScene, BadParametersNameTheDeviceAndKey) {
  const int port = base_port();
  auto expect_error = [&](const std::string& params, const std::string& key) {
    try {
      emu::testing::Plant plant("devices:\n  - {type: robot, name: r, params: {" + params + "}}\n");
      FAIL() << params;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("'r'"), std::string::npos) << e.what();
    }
  };
  expect_error("urdf: /nonexistent.urdf", "urdf");
  expect_error("urdf: " EMULATOR_MODELS_DIR "/robots/arm5_finger_gripper.urdf, tool_link: hand", "tool_link");
  expect_error("urdf: " EMULATOR_MODELS_DIR "/robots/arm5_finger_gripper.urdf, initial: [0, 0, 9, 0, 0, 0]", "initial");
  // a port in use is an error at start, naming it
  emu::testing::Plant first(scene(port, port + 1));
  expect_error("urdf: " EMULATOR_MODELS_DIR "/robots/arm5_finger_gripper.urdf, udp_port: " + std::to_string(port),
               "udp_port");
}

// Issue 15, item 3, as a property: over seeded random feasible streams (sums of sines that start
// from rest, on several joints at once, within the URDF's speed and the arm's acceleration), at
// frame rates above, at and below the 125 Hz command rate, the arm after each frame is within one
// cycle's target step of the target that frame applied (and 1e-4 rad), and on the stream's path (within 5e-4 rad
// of it, a cycle either side of that target: behind it while a cycle lasts two frames, ahead of it
// on the stream's estimate when a frame ends inside the next cycle); a stream that stops ends on
// its last target. A failure prints the seed.
TEST(RobotScene, PropertyAFeasibleStreamIsTrackedWithinOneCycle) {
  std::mt19937 rng(15);
  const double cycle = 1 / 125.0;
  for (int c = 0; c < 24; ++c) {
    const unsigned seed = rng();
    std::mt19937 r(seed);
    const double frame_rate = std::vector<double>{100, 125, 250}[r() % 3];
    const int port = base_port() + 2 + 2 * c;
    emu::testing::Plant plant("scene: {frame_rate: " + std::to_string(frame_rate) + ", substeps: 2}\ndevices:\n" +
                              robot_entry("robot_a", "[0, 0, 0.5]", port));
    Client client(port);
    // per joint: 1 - cos terms (from rest) with amplitude and frequency within the limits
    struct Wave {
      double amp, w;
    };
    std::vector<std::vector<Wave>> waves(6);
    std::uniform_real_distribution<double> amp(0.02, 0.3), freq(0.1, 0.8);
    for (auto& jw : waves)
      for (int k = 0; k < 2; ++k) {
        Wave wv{amp(r), 2 * M_PI * freq(r)};
        // speed amp*w and acceleration amp*w^2 each at most a third of the limits (3.14, 15)
        wv.amp = std::min({wv.amp, 1.0 / wv.w, 5.0 / (wv.w * wv.w)});
        jw.push_back(wv);
      }
    // the stream runs for 3 s, then slows to a stop within the limits over 1 s (time warped:
    // s' falls from 1 to 0), and then stands
    auto warp = [](double t) { return t < 3 ? t : t < 4 ? 3 + (t - 3) - (t - 3) * (t - 3) / 2 : 3.5; };
    auto target = [&](double t) {
      std::vector<double> q = kHome;
      const double s = warp(t);
      for (size_t j = 0; j < 6; ++j)
        for (const auto& wv : waves[j]) q[j] += wv.amp * (1 - std::cos(wv.w * s));
      return q;
    };
    std::uint32_t seq = 0;
    double worst = 0, allowed_at_worst = 0;
    std::vector<double> max_past(6, 0.0);
    std::vector<double> applied = kHome, before = kHome;
    const int frames = int(4.2 * frame_rate);
    for (int f = 1; f <= frames; ++f) {
      const double t = f / frame_rate;
      // the commands due by this frame's end, one per 125 Hz cycle (as a motion controller sends)
      while ((seq + 1) * cycle <= t + 1e-9) {
        ++seq;
        before = applied;
        applied = target(seq * cycle);
        client.send(seq, applied);
      }
      plant.emu->step();
      if (client.receive() == 0) continue;           // a frame that applied no target: nothing to answer
      if (client.last.applied_seq != seq) continue;  // applied in a later frame (the control rate's tokens)
      double step = 0, err = 0;
      for (size_t j = 0; j < 6; ++j) {
        step = std::max(step, std::abs(applied[j] - before[j]));
        err = std::max(err, std::abs(client.last.position[j] - applied[j]));
      }
      if (err - step > worst - allowed_at_worst) worst = err, allowed_at_worst = step;
      // and on the stream's path: its nearest point within a cycle either side of the applied target
      double off = 1e9;
      for (int k = -50; k <= 50; ++k) {
        const std::vector<double> p = target((seq + k / 50.0) * cycle);
        double d = 0;
        for (size_t j = 0; j < 6; ++j) d = std::max(d, std::abs(client.last.position[j] - p[j]));
        off = std::min(off, d);
      }
      ASSERT_LE(off, 5e-4) << "seed " << seed << ", frame rate " << frame_rate << ", frame " << f << ": " << off
                           << " rad off the stream's path";
      if (t > 4.05) {  // the stream has stopped: the arm stays on its last target
        const std::vector<double> last = target(10);
        for (size_t j = 0; j < 6; ++j) max_past[j] = std::max(max_past[j], std::abs(client.last.position[j] - last[j]));
      }
      // (1e-4: a frame that ends inside a cycle has the arm on the stream's estimate past it)
      ASSERT_LE(err, step + 1e-4) << "seed " << seed << ", frame rate " << frame_rate << ", frame " << f << ": " << err
                                  << " rad off the applied target, one cycle's step is " << step;
    }
    // once the stream has stopped, the arm is on its last target and stays there (no overshoot)
    for (size_t j = 0; j < 6; ++j)
      ASSERT_LE(max_past[j], 1e-4) << "seed " << seed << ", joint " << j << ": off its last target after the stop";
  }
}

// The stream of issue 15: a 0.4 rad, 0.5 Hz sine on joint 0 at 125 Hz. Its start from rest asks
// for a speed jump no arm can take (1.26 rad/s at once), which costs a lag of about v^2 / 2a while
// the joint accelerates; from then on it is tracked within one cycle's step, at every frame rate.
// The numbers (p50, p99, max after the first half second) are what the robot README states.
TEST(RobotScene, TheIssueSineIsTrackedAfterItsStart) {
  for (double frame_rate : {100.0, 125.0, 250.0}) {
    const int port = base_port() + 60 + int(frame_rate) % 7;
    emu::testing::Plant plant("scene: {frame_rate: " + std::to_string(frame_rate) + ", substeps: 2}\ndevices:\n" +
                              robot_entry("robot_a", "[0, 0, 0.5]", port));
    Client client(port);
    std::vector<double> errors;
    std::uint32_t seq = 0;
    std::vector<double> q = kHome;
    for (int f = 1; f <= int(4 * frame_rate); ++f) {
      const double t = f / frame_rate;
      while ((seq + 1) / 125.0 <= t + 1e-9) {
        ++seq;
        q[0] = 0.4 * std::sin(2 * M_PI * 0.5 * seq / 125.0);
        client.send(seq, q);
      }
      plant.emu->step();
      if (client.receive() == 0 || client.last.applied_seq != seq) continue;
      if (t > 0.5) errors.push_back(std::abs(client.last.position[0] - q[0]));
    }
    std::sort(errors.begin(), errors.end());
    const double p50 = errors[errors.size() / 2], p99 = errors[errors.size() * 99 / 100], max = errors.back();
    std::printf("frames at %.0f Hz: tracking error p50 %.5f, p99 %.5f, max %.5f rad\n", frame_rate, p50, p99, max);
    EXPECT_LE(max, 0.4 * 2 * M_PI * 0.5 / 125 + 1e-9) << frame_rate;  // one cycle's step at the sine's peak speed
  }
}
