// The power-and-free conveyor's device types: pnf_chain (track, chain drive and its trolleys),
// pnf_stop, pnf_presence_sensor and pnf_diverter. They share the chain's Line: each names its
// chain (a parameter that names a device, so the chain is configured first); the chain runs
// first in each frame (priority -10), so stops and sensors see where the trolleys went.
#include <emulator_msgs/PnfStopState.h>
#include <emulator_msgs/SetRoute.h>
#include <ros/ros.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>

#include <cmath>
#include <map>
#include <memory>

#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/scene.hpp"
#include "emulator/sensor_faults.hpp"
#include "emulator/world.hpp"
#include "line.hpp"

namespace pnf {
namespace {

using emu::ConfigError;
using emu::DeviceContext;
using emu::EntitySpec;
using emu::JsonFields;
using emu::StepInfo;

int segment_of(DeviceContext& ctx, const Line& line) {
  const std::string name = ctx.params().get_string("segment");
  const int s = name.empty() ? 0 : line.network().find(name);
  if (s < 0) throw ctx.params().error("segment", "the track has no segment '" + name + "'");
  return s;
}

EventFn events_of(DeviceContext& ctx) {
  return [&ctx](const std::string& what, const JsonFields& f) { ctx.event(what, f); };
}

// Positions on the track: within the span of a scene. Lengths along it (arc length): a track
// that winds within that span is longer than it, so they get a range of their own (the line
// checks each against its segment's length).
constexpr double kSpan = emu::SceneLimits::coordinate;
constexpr double kArc = 100 * emu::SceneLimits::coordinate;

emu::Vec3 vec3_of(const YAML::Node& n, const emu::SourceLoc& where, const std::string& what) {
  return emu::parse_vec3(n, emu::loc_of(n, where.file), what, -kSpan, kSpan);
}

double number_of(const YAML::Node& n, const emu::SourceLoc& where, const std::string& what, double lo, double hi) {
  return emu::parse_number(n, emu::loc_of(n, where.file), what, lo, hi);
}

// ---------------------------------------------------------------------------------------------
class Chain final : public emu::Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const auto& p = ctx.params();
    const emu::SourceLoc where = p.where("track");
    Network net = parse_track(p.get_yaml("track"), where);
    try {
      line_ = std::make_unique<Line>(std::move(net), p.get_double("trolley_length"), p.get_double("dog_pitch"));
    } catch (const TrackError& e) {
      throw p.error("track", e.what());
    }
    Result r = line_->set_speed(p.get_double("speed"));
    if (!r.ok) throw p.error("speed", r.message);
    line_->set_trolley_events(events_of(ctx));
    add_trolleys();
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) {
      speed_pub_ = nh->advertise<std_msgs::Float64>("speed", 1, true);
      speed_sub_ = nh->subscribe<std_msgs::Float64>(
          "set_speed", 10, [this](const std_msgs::Float64::ConstPtr& m) { set_speed(m->data); });
      publish_speed();
    }
  }

  void pre_step(const StepInfo& info) override {
    line_->step(stopped_ ? 0.0 : info.dt);  // stopped: the chain stands, stops and sensors still work
    place_trolleys(false);
  }

  // The whole line goes back: its trolleys, and the stops, sensors and diverters on it (their
  // devices, reset after the chain, do again what they did at configure).
  void reset() override {
    line_->reset();
    line_->set_speed(ctx_->params().get_double("speed"));
    place_trolleys(true);
    publish_speed();
  }

  void set_fault(const std::string& fault, bool active, const emu::Params&) override {
    if (fault == "stopped") stopped_ = active;
  }

  Line& line() { return *line_; }

  double read_io(const std::string& point) const override {
    if (point == "speed") return line_->speed();
    return stopped_ ? 0.0 : line_->speed();  // speed_actual
  }
  std::string write_io(const std::string& point, double value) override {
    if (point != "speed" || value == line_->speed()) return "";  // a PLC writes its setpoint every scan
    return apply_speed(value);
  }

  void diagnostics(emu::DiagnosticValues& out) const override {
    size_t blocked = 0;
    for (const auto& t : line_->trolleys()) blocked += !t.subscribed;
    out.emplace_back("speed", std::to_string(line_->speed()));
    out.emplace_back("trolleys", std::to_string(line_->trolleys().size()));
    out.emplace_back("unsubscribed", std::to_string(blocked));
    out.emplace_back("chain_travel", std::to_string(line_->chain_travel()));
    if (!last_error_.empty()) out.emplace_back("last_error", last_error_);
  }

 private:
  void set_speed(double v) {
    if (const std::string why = apply_speed(v); !why.empty())
      ctx_->event("bad_command", JsonFields().add("command", "set_speed").add("error", why));
  }
  // The one way a speed is set, from ROS or from IO: "" when taken, else why not.
  std::string apply_speed(double v) {
    // a request is held to the range of the scene's `speed`
    if (const std::string why = ctx_->params().check("speed", v); !why.empty()) return why;
    Result r = line_->set_speed(v);
    if (!r.ok) return last_error_ = r.message;
    ctx_->event("speed", JsonFields().add("value", v));
    publish_speed();
    return "";
  }
  void place_trolleys(bool all) {
    emu::World& w = ctx_->world();
    const auto& ts = line_->trolleys();
    for (size_t i = 0; i < ts.size(); ++i) {
      if (!all && !ts[i].moved) continue;
      const auto [seg, s] = line_->centre(ts[i]);
      w.set_local_pose(entities_[i], line_->network().segment(seg).pose(s));
    }
  }

  void publish_speed() {
    if (!speed_pub_) return;
    std_msgs::Float64 m;
    m.data = line_->speed();
    speed_pub_.publish(m);
  }

  Network parse_track(const YAML::Node& n, const emu::SourceLoc& where) {
    auto fail = [&](const YAML::Node& at, const std::string& msg) -> ConfigError {
      return ConfigError(emu::loc_of(at, where.file).str() + ": device '" + ctx_->name() + "': track: " + msg);
    };
    if (!n.IsMap() || !n["segments"] || !n["segments"].IsSequence())
      throw fail(n, "needs segments: a list of {name, points, closed | next}");
    const double radius =
        n["corner_radius"] ? number_of(n["corner_radius"], where, "track.corner_radius (m)", 0, 100) : 0.0;
    Network net;
    std::vector<std::pair<int, YAML::Node>> nexts;
    for (const auto& s : n["segments"]) {
      if (!s["name"] || !s["points"] || !s["points"].IsSequence()) throw fail(s, "a segment needs a name and points");
      std::vector<emu::Vec3> pts;
      for (const auto& p : s["points"]) pts.push_back(vec3_of(p, where, "track point"));
      const bool closed = s["closed"] && s["closed"].as<bool>();
      try {
        const int i = net.add(Segment(s["name"].as<std::string>(), pts, closed, radius));
        if (closed && !s["next"])
          net.connect(i, i);
        else if (!s["next"])
          throw fail(s, "segment '" + s["name"].as<std::string>() + "' needs next (or closed: true)");
        else
          nexts.emplace_back(i, s["next"]);
      } catch (const TrackError& e) {
        throw fail(s, e.what());
      }
    }
    for (auto& [i, nx] : nexts) {
      for (const auto& name : nx) {
        const int j = net.find(name.as<std::string>());
        if (j < 0) throw fail(name, "no segment '" + name.as<std::string>() + "'");
        try {
          net.connect(i, j);
        } catch (const TrackError& e) {
          throw fail(name, e.what());
        }
      }
    }
    try {
      net.validate();
    } catch (const TrackError& e) {
      throw fail(n, e.what());
    }
    return net;
  }

  void add_trolleys() {
    const auto& p = ctx_->params();
    struct Want {
      std::string name;
      int seg;
      double at;
      emu::SourceLoc where;
    };
    std::vector<Want> want;
    const emu::SourceLoc tw = p.where("trolleys");
    for (const auto& t : p.get_yaml("trolleys")) {
      const std::string seg = t["segment"] ? t["segment"].as<std::string>() : line_->network().segment(0).name();
      const int si = line_->network().find(seg);
      if (si < 0 || !t["name"] || !t["at"])
        throw ConfigError(emu::loc_of(t, tw.file).str() + ": device '" + ctx_->name() +
                          "': a trolley needs name, at and an existing segment");
      want.push_back({t["name"].as<std::string>(), si, number_of(t["at"], tw, "trolley at (m)", -kArc, kArc),
                      emu::loc_of(t, tw.file)});
    }
    const YAML::Node fleet = p.get_yaml("fleet");
    if (fleet.IsMap() && fleet["count"]) {
      const emu::SourceLoc fw = p.where("fleet");
      const int count =
          int(emu::parse_whole(fleet["count"], emu::loc_of(fleet["count"], fw.file), "fleet.count", 0, 10000));
      const double spacing = fleet["spacing"] ? number_of(fleet["spacing"], fw, "fleet.spacing (m)", 0.001, kArc)
                                              : 2 * p.get_double("trolley_length");
      const int si = fleet["segment"] ? line_->network().find(fleet["segment"].as<std::string>()) : 0;
      if (si < 0)
        throw p.error("fleet", "fleet.segment: the track has no segment '" + fleet["segment"].as<std::string>() + "'");
      double at = fleet["first"] ? number_of(fleet["first"], fw, "fleet.first (m)", -kArc, kArc)
                                 : line_->network().segment(si).length();
      for (int i = 0; i < count; ++i, at -= spacing)
        want.push_back({"trolley_" + std::to_string(i + 1), si, at, p.where("fleet")});
    }
    emu::World& w = ctx_->world();
    const YAML::Node carrier = p.get_yaml("carrier");
    const emu::Pose carrier_pose(p.get_vec3("carrier_offset"), emu::Quat::Identity());
    for (const auto& t : want) {
      try {
        line_->add_trolley(t.name, t.seg, t.at);
      } catch (const TrackError& e) {
        throw ConfigError(t.where.str() + ": device '" + ctx_->name() + "': " + e.what());
      }
      const Trolley& tr = line_->trolleys().back();
      const auto [seg, s] = line_->centre(tr);
      EntitySpec e;
      e.name = ctx_->name() + "/" + t.name;
      e.body = emu::BodyType::Kinematic;
      e.pose = line_->network().segment(seg).pose(s);
      e.tags["device"] = ctx_->name();
      e.tags["trolley"] = t.name;
      entities_.push_back(w.add(e));
      if (carrier.IsSequence() && carrier.size() > 0) add_carrier(e.name, carrier, carrier_pose, p.where("carrier"));
    }
  }

  // The carrier hangs below its trolley; its hooks are frames a robot can hang workpieces on.
  void add_carrier(const std::string& trolley, const YAML::Node& shapes, const emu::Pose& pose,
                   const emu::SourceLoc& where) {
    emu::World& w = ctx_->world();
    EntitySpec c;
    c.name = trolley + "/carrier";
    c.parent = trolley;
    c.pose = pose;
    c.body = emu::BodyType::Static;  // static relative to its trolley: it rides along
    c.tags["color"] = "red";
    for (const auto& s : shapes) c.shapes.push_back(emu::parse_shape(s, emu::loc_of(s, where.file), "."));
    w.add(c);
    int k = 0;
    for (const auto& h : ctx_->params().get_yaml("hooks")) {
      EntitySpec hook;
      hook.name = c.name + "/hook_" + std::to_string(++k);
      hook.parent = c.name;
      hook.pose = emu::Pose(vec3_of(h, where, "hook"), emu::Quat::Identity());
      hook.tags["hook"] = "true";
      // a pin sticking out of the carrier's face (+y), so that a workpiece let go on it
      // touches it and freezes onto it
      const double pin = ctx_->params().get_double("hook_pin_length");
      if (pin > 0) {
        hook.shapes.push_back(emu::Shape::capsule(
            0.004, pin,
            emu::Pose(emu::Vec3(0, pin / 2, 0), emu::Quat(Eigen::AngleAxisd(M_PI / 2, emu::Vec3::UnitX())))));
        hook.tags["color"] = "steel";
      }
      w.add(hook);
    }
  }

  DeviceContext* ctx_ = nullptr;
  std::unique_ptr<Line> line_;
  std::vector<emu::EntityId> entities_;
  ros::Publisher speed_pub_;
  ros::Subscriber speed_sub_;
  std::string last_error_;
  bool stopped_ = false;  // the fault: the drive stands, whatever speed it is set to
};

