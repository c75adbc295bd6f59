// Lockstep over UDP (lockstep_udp.hpp): the datagrams' codec and checks, and the emulator's end on
// a real socket on loopback: a client told exactly when its cycle is due, the world held until it
// acks, bad datagrams counted and never fatal. A client thread here does what the Python client
// (emulator_msgs.lockstep_udp) does.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <thread>

#include "emulator/emulator.hpp"
#include "emulator/lockstep_udp.hpp"
#include "emulator/pacer.hpp"
#include "scene_text.hpp"

using namespace emu;
using namespace emu::lockstep_udp;

namespace {

// A client's socket, connected to the endpoint.
struct ClientSocket {
  int fd = -1;
  explicit ClientSocket(int port) {
    fd = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(std::uint16_t(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~ClientSocket() { close(fd); }
  void send(const std::vector<std::uint8_t>& b) const {
    ASSERT_EQ(::send(fd, b.data(), b.size(), 0), ssize_t(b.size()));
  }
  void ack(const std::string& name, double done, double period, double wake_in = 0) const {
    Ack a;
    a.name = name, a.done = done, a.period = period, a.wake_in = wake_in;
    send(encode_ack(a));
  }
  // The next due within timeout_ms, or NaN; the answer to the first ack ("joined") counted apart.
  double due(int timeout_ms) {
    for (;;) {
      pollfd p{fd, POLLIN, 0};
      if (poll(&p, 1, timeout_ms) <= 0) return std::nan("");
      std::uint8_t buf[64];
      const ssize_t n = recv(fd, buf, sizeof buf, 0);
      double t;
      std::uint16_t flags = 0;
      if (n <= 0 || !decode_due(buf, std::size_t(n), t, &flags)) return std::nan("");
      if (!(flags & kFlagHere)) return t;
      ++joined;
    }
  }
  int joined = 0;
};

Ack valid_ack() {
  Ack a;
  a.name = "/motion_controller", a.done = 1.25, a.period = 0.008, a.wake_in = 0.004;
  return a;
}

std::string why_refused(std::vector<std::uint8_t> b) {
  Ack a;
  std::string why;
  return decode_ack(b.data(), b.size(), a, why) ? "" : why;
}

}  // namespace

TEST(LockstepUdp, AnAckSurvivesItsCodec) {
  const auto b = encode_ack(valid_ack());
  ASSERT_EQ(b.size(), kAckSize);
  EXPECT_EQ(std::memcmp(b.data(), "ELSA", 4), 0);  // the magic's bytes as the README says
  Ack a;
  std::string why;
  ASSERT_TRUE(decode_ack(b.data(), b.size(), a, why)) << why;
  EXPECT_EQ(a.name, "/motion_controller");
  EXPECT_EQ(a.done, 1.25);
  EXPECT_EQ(a.period, 0.008);
  EXPECT_EQ(a.wake_in, 0.004);
  EXPECT_FALSE(a.leaving);
  const auto d = encode_due(3.5);
  EXPECT_EQ(std::memcmp(d.data(), "ELSD", 4), 0);
  double t = 0;
  ASSERT_TRUE(decode_due(d.data(), d.size(), t));
  EXPECT_EQ(t, 3.5);
}

TEST(LockstepUdp, EachBadFieldIsRefusedWithItsReason) {
  auto with = [](auto change) {
    auto b = encode_ack(valid_ack());
    change(b);
    return why_refused(b);
  };
  auto put_f64 = [](std::vector<std::uint8_t>& b, std::size_t at, double d) { std::memcpy(&b[at], &d, 8); };
  EXPECT_NE(with([](auto& b) { b.pop_back(); }).find("96 bytes"), std::string::npos);
  EXPECT_NE(with([](auto& b) { b[0] ^= 1; }).find("magic"), std::string::npos);
  EXPECT_NE(with([](auto& b) { b[4] = 2; }).find("version 2"), std::string::npos);
  EXPECT_NE(with([](auto& b) { b[6] = 4; }).find("flags"), std::string::npos);
  EXPECT_NE(with([&](auto& b) { put_f64(b, 8, std::nan("")); }).find("done"), std::string::npos);
  EXPECT_NE(with([&](auto& b) { put_f64(b, 8, -1); }).find("done"), std::string::npos);
  EXPECT_NE(with([&](auto& b) { put_f64(b, 16, 0); }).find("period"), std::string::npos);
  EXPECT_NE(with([&](auto& b) { put_f64(b, 16, 1e308); }).find("period"), std::string::npos);
  EXPECT_NE(with([&](auto& b) { put_f64(b, 24, 0.5); }).find("wake_in"), std::string::npos);
  EXPECT_NE(with([&](auto& b) { put_f64(b, 24, std::nan("")); }).find("wake_in"), std::string::npos);
  EXPECT_NE(with([](auto& b) { std::fill(b.begin() + 32, b.end(), 0); }).find("name"), std::string::npos);
  EXPECT_NE(with([](auto& b) { std::fill(b.begin() + 32, b.end(), 'x'); }).find("NUL"), std::string::npos);
  EXPECT_NE(with([](auto& b) { b[33] = '\n'; }).find("printable"), std::string::npos);
  // a leaving client's times are not read: its ack needs only its name
  Ack leaving;
  leaving.name = "agv_1_follower", leaving.leaving = true, leaving.done = std::nan("");
  EXPECT_EQ(why_refused(encode_ack(leaving)), "");
}

TEST(LockstepUdp, AClientIsToldOnceWhenAFrameReachesItsWakeAndHeldAtItsCycle) {
  Lockstep ls(5.0);
  Endpoint ep(ls, "127.0.0.1", 0);
  ASSERT_GT(ep.port(), 0);
  ClientSocket c(ep.port());
  c.ack("arms", 1.0, 0.05, 0.01);  // told from 1.01 on, held at 1.05
  ASSERT_TRUE(ep.wait(1.0));
  EXPECT_TRUE(ep.has("arms"));
  EXPECT_DOUBLE_EQ(ls.horizon(0), 1.05);
  ep.tell_due(1.0);
  EXPECT_TRUE(std::isnan(c.due(20)));  // not yet
  ep.tell_due(1.01 - 1e-7);            // within a microsecond counts as reached
  EXPECT_NEAR(c.due(1000), 1.01 - 1e-7, 1e-15);
  ep.tell_due(1.02);
  EXPECT_TRUE(std::isnan(c.due(20)));  // told already: once per ack
  c.ack("arms", 1.02, 0.008);
  ASSERT_TRUE(ep.wait(1.0));
  EXPECT_DOUBLE_EQ(ls.horizon(0), 1.028);
  ep.tell_due(1.03);
  EXPECT_NEAR(c.due(1000), 1.03, 1e-15);
  Ack bye;
  bye.name = "arms", bye.leaving = true;
  c.send(encode_ack(bye));
  ASSERT_TRUE(ep.wait(1.0));
  EXPECT_FALSE(ep.has("arms"));
  EXPECT_TRUE(std::isinf(ls.horizon(0)));
  EXPECT_EQ(ep.dues_sent(), 2u);
  EXPECT_EQ(c.joined, 1);  // the first ack was answered, once
}

TEST(LockstepUdp, PropertyGarbageIsCountedAndNeverTakenForAnAck) {
  // 40 seeds of 200 datagrams each: random bytes, valid acks with one byte changed, truncated and
  // stretched acks, between valid ones, sent over loopback. The endpoint must refuse exactly what
  // the codec refuses, and its clients must be what a model of the valid acks says (a changed
  // byte may leave a valid ack of another client, or a leaving one).
  for (unsigned seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    Lockstep ls(5.0);
    Endpoint ep(ls, "127.0.0.1", 0);
    ClientSocket c(ep.port());
    std::uint64_t refused = 0;
    std::map<std::string, double> model;  // client -> until
    for (int i = 0; i < 200; ++i) {
      Ack a = valid_ack();
      a.done = std::uniform_real_distribution<double>(0, 100)(rng);
      auto b = encode_ack(a);
      switch (rng() % 5) {
        case 0:  // valid
          break;
        case 1:  // random bytes of a random length
          b.resize(rng() % 200);
          for (auto& x : b) x = std::uint8_t(rng());
          break;
        case 2:  // one byte changed
          b[rng() % b.size()] ^= std::uint8_t(1 + rng() % 255);
          break;
        case 3:
          b.resize(rng() % kAckSize);
          break;
        default:
          b.resize(kAckSize + 1 + rng() % 100, 0);
      }
      Ack out;
      std::string why;
      if (!decode_ack(b.data(), b.size(), out, why))
        ++refused;
      else if (out.leaving)
        model.erase(out.name);
      else
        model[out.name] = out.done + out.period;
      ASSERT_EQ(::send(c.fd, b.data(), b.size(), 0), ssize_t(b.size()));
      if (i % 7 == 0) ep.wait(0.001);  // taken in batches; loopback has them queued at once
    }
    ep.take_acks();
    EXPECT_EQ(ep.dropped(), refused);
    EXPECT_EQ(ls.clients(), model.size());
    double h = std::numeric_limits<double>::infinity();
    for (const auto& [name, until] : model) h = std::min(h, until);
    EXPECT_DOUBLE_EQ(ls.horizon(0), h);
  }
}

TEST(LockstepUdp, FreeModeHoldsEachFrameForAClientThatIsToldItsCycles) {
  // a client cycling every 35 ms of sim time on a 100 Hz world, told each cycle by a due and
  // taking 1 ms of wall time per cycle: every due is the first frame at or after its cycle, the
  // world never passes a cycle it was not acked for, and the frames wait on the client's socket
  DeviceRegistry reg;
  Emulator emu(emu::testing::scene_of("scene: {frame_rate: 100}\n"), reg, EmulatorOptions());
  emu.configure();
  Lockstep ls(5.0);
  Endpoint ep(ls, "127.0.0.1", 0);
  Pacer pacer(emu, PaceMode::Free);
  pacer.set_lockstep(&ls, 1);
  pacer.set_lockstep_udp(&ep);
  const double period = 0.035;
  std::vector<double> dues;
  std::atomic<int> passed{0};
  std::thread client([&] {
    ClientSocket c(ep.port());
    double next = period;
    c.ack("client", 0.0, period);
    for (int cycle = 0; cycle < 30; ++cycle) {
      const double t = c.due(2000);
      if (std::isnan(t)) break;
      dues.push_back(t);
      if (emu.sim_time() > t + 1e-9) ++passed;  // the world went on before the ack
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      next += period;
      c.ack("client", t, next - t);
    }
    pacer.stop();
  });
  pacer.run(0);
  client.join();
  ASSERT_EQ(dues.size(), 30u);
  double next = period;
  for (std::size_t i = 0; i < dues.size(); ++i, next += period) {
    SCOPED_TRACE("cycle " + std::to_string(i));
    EXPECT_GE(dues[i], next - 1e-6);         // never before its cycle
    EXPECT_LT(dues[i], next + 0.01 - 1e-9);  // the first frame at or after it
  }
  EXPECT_EQ(passed.load(), 0);
  EXPECT_EQ(ls.waited().count("client"), 1u);
}
