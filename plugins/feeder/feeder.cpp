// feeder: a vibrating feeder (the paper's section 6.4; README.md). The plate is a kinematic
// entity moved by velocity, so the parts on it are thrown and dragged by the contacts, not by
// penetration; its pose is put back exactly on the vibration's curve at every frame, so a long
// run does not drift. The side plates and the end walls are static: the plate vibrates
// between them.
#include <ros/ros.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float64.h>
#include <std_srvs/SetBool.h>

#include <cmath>

#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/world.hpp"
#include "vibration.hpp"

namespace {

using namespace emu;
using namespace emu::feeder;

class Feeder final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const Params& p = ctx.params();
    const double length = p.get_double("length"), width = p.get_double("width"), thick = p.get_double("thickness");
    Vec3 dir = p.get_vec3("direction");
    if (!(dir.norm() > 1e-9)) throw p.invalid("direction", "must not be zero");
    vib_.direction = dir.normalized();
    parse_pattern(p.get_string("pattern"), vib_.pattern);  // one of its declared choices
    start_after_ = p.get_double("start_after");
    start_run();

    World& w = ctx.world();
    base_ = ctx.pose();
    EntitySpec plate;
    plate.name = ctx.name();
    plate.body = BodyType::Kinematic;
    plate.pose = base_;
    plate.material.friction = p.get_double("friction");
    plate.shapes.push_back(
        Shape::box(Vec3(length, width, thick), Pose(Vec3(length / 2, 0, -thick / 2), Quat::Identity())));
    plate.tags["color"] = "steel";
    plate_ = w.add(plate);
    if (p.get_bool("walls")) add_walls(p, length, width);
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) {
      enabled_pub_ = nh->advertise<std_msgs::Bool>("enabled", 1, true);
      amplitude_pub_ = nh->advertise<std_msgs::Float64>("amplitude", 1, true);
      enable_srv_ = nh->advertiseService<std_srvs::SetBool::Request, std_srvs::SetBool::Response>(
          "enable", [this](std_srvs::SetBool::Request& q, std_srvs::SetBool::Response& r) {
            set_enabled(q.data);
            r.success = true;
            r.message = q.data ? "vibrating" : "stopped";
            return true;
          });
      amplitude_sub_ = nh->subscribe<std_msgs::Float64>(
          "set_amplitude", 10, [this](const std_msgs::Float64::ConstPtr& m) { set_amplitude(m->data); });
      publish();
    }
  }

  void pre_step(const StepInfo& info) override {
    if (vib_.frequency == 0) vib_.frequency = 0.5 / info.dt;  // toggle every frame, as the paper's
    const double t1 = info.run_time, t0 = t1 - info.dt;       // start_after counts from the run's start
    const bool on = enabled_ && !stopped_ && t0 >= start_after_ - 1e-9 && vib_.amplitude > 0;
    World& w = ctx_->world();
    if (!on) {
      if (moving_) {
        w.set_velocity(plate_, Vec3::Zero(), Vec3::Zero());
        w.set_local_pose(plate_, base_);
        moving_ = false;
      }
      return;
    }
    if (!moving_) {
      phase0_ = t0;  // every start begins at rest, moving towards the far pose
      moving_ = true;
    }
    const double a = t0 - phase0_, b = t1 - phase0_;
    const Quat& q = base_.q;
    w.set_local_pose(plate_, Pose(base_.p + q * vib_.offset(a), q));
    w.set_velocity(plate_, q * vib_.velocity(a, b), Vec3::Zero());
  }

  void reset() override {
    start_run();
    ctx_->world().set_velocity(plate_, Vec3::Zero(), Vec3::Zero());
    ctx_->world().set_local_pose(plate_, base_);
    publish();
  }

  void set_fault(const std::string& fault, bool active, const Params&) override {
    if (fault == "stopped") stopped_ = active;
  }

  double read_io(const std::string&) const override { return enabled_; }
  std::string write_io(const std::string&, double value) override {
    set_enabled(value != 0);  // enable: a level, as its service
    return "";
  }

  void diagnostics(DiagnosticValues& out) const override {
    out.emplace_back("enabled", enabled_ ? "true" : "false");
    out.emplace_back("amplitude", std::to_string(vib_.amplitude));
    out.emplace_back("frequency", std::to_string(vib_.frequency));
  }

 private:
  void start_run() {
    const Params& p = ctx_->params();
    vib_.amplitude = p.get_double("amplitude");
    vib_.frequency = p.get_double("frequency");
    enabled_ = p.get_bool("enabled");
    moving_ = false;
    phase0_ = 0;
  }

  // Static walls round the plate: inclined low-friction side plates along both long edges, a
  // wall at the feed end and, optionally, at the far end.
  void add_walls(const Params& p, double length, double width) {
    World& w = ctx_->world();
    const double angle = p.get_double("side_angle_deg") * M_PI / 180, side = p.get_double("side_length");
    const double st = 0.005, gap = 0.002;  // side plate thickness; clearance to the plate
    EntitySpec walls;
    walls.name = ctx_->name() + "/walls";
    walls.pose = base_;
    walls.material.friction = p.get_double("side_friction");
    walls.tags["color"] = "grey";
    for (int s : {-1, 1}) {
      // hinged at the plate's edge, leaning outwards by `angle` from the vertical
      const Quat lean(Eigen::AngleAxisd(-s * angle, Vec3::UnitX()));
      const Vec3 hinge(length / 2, s * (width / 2 + gap), 0);
      const Vec3 centre = hinge + lean * Vec3(0, s * st / 2, side / 2);
      walls.shapes.push_back(Shape::box(Vec3(length, st, side), Pose(centre, lean)));
    }
    const double wall_h = p.get_double("wall_height"), wt = 0.01;
    const double span = width + 2 * side * std::sin(angle) + 0.02;
    walls.shapes.push_back(
        Shape::box(Vec3(wt, span, wall_h), Pose(Vec3(-wt / 2 - gap, 0, wall_h / 2 - 0.01), Quat::Identity())));
    if (p.get_bool("end_wall"))
      walls.shapes.push_back(Shape::box(Vec3(wt, span, wall_h),
                                        Pose(Vec3(length + wt / 2 + gap, 0, wall_h / 2 - 0.01), Quat::Identity())));
    w.add(walls);
  }

  void set_enabled(bool on) {
    if (on == enabled_) return;
    enabled_ = on;
    ctx_->event(on ? "enabled" : "disabled");
    publish();
  }

  void set_amplitude(double a) {
    if (!std::isfinite(a) || a < 0 || a > 0.05) {
      ctx_->event(
          "bad_command",
          JsonFields().add("command", "set_amplitude").add("error", "amplitude must be 0 to 0.05 m").add("value", a));
      return;
    }
    vib_.amplitude = a;
    ctx_->event("amplitude", JsonFields().add("value", a));
    publish();
  }

  void publish() {
    if (!enabled_pub_) return;
    std_msgs::Bool b;
    b.data = enabled_;
    enabled_pub_.publish(b);
    std_msgs::Float64 f;
    f.data = vib_.amplitude;
    amplitude_pub_.publish(f);
  }

  DeviceContext* ctx_ = nullptr;
  Vibration vib_;
  Pose base_;
  EntityId plate_ = kNoEntity;
  bool enabled_ = true, moving_ = false;
  bool stopped_ = false;  // the fault: its drive does not vibrate it
  double start_after_ = 0, phase0_ = 0;
  ros::Publisher enabled_pub_, amplitude_pub_;
  ros::ServiceServer enable_srv_;
  ros::Subscriber amplitude_sub_;
};