// ---------------------------------------------------------------------------------------------
// The line of the chain a stop, sensor or diverter names (configured before it).
Line& line_of(DeviceContext& ctx) {
  Chain* chain = ctx.find_device<Chain>(ctx.params().get_string("chain"));
  if (!chain)
    throw ctx.params().error("chain", "the pnf_chain '" + ctx.params().get_string("chain") + "' failed to configure");
  return chain->line();
}

class StopDevice final : public emu::Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    line_ = &line_of(ctx);
    const int seg = segment_of(ctx, *line_);
    try {
      stop_ = line_->add_stop(ctx.name(), seg, ctx.params().get_double("at"), events_of(ctx));
    } catch (const TrackError& e) {
      throw ctx.params().error("at", e.what());
    }
    const emu::Pose at = line_->network().segment(seg).pose(ctx.params().get_double("at"));
    EntitySpec b;
    b.name = ctx.name() + "/beam";
    b.body = emu::BodyType::Kinematic;
    b.pose = at;
    b.shapes.push_back(emu::Shape::box(emu::Vec3(0.04, 0.3, 0.08)));
    b.tags["color"] = "yellow";
    beam_in_pose_ = at;
    beam_out_pose_ = emu::Pose(at.p + emu::Vec3(0, 0, 0.25), at.q);
    beam_ = ctx.world().add(b);
    // the sensor is configured before the stop: its parameter names it
    const std::string sensor = ctx.params().get_string("sensor");
    if (!sensor.empty()) {
      const int z = line_->find_zone(sensor);
      if (z < 0)
        throw ctx.params().error(
            "sensor", "no pnf_presence_sensor '" + sensor + "' on chain '" + ctx.params().get_string("chain") + "'");
      line_->link_zone(stop_, z);
    }
    block_ = ctx.params().get_bool("start_blocked");
    if (block_) line_->block(stop_, true);
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) {
      state_pub_ = nh->advertise<emulator_msgs::PnfStopState>("state", 1, true);
      services_.push_back(nh->advertiseService<std_srvs::SetBool::Request, std_srvs::SetBool::Response>(
          "block", [this](std_srvs::SetBool::Request& q, std_srvs::SetBool::Response& r) {
            block_ = q.data;
            Result res = line_->block(stop_, q.data);
            r.success = res.ok;
            r.message = res.message;
            return true;
          }));
      services_.push_back(nh->advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
          "release_one", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& r) {
            Result res = line_->release_one(stop_);
            r.success = res.ok;
            r.message = res.message;
            if (!res.ok)
              ctx_->event("bad_command", JsonFields().add("command", "release_one").add("error", res.message));
            return true;
          }));
    }
  }

  // The beam's geometry follows the stop at the start of a frame (post_step only reads the
  // world); the chain has moved the line by then (priority -10).
  void pre_step(const StepInfo&) override {
    const bool in = line_->stop(stop_).inserted;
    if (in == beam_shown_in_) return;
    beam_shown_in_ = in;
    ctx_->world().set_local_pose(beam_, in ? beam_in_pose_ : beam_out_pose_);
  }

  void post_step(const StepInfo&) override {
    Stop& st = line_->stop(stop_);
    if (!st.changed) return;
    st.changed = false;
    if (!state_pub_) return;
    emulator_msgs::PnfStopState m;
    m.beam_in = st.inserted;
    m.insert_pending = st.pending_insert;
    m.holding = st.held >= 0;
    m.held_trolley = st.held >= 0 ? line_->trolley(st.held).name : "";
    m.releasing = st.releasing >= 0;
    m.releases = st.releases;
    state_pub_.publish(m);
  }

  void reset() override {
    line_->reset_stop(stop_);
    block_ = ctx_->params().get_bool("start_blocked");
    release_in_ = false;
    if (block_) line_->block(stop_, true);
    line_->stop(stop_).changed = true;  // said again
    beam_shown_in_ = true;
    ctx_->world().set_local_pose(beam_, beam_in_pose_);  // where it was made; pre_step moves it on
  }

  void set_fault(const std::string& fault, bool active, const emu::Params&) override {
    if (fault == "beam_jammed") line_->jam(stop_, active);
  }

  // A PLC's outputs are levels, written every scan: `block` acts when it changes, `release_one`
  // on its rising edge, as the stop's solenoid valves would.
  double read_io(const std::string& point) const override {
    const Stop& st = line_->stop(stop_);
    if (point == "block") return block_;
    if (point == "release_one") return release_in_;
    if (point == "beam_in") return st.inserted;
    return st.held >= 0;  // holding
  }
  std::string write_io(const std::string& point, double value) override {
    const bool on = value != 0;
    if (point == "block") {
      if (on == block_) return "";
      block_ = on;
      Result r = line_->block(stop_, on);
      return r.ok ? "" : r.message;
    }
    const bool rising = on && !release_in_;
    release_in_ = on;
    if (!rising) return "";
    Result r = line_->release_one(stop_);
    return r.ok ? "" : r.message;
  }

  void diagnostics(emu::DiagnosticValues& out) const override {
    Stop& st = line_->stop(stop_);
    out.emplace_back("beam_in", st.inserted ? "true" : "false");
    out.emplace_back("held", st.held >= 0 ? line_->trolley(st.held).name : "");
  }

 private:
  DeviceContext* ctx_ = nullptr;
  Line* line_ = nullptr;
  int stop_ = -1;
  emu::EntityId beam_ = emu::kNoEntity;
  emu::Pose beam_in_pose_, beam_out_pose_;
  bool beam_shown_in_ = true;  // it is made at its inserted pose
  bool block_ = false;         // the last block command (ROS or IO)
  bool release_in_ = false;    // the release_one IO input's level
  ros::Publisher state_pub_;
  std::vector<ros::ServiceServer> services_;
};

