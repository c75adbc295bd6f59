// The power-and-free line without ROS: the paper's 16-step scenario, accumulation, switches,
// and bad commands.
#include <gtest/gtest.h>

#include <algorithm>

#include "line.hpp"

using namespace pnf;

namespace {

struct Rig {
  std::vector<std::string> log;  // "device event trolley"
  std::unique_ptr<Line> line;
  int stop = -1, zone = -1;

  EventFn recorder(const std::string& who) {
    return [this, who](const std::string& what, const emu::JsonFields& f) {
      std::string line_text = who + " " + what;
      for (auto& [k, v] : f.items)
        if (k == "trolley" || k == "value" || k == "blocked_by" || k == "to") line_text += " " + k + "=" + v;
      log.push_back(line_text);
    };
  }

  // A loop of 28 m (rounded corners), the chain at 0.5 m/s, dogs every 2 m, trolleys 0.5 m long.
  explicit Rig(std::vector<double> fronts, double stop_at = 8.0) {
    Network net;
    int loop = net.add(
        Segment("loop", {Vec3(5, 0, 3), Vec3(10, 0, 3), Vec3(10, 4, 3), Vec3(0, 4, 3), Vec3(0, 0, 3)}, true, 0.5));
    net.connect(loop, loop);
    line = std::make_unique<Line>(std::move(net), 0.5, 2.0);
    line->set_speed(0.5);
    line->set_trolley_events(recorder("chain"));
    for (size_t i = 0; i < fronts.size(); ++i) line->add_trolley("t" + std::to_string(i + 1), 0, fronts[i]);
    stop = line->add_stop("stop", 0, stop_at, recorder("stop"));
    zone = line->add_zone("sensor", 0, stop_at, 0.6, recorder("sensor"));
    line->link_zone(stop, zone);
  }
  const Trolley& t(int i) { return line->trolley(i); }
  // Steps of 10 ms until `cond` holds; false after `max_s` seconds.
  template <typename F>
  bool run_until(F cond, double max_s = 60) {
    for (int i = 0; i < int(max_s * 100); ++i) {
      line->step(0.01);
      if (cond()) return true;
    }
    return false;
  }
  bool logged(const std::string& s) const { return std::find(log.begin(), log.end(), s) != log.end(); }
};

}  // namespace

TEST(PnfLine, TheSixteenStepsOfThePaper) {
  Rig r({6.0, 4.5});
  // (1)-(2) production control blocks the stop; the beam goes in
  ASSERT_TRUE(r.line->block(r.stop, true).ok);
  EXPECT_TRUE(r.line->stop(r.stop).inserted);
  // (3)-(4) the first trolley hits the beam and unsubscribes, exactly at the beam
  ASSERT_TRUE(r.run_until([&] { return !r.t(0).subscribed; }));
  EXPECT_DOUBLE_EQ(r.t(0).s, 8.0);
  EXPECT_EQ(r.t(0).blocked_by, "stop stop");
  EXPECT_EQ(r.line->stop(r.stop).held, 0);
  EXPECT_TRUE(r.t(1).subscribed);
  // (5)-(6) the second hits the rear of the first and unsubscribes, touching it
  ASSERT_TRUE(r.run_until([&] { return !r.t(1).subscribed; }));
  EXPECT_DOUBLE_EQ(r.t(1).s, 7.5);
  EXPECT_EQ(r.t(1).blocked_by, "trolley t1");
  EXPECT_TRUE(r.line->zone(r.zone).occupied == false);
  r.run_until([] { return false; }, 1.0);  // both stay blocked
  EXPECT_DOUBLE_EQ(r.t(0).s, 8.0);
  EXPECT_DOUBLE_EQ(r.t(1).s, 7.5);
  // (7)-(8) release one: the beam retracts
  ASSERT_TRUE(r.line->release_one(r.stop).ok);
  EXPECT_FALSE(r.line->stop(r.stop).inserted);
  // (9)-(10) the first trolley's interference has cleared: it resubscribes and moves on
  r.line->step(0.01);
  EXPECT_TRUE(r.t(0).subscribed);
  EXPECT_FALSE(r.t(1).subscribed);
  // (11)-(12) as the first moves away, the second resubscribes
  ASSERT_TRUE(r.run_until([&] { return r.t(1).subscribed; }));
  EXPECT_GT(r.t(0).s, 8.0);
  // (13) the first trolley has completely passed the stop, (14) the beam drops in behind it, into
  // the first gap (the presence sensor confirms the passage when the trolley has left it too:
  // waiting for the sensor let a trolley that followed closely slip through)
  ASSERT_TRUE(r.run_until([&] { return r.line->stop(r.stop).inserted; }));
  EXPECT_GE(r.t(0).s - 0.5, 8.0 - 1e-9);               // its rear is past the beam
  EXPECT_LT(r.t(0).s - 0.5, 8.0 + 0.5 * 0.01 + 1e-9);  // in the frame it got there
  EXPECT_LT(r.t(1).s, 8.0);                            // the second has not reached the beam yet
  // (15)-(16) the second trolley reaches the beam and unsubscribes
  ASSERT_TRUE(r.run_until([&] { return !r.t(1).subscribed; }));
  EXPECT_DOUBLE_EQ(r.t(1).s, 8.0);
  EXPECT_EQ(r.t(1).blocked_by, "stop stop");
  // final state: the first moving on downstream, the second held
  r.run_until([] { return false; }, 2.0);
  EXPECT_TRUE(r.t(0).subscribed);
  EXPECT_GT(r.t(0).s, 10.0);
  EXPECT_EQ(r.line->stop(r.stop).held, 1);
  const std::vector<std::string> expect = {
      "stop block",
      "chain unsubscribed trolley=\"t1\" blocked_by=\"stop stop\"",
      "chain unsubscribed trolley=\"t2\" blocked_by=\"trolley t1\"",
      "stop release_one trolley=\"t1\"",
      "chain resubscribed trolley=\"t1\"",
      "chain engaged trolley=\"t1\"",
      "chain resubscribed trolley=\"t2\"",
      "sensor presence value=true trolley=\"t1\"",
      "stop beam_in",
      "sensor presence value=false trolley=\"t1\"",
      "stop trolley_past trolley=\"t1\"",
      "chain engaged trolley=\"t2\"",
      "chain unsubscribed trolley=\"t2\" blocked_by=\"stop stop\"",
  };
  EXPECT_EQ(r.log, expect);
}