// A thin plate across the flow that slides down into it on command: pockets where parts pile up.
class Barrier final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const Params& p = ctx.params();
    const Vec3 size = p.get_vec3("size");
    travel_ = p.get_double("travel");
    speed_ = p.get_double("speed");
    base_ = ctx.pose();
    start_run();
    EntitySpec s;
    s.name = ctx.name();
    s.body = BodyType::Kinematic;
    s.pose = at(position_);
    s.material.friction = p.get_double("friction");
    s.shapes.push_back(Shape::box(size, Pose(Vec3(0, 0, size.z() / 2), Quat::Identity())));
    s.tags["color"] = "red";
    id_ = ctx.world().add(s);
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) {
      pub_ = nh->advertise<std_msgs::Bool>("inserted", 1, true);
      srv_ = nh->advertiseService<std_srvs::SetBool::Request, std_srvs::SetBool::Response>(
          "insert", [this](std_srvs::SetBool::Request& q, std_srvs::SetBool::Response& r) {
            r.success = true;
            r.message = insert(q.data);
            return true;
          });
      publish();
    }
  }

  std::string insert(bool in) {
    if (in == inserted_ && !moving_) return in ? "already in" : "already out";
    inserted_ = in;
    moving_ = true;
    ctx_->event(in ? "inserting" : "retracting");
    return in ? "sliding in" : "sliding out";
  }

  void pre_step(const StepInfo& info) override {
    if (!moving_) return;
    const double goal = inserted_ ? 0 : travel_;
    const double step = speed_ * info.dt;
    position_ = std::abs(goal - position_) <= step ? goal : position_ + (goal > position_ ? step : -step);
    ctx_->world().set_local_pose(id_, at(position_));
    if (position_ == goal) {
      moving_ = false;
      ctx_->event(inserted_ ? "inserted" : "retracted");
      publish();
    }
  }

  void reset() override {
    start_run();
    ctx_->world().set_local_pose(id_, at(position_));
    publish();
  }

  void diagnostics(DiagnosticValues& out) const override {
    out.emplace_back("inserted", inserted_ ? "true" : "false");
    out.emplace_back("moving", moving_ ? "true" : "false");
  }

  double read_io(const std::string& point) const override {
    return point == "insert" ? inserted_ : inserted_ && !moving_;  // inserted: in and at rest
  }
  std::string write_io(const std::string&, double value) override {
    if ((value != 0) != inserted_) insert(value != 0);  // a level: acts when it changes
    return "";
  }

 private:
  void start_run() {
    inserted_ = ctx_->params().get_bool("inserted");
    position_ = inserted_ ? 0 : travel_;
    moving_ = false;
  }
  // Its pose `lift` metres above the inserted one, along the device's z.
  Pose at(double lift) const { return Pose(base_.p + base_.q * Vec3(0, 0, lift), base_.q); }
  void publish() {
    if (!pub_) return;
    std_msgs::Bool b;
    b.data = inserted_ && !moving_;
    pub_.publish(b);
  }

  DeviceContext* ctx_ = nullptr;
  Pose base_;
  EntityId id_ = kNoEntity;
  double travel_ = 0.06, speed_ = 0.2, position_ = 0;
  bool inserted_ = false, moving_ = false;
  ros::Publisher pub_;
  ros::ServiceServer srv_;
};

}  // namespace