// ---------------------------------------------------------------------------------------------
// What it reports goes through its faults: stuck, it says one thing whatever the zone holds
// (the line's own presence events are held back meanwhile); in a dropout it says nothing. The
// stop's beam does not depend on it (it drops in behind a released trolley by the trolley's
// position), so a stuck sensor lies to whoever reads it, and lets no trolley through.
class PresenceDevice final : public emu::Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    line_ = &line_of(ctx);
    const int seg = segment_of(ctx, *line_);
    EventFn said = [this](const std::string& what, const JsonFields& f) {
      if (what != "presence" || !faulted()) ctx_->event(what, f);
    };
    try {
      zone_ = line_->add_zone(ctx.name(), seg, ctx.params().get_double("at"), ctx.params().get_double("length"), said);
    } catch (const TrackError& e) {
      throw ctx.params().error("at", e.what());
    }
    EntitySpec f;
    f.name = ctx.name();
    f.pose = line_->network().segment(seg).pose(ctx.params().get_double("at"));
    ctx.world().add(f);
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) pub_ = nh->advertise<std_msgs::Bool>("presence", 1, true);
  }
  void post_step(const StepInfo&) override {
    Zone& z = line_->zone(zone_);
    if (faults_.silent()) return;
    const bool now = faults_.reading(z.occupied);
    if (!z.changed && now == reported_) return;
    if (now != reported_ && fault_changed_)  // the line did not say it: a fault began or ended
      ctx_->event("presence", JsonFields().add("value", now).add("trolley", "").add("fault", faulted()));
    z.changed = fault_changed_ = false;
    reported_ = now;
    if (!pub_) return;
    std_msgs::Bool m;
    m.data = now;
    pub_.publish(m);
  }
  void reset() override {
    line_->reset_zone(zone_);  // changed: said again at the next frame
    reported_ = false;
    fault_changed_ = false;
  }
  void set_fault(const std::string& fault, bool active, const emu::Params&) override {
    faults_.set(fault, active);
    fault_changed_ = true;
  }
  void diagnostics(emu::DiagnosticValues& out) const override {
    out.emplace_back("present", reported_ ? "true" : "false");
  }
  double read_io(const std::string&) const override { return reported_; }  // presence, as it says it

 private:
  // stuck (it says the same whatever is there) or silent
  bool faulted() const { return faults_.silent() || faults_.reading(false) == faults_.reading(true); }

  DeviceContext* ctx_ = nullptr;
  Line* line_ = nullptr;
  int zone_ = -1;
  bool reported_ = false;  // what it said last
  bool fault_changed_ = false;
  emu::SensorFaults faults_;
  ros::Publisher pub_;
};