TEST(PnfLine, FiveTrolleysAccumulateAndPassOnePerRelease) {
  Rig r({7.0, 5.5, 4.0, 2.5, 1.0}, 12.0);
  r.line->block(r.stop, true);
  ASSERT_TRUE(r.run_until([&] {
    for (int i = 0; i < 5; ++i)
      if (r.t(i).subscribed) return false;
    return true;
  }));
  // queued bumper to bumper: each front at the rear of the one ahead, none overlapping
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(r.t(i).s, 12.0 - 0.5 * i) << i;
  // count the trolleys that cross the beam position, release by release
  int crossed = 0;
  auto step_counting = [&](double seconds) {
    for (int k = 0; k < int(seconds * 100); ++k) {
      std::vector<double> before;
      for (int i = 0; i < 5; ++i) before.push_back(r.t(i).s);
      r.line->step(0.01);
      for (int i = 0; i < 5; ++i) crossed += before[i] <= 12.0 && r.t(i).s > 12.0;
    }
  };
  for (int n = 1; n <= 5; ++n) {
    ASSERT_TRUE(r.line->release_one(r.stop).ok) << n;
    step_counting(8.0);  // long enough for a second one to slip through, if it could
    EXPECT_TRUE(r.line->stop(r.stop).inserted);
    EXPECT_EQ(crossed, n) << "after release " << n;
    if (n < 5) {
      EXPECT_EQ(r.line->stop(r.stop).held, n) << "the next one is held";
      EXPECT_DOUBLE_EQ(r.t(n).s, 12.0);
    }
  }
}

TEST(PnfLine, BadCommandsAreRefusedOrDefined) {
  Rig r({3.0});
  // release with the beam out, and with nobody held
  EXPECT_FALSE(r.line->release_one(r.stop).ok);
  r.line->block(r.stop, true);
  Result e = r.line->release_one(r.stop);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.message, "stop 'stop': no trolley is held at the beam");
  // NaN and negative speeds are refused, the speed stays
  EXPECT_FALSE(r.line->set_speed(std::nan("")).ok);
  EXPECT_FALSE(r.line->set_speed(-1).ok);
  EXPECT_DOUBLE_EQ(r.line->speed(), 0.5);
  // a beam asked in while a trolley straddles it drops in behind the trolley, never cutting it
  r.line->block(r.stop, false);
  ASSERT_TRUE(r.run_until([&] { return r.t(0).s > 8.2; }));
  Result b = r.line->block(r.stop, true);
  EXPECT_TRUE(b.ok);
  EXPECT_NE(b.message.find("straddles"), std::string::npos);
  EXPECT_FALSE(r.line->stop(r.stop).inserted);
  EXPECT_TRUE(r.line->stop(r.stop).pending_insert);
  ASSERT_TRUE(r.run_until([&] { return r.line->stop(r.stop).inserted; }));
  EXPECT_GE(r.t(0).s - 0.5, 8.0 - 1e-9);  // in behind it
  EXPECT_TRUE(r.t(0).subscribed);
  // the trolley comes round the loop again and is stopped by that beam
  ASSERT_TRUE(r.run_until([&] { return !r.t(0).subscribed; }, 120));
  EXPECT_DOUBLE_EQ(r.t(0).s, 8.0);
}