EMULATOR_REGISTER_DEVICES(registry) {
  {
    auto t = emu::DeviceType::of<Feeder>("feeder");
    t.doc =
        "vibrating feeder: a friction plate between inclined low-friction sides, toggling between two close poses; "
        "/<name>/enable (SetBool), /<name>/set_amplitude (Float64)";
    t.params = {
        emu::ParamSpec{"length", ParamType::Double, "1.2",
                       "m along the feed (the device frame's x; its origin: the plate's top at the feed end)"}
            .above_zero(100),
        emu::ParamSpec{"width", ParamType::Double, "0.2", "m"}.above_zero(100),
        emu::ParamSpec{"thickness", ParamType::Double, "0.01", "m"}.above_zero(10),
        emu::ParamSpec{"friction", ParamType::Double, "0.8", "of the plate"}.in(0, 100),
        emu::ParamSpec{"side_angle_deg", ParamType::Double, "45", "side plates' lean outwards from the vertical"}.in(
            -89, 89),
        emu::ParamSpec{"side_length", ParamType::Double, "0.06", "m along the slope"}.above_zero(100),
        emu::ParamSpec{"side_friction", ParamType::Double, "0.1", "of the side plates and walls"}.in(0, 100),
        emu::ParamSpec{"wall_height", ParamType::Double, "0.06", "m, the end walls"}.above_zero(100),
        {"end_wall", ParamType::Bool, "false", "close the far end too (otherwise parts fall off it)"},
        {"walls", ParamType::Bool, "true", "false: the plate alone (the scene gives the walls)"},
        emu::ParamSpec{"direction", ParamType::Vec3, "[0.9063, 0, 0.4226]",
                       "vibration direction in the plate's frame (25 degrees up the feed)"}
            .in(-1e3, 1e3),
        emu::ParamSpec{"amplitude", ParamType::Double, "0.001", "m between the two poses"}.in(0, 1),
        emu::ParamSpec{"frequency", ParamType::Double, "0",
                       "Hz of a full period (0: half the frame rate, toggling every frame)"}
            .in(0, 10000),
        emu::ParamSpec{"pattern", ParamType::String, "triangle", "triangle (constant speed between the poses) or sine"}
            .one_of({"triangle", "sine"}),
        {"enabled", ParamType::Bool, "true", "vibrating at start"},
        emu::ParamSpec{"start_after", ParamType::Double, "0",
                       "s of run time (from the start or a reset) before it starts (parts settle first)"}
            .in(0, 1e6),
    };
    t.faults = {{"stopped", "its drive fails: the plate stands still, though enabled and commanded as before", {}}};
    t.io_points = {{"enable", emu::IoType::Bool, emu::IoDirection::In, "1: vibrate, 0: stand still"}};
    registry.add(std::move(t));
  }
  {
    auto t = emu::DeviceType::of<Barrier>("feeder_barrier");
    t.doc = "a thin plate that slides down into a feeder's flow on /<name>/insert (SetBool); /<name>/inserted (Bool)";
    t.params = {
        emu::ParamSpec{"size", ParamType::Vec3, "[0.004, 0.2, 0.05]", "m: thickness along the feed, width, height"}
            .above_zero(100),
        emu::ParamSpec{"travel", ParamType::Double, "0.06", "m it rises when out"}.above_zero(100),
        emu::ParamSpec{"speed", ParamType::Double, "0.2", "m/s sliding"}.above_zero(100),
        emu::ParamSpec{"friction", ParamType::Double, "0.1", "of the barrier (low: parts slide along it)"}.in(0, 100),
        {"inserted", ParamType::Bool, "false", "in at start"},
    };
    t.io_points = {
        {"insert", emu::IoType::Bool, emu::IoDirection::In, "1: slide into the flow, 0: rise out of it"},
        {"inserted", emu::IoType::Bool, emu::IoDirection::Out, "in the flow and at rest"},
    };
    registry.add(std::move(t));
  }
}