// ---------------------------------------------------------------------------------------------
class DiverterDevice final : public emu::Device {
 public:
  void configure(DeviceContext& ctx) override {
    line_ = &line_of(ctx);
    const int seg = segment_of(ctx, *line_);
    try {
      div_ = line_->add_diverter(ctx.name(), seg, events_of(ctx));
    } catch (const TrackError& e) {
      throw ctx.params().error("segment", e.what());
    }
    ctx_ = &ctx;
    route_at_start();
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) {
      pub_ = nh->advertise<std_msgs::String>("route", 1, true);
      srv_ = nh->advertiseService<emulator_msgs::SetRoute::Request, emulator_msgs::SetRoute::Response>(
          "set_route", [this](emulator_msgs::SetRoute::Request& q, emulator_msgs::SetRoute::Response& r) {
            Result res = line_->set_route(div_, q.segment);
            r.success = res.ok;
            r.message = res.message;
            publish();
            return true;
          });
      publish();
    }
  }

  void reset() override {
    line_->reset_diverter(div_);
    route_at_start();
    if (pub_) publish();
  }

  double read_io(const std::string&) const override { return line_->diverter(div_).route; }
  std::string write_io(const std::string&, double value) override {
    const Diverter& d = line_->diverter(div_);
    const auto& next = line_->network().next(d.seg);
    if (value < 0 || value >= double(next.size()))
      return "route: the successor's index must be in [0, " + std::to_string(next.size() - 1) + "], not " +
             std::to_string(long(value));
    if (long(value) == d.route) return "";
    Result r = line_->set_route(div_, line_->network().segment(next[long(value)]).name());
    if (pub_) publish();
    return r.ok ? "" : r.message;
  }

 private:
  void route_at_start() {
    const std::string route = ctx_->params().get_string("route");
    if (route.empty()) return;
    Result r = line_->set_route(div_, route);
    if (!r.ok) throw ctx_->params().error("route", r.message);
  }
  void publish() {
    const Diverter& d = line_->diverter(div_);
    std_msgs::String m;
    m.data = line_->network().segment(line_->network().next(d.seg)[d.route]).name();
    pub_.publish(m);
  }
  DeviceContext* ctx_ = nullptr;
  Line* line_ = nullptr;
  int div_ = -1;
  ros::Publisher pub_;
  ros::ServiceServer srv_;
};

}  // namespace
}  // namespace pnf