namespace {
// main: a straight 10 m (`in`) then the way back (a loop in two segments); a bypass leaves at
// the end of `in` and rejoins at the start of `back`
Network loop_with_bypass() {
  Network net;
  const int in = net.add(Segment("in", {Vec3(0, 0, 3), Vec3(10, 0, 3)}, false, 0));
  const int main_ =
      net.add(Segment("main", {Vec3(10, 0, 3), Vec3(12, 0, 3), Vec3(12, 4, 3), Vec3(10, 4, 3)}, false, 0.5));
  const int bypass = net.add(Segment("bypass", {Vec3(10, 0, 3), Vec3(10, 4, 3)}, false, 0));
  const int back = net.add(Segment("back", {Vec3(10, 4, 3), Vec3(0, 4, 3), Vec3(0, 0, 3)}, false, 0.5));
  net.connect(in, main_);
  net.connect(in, bypass);
  net.connect(main_, back);
  net.connect(bypass, back);
  net.connect(back, in);
  return net;
}
}  // namespace

TEST(PnfLine, DiverterRoutesOntoTheBranchAndBack) {
  Network net = loop_with_bypass();
  const int in = net.find("in");
  Line line(std::move(net), 0.5, 0.0);
  line.set_speed(1.0);
  std::vector<std::string> routed;
  int div = line.add_diverter("switch", in, [&](const std::string& what, const emu::JsonFields& f) {
    if (what == "diverted") routed.push_back(f.items[1].second);
  });
  for (int i = 0; i < 3; ++i) line.add_trolley("t" + std::to_string(i), in, 9.0 - 2 * i);
  EXPECT_FALSE(line.set_route(div, "back").ok);  // not a successor
  ASSERT_TRUE(line.set_route(div, "bypass").ok);
  for (int i = 0; i < 700; ++i) {
    line.step(0.01);
    for (const auto& t : line.trolleys()) {
      ASSERT_GE(t.s, 0.0);
      ASSERT_LE(t.s, line.network().segment(t.seg).length() + 1e-9);  // never off the track
    }
  }
  ASSERT_EQ(routed.size(), 3u);
  for (const auto& r : routed) EXPECT_EQ(r, "\"bypass\"");
  line.set_route(div, "main");
  for (int i = 0; i < 4000 && routed.size() < 6; ++i) line.step(0.01);
  ASSERT_EQ(routed.size(), 6u);
  for (size_t i = 3; i < 6; ++i) EXPECT_EQ(routed[i], "\"main\"");
  for (const auto& t : line.trolleys()) EXPECT_TRUE(t.subscribed);  // nobody ran into anybody
}

TEST(PnfLine, AResetLineIsTheLineAsBuiltAndRunsAsItDid) {
  // A loop with a bypass, a stop, a zone and a diverter; run, block, release, reroute; reset; the
  // same commands at the same steps give the same trolley positions as the first time.
  Network net = loop_with_bypass();
  const int in = net.find("in");
  Line line(std::move(net), 0.5, 1.0);
  line.set_speed(0.8);
  const int div = line.add_diverter("switch", in, nullptr);
  const int stop = line.add_stop("stop", in, 8.0, nullptr);
  const int zone = line.add_zone("past", in, 8.3, 0.2, nullptr);
  line.link_zone(stop, zone);
  for (int i = 0; i < 4; ++i) line.add_trolley("t" + std::to_string(i), in, 7.0 - 1.5 * i);
  auto run = [&] {
    std::vector<double> trace;
    line.block(stop, true);
    for (int i = 0; i < 2000; ++i) {
      if (i == 300) line.release_one(stop);
      if (i == 400) line.set_route(div, "bypass");
      if (i == 900) line.block(stop, false);
      line.step(0.01);
      for (const auto& t : line.trolleys()) trace.push_back(t.seg * 100 + t.s);
    }
    return trace;
  };
  const auto first = run();
  line.reset();
  EXPECT_EQ(line.chain_travel(), 0.0);
  EXPECT_EQ(line.diverter(div).route, 0);
  EXPECT_FALSE(line.stop(stop).inserted);
  EXPECT_EQ(line.stop(stop).zone, zone);  // a link made after adding is kept
  EXPECT_EQ(line.trolley(0).s, 7.0);
  EXPECT_EQ(first, run());
}