using emu::ParamType;

EMULATOR_REGISTER_DEVICES(registry) {
  {
    auto t = emu::DeviceType::of<pnf::Chain>("pnf_chain");
    t.doc = "power-and-free chain drive: the track, its trolleys and carriers; /<name>/set_speed (std_msgs/Float64)";
    t.priority = -10;
    t.params = {
        {"track", ParamType::Yaml, "", "{corner_radius, segments: [{name, points, closed | next: [..]}]}"},
        emu::ParamSpec{"speed", ParamType::Double, "0.2", "chain speed (m/s)"}.in(0, 10),
        emu::ParamSpec{"dog_pitch", ParamType::Double, "2.0", "distance between the chain's pusher dogs (m); 0: none"}
            .in(0, 1000),
        emu::ParamSpec{"trolley_length", ParamType::Double, "0.5",
                       "length of a trolley's collision volume along the track (m)"}
            .in(0.01, 100),
        {"trolleys", ParamType::Yaml, "[]", "list of {name, segment, at}: the front of each trolley"},
        {"fleet", ParamType::Yaml, "{}", "{count, spacing, segment, first}: many trolleys named trolley_N"},
        {"carrier", ParamType::Yaml, "[]", "shapes of the carrier under each trolley (scene shape entries)"},
        emu::ParamSpec{"carrier_offset", ParamType::Vec3, "[0, 0, -0.6]", "carrier origin in the trolley frame (m)"}.in(
            -100, 100),
        {"hooks", ParamType::Yaml, "[]", "list of [x, y, z]: hook frames in the carrier frame"},
        emu::ParamSpec{"hook_pin_length", ParamType::Double, "0",
                       "m: each hook a 4 mm pin out of the carrier's +y face (0: a bare frame)"}
            .in(0, 10),
    };
    t.faults = {{"stopped", "the chain drive stands still (set_speed is taken; no trolley moves)", {}}};
    t.io_points = {
        emu::IoPointSpec{"speed", emu::IoType::Float, emu::IoDirection::In, "chain speed setpoint (m/s)"}.in(0, 10),
        {"speed_actual", emu::IoType::Float, emu::IoDirection::Out, "speed the chain runs at (m/s; 0 while stopped)"},
    };
    registry.add(std::move(t));
  }
  {
    auto t = emu::DeviceType::of<pnf::StopDevice>("pnf_stop");
    t.doc = "power-and-free stop: /<name>/block (SetBool), /<name>/release_one (Trigger), /<name>/state (latched)";
    t.params = {
        emu::ParamSpec{"chain", ParamType::String, "", "the pnf_chain it stands on"}.names_device("pnf_chain"),
        {"segment", ParamType::String, "''", "track segment ('' : the first)"},
        emu::ParamSpec{"at", ParamType::Double, "", "beam position along the segment (m)"}.in(-pnf::kArc, pnf::kArc),
        emu::ParamSpec{"sensor", ParamType::String, "''",
                       "pnf_presence_sensor that tells when a released trolley is fully past"}
            .names_device("pnf_presence_sensor"),
        {"start_blocked", ParamType::Bool, "false", "beam in at start"},
    };
    t.faults = {{"beam_jammed", "block and release_one are accepted, the beam does not move", {}}};
    t.io_points = {
        {"block", emu::IoType::Bool, emu::IoDirection::In, "1: insert the beam, 0: retract it (acts on a change)"},
        {"release_one", emu::IoType::Bool, emu::IoDirection::In, "a rising edge releases the held trolley"},
        {"beam_in", emu::IoType::Bool, emu::IoDirection::Out, "the beam is in"},
        {"holding", emu::IoType::Bool, emu::IoDirection::Out, "a trolley is held at the beam"},
    };
    registry.add(std::move(t));
  }
  {
    auto t = emu::DeviceType::of<pnf::PresenceDevice>("pnf_presence_sensor");
    t.doc = "presence of a trolley on a stretch of track: /<name>/presence (std_msgs/Bool, latched, on change)";
    t.priority = -5;
    t.params = {
        emu::ParamSpec{"chain", ParamType::String, "", "the pnf_chain it watches"}.names_device("pnf_chain"),
        {"segment", ParamType::String, "''", "track segment ('' : the first)"},
        emu::ParamSpec{"at", ParamType::Double, "", "start of the sensed stretch along the segment (m)"}.in(-pnf::kArc,
                                                                                                            pnf::kArc),
        emu::ParamSpec{"length", ParamType::Double, "0.1", "length of the sensed stretch (m)"}.above_zero(pnf::kArc),
    };
    t.faults = emu::SensorFaults::declared();
    t.io_points = {{"presence", emu::IoType::Bool, emu::IoDirection::Out, "a trolley is on the sensed stretch"}};
    registry.add(std::move(t));
  }
  {
    auto t = emu::DeviceType::of<pnf::DiverterDevice>("pnf_diverter");
    t.doc =
        "track switch: /<name>/set_route (emulator_msgs/SetRoute) picks the successor segment; /<name>/route latched";
    t.priority = -5;
    t.params = {
        emu::ParamSpec{"chain", ParamType::String, "", "the pnf_chain it belongs to"}.names_device("pnf_chain"),
        {"segment", ParamType::String, "", "the segment with two successors"},
        {"route", ParamType::String, "''", "successor at start ('' : the first listed)"},
    };
    t.io_points = {
        emu::IoPointSpec{"route", emu::IoType::Int, emu::IoDirection::InOut,
                         "the successor's index (0: the first listed)"}
            .in(0, 16),
    };
    registry.add(std::move(t));
  }
}
