// agv: the low level of an automated guided vehicle (the paper's section 5.2): a velocity
// controller (/<name>/cmd_vel) and a localizer (/<name>/pose, /<name>/odom), with a bumper and
// docking-area detection. Everything above it (planning, following, traffic) runs outside.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/Bool.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <deque>
#include <optional>
#include <random>
#include <set>

#include "drive.hpp"
#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/ros_conversions.hpp"
#include "emulator/workpieces.hpp"
#include "emulator/world.hpp"

namespace agv {
namespace {

using namespace emu;

DriveLimits limits_of(const Params& p) {
  DriveLimits l;
  const Vec3 s = p.get_vec3("max_speed"), a = p.get_vec3("max_accel");
  l.max_speed = {s.x(), s.y(), s.z()};
  l.max_accel = {a.x(), a.y(), a.z()};
  l.cmd_timeout = p.get_double("cmd_timeout");
  l.differential = p.get_string("drive") == "differential";
  return l;
}

class Agv final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const Params& p = ctx.params();
    start_run();
    footprint_ = p.get_vec3("footprint");
    behaviour_ = p.get_string("behaviour") == "circle"   ? Behaviour::Circle
                 : p.get_string("behaviour") == "wander" ? Behaviour::Wander
                                                         : Behaviour::None;
    for (const auto& n : p.get_strings("bumper_ignore")) ignore_.insert(n);
    EntitySpec e;
    e.name = ctx.name();
    e.body = BodyType::Kinematic;
    e.pose = pose();
    // the body clears the floor by a centimetre: the bumper is for obstacles, not the floor
    e.shapes.push_back(Shape::box(footprint_, Pose(Vec3(0, 0, footprint_.z() / 2 + 0.01), Quat::Identity())));
    e.material.friction = 1.0;  // the non-slip top plate
    e.tags["color"] = p.get_string("color");
    e.tags["agv"] = "true";
    body_ = ctx.world().add(e);
    ctx.listen_contacts(body_);
    pose_period_ = 1.0 / p.get_double("pose_rate");
    // read once: parameters are looked up by name, which a frame of 10,000 AGVs notices
    behaviour_speed_ = p.get_double("behaviour_speed");
    dock_tol_ = p.get_double("dock_tolerance");
    dock_ytol_ = p.get_double("dock_yaw_tolerance");
    drift_ = p.get_double("odom_drift");
    yaw_bias_ = p.get_double("odom_yaw_bias");
    if (p.get_bool("noise")) noise_ = true;
    if (ros::NodeHandle* nh = emu::ros_node(ctx); nh && p.get_bool("ros")) {
      cmd_sub_ = nh->subscribe<geometry_msgs::Twist>("cmd_vel", 10,
                                                     [this](const geometry_msgs::Twist::ConstPtr& m) { on_cmd(*m); });
      pose_pub_ = nh->advertise<geometry_msgs::PoseStamped>("pose", 10);
      odom_pub_ = nh->advertise<nav_msgs::Odometry>("odom", 10);
      bumper_pub_ = nh->advertise<std_msgs::Bool>("bumper", 1, true);
      docked_pub_ = nh->advertise<std_msgs::String>("docked", 1, true);
      safety_pub_ = nh->advertise<std_msgs::String>("safety", 1, true);
      tf_pub_ = nh->advertise<tf2_msgs::TFMessage>("/tf", 100);
      localizer_ = p.get_bool("localizer");
      publish_bumper();
      publish_docked();
      publish_safety();
    }
  }

  void pre_step(const StepInfo& info) override {
    now_ = info.sim_time;
    if (behaviour_ != Behaviour::None) behave(info);
    // a pressed bumper holds the drive (a controller must move it away); an internal behaviour
    // backs away from what it hit by itself
    if (!touching_.empty() && now_ >= backoff_until_) drive_->halt();
    if (drive_failed_) drive_->halt();  // commands are taken; the wheels do not turn
    // what a safety scanner's fields say (written to the safety IO points): a warning caps the
    // speed, a protective field stops the drive at once; clear again, it drives on by itself
    if (safety_ == kProtective) drive_->halt();
    if (safety_ == kWarning) drive_->cap(safety_speed_);
    const double ox = x_, oy = y_, oyaw = yaw_;
    drive_->step(now_, info.dt, x_, y_, yaw_);
    if (drive_->timed_out() && !timed_out_logged_ && had_command_) {
      ctx_->event("cmd_timeout", JsonFields().add("after", drive_->limits().cmd_timeout));
      timed_out_logged_ = true;
    }
    if (x_ != ox || y_ != oy || yaw_ != oyaw) {
      ctx_->world().set_local_pose(body_, pose());
      integrate_odometry(info.dt);
    }
  }

  void on_contact(const ContactEvent& e) override {
    if (bumper_ignores(e.other, e.other_name)) return;
    if (e.kind == ContactEvent::Kind::Begin) {
      if (touching_.insert(e.other_name).second && touching_.size() == 1) {
        drive_->halt();
        if (behaviour_ != Behaviour::None) back_away_from(e.other);
        shake_off_load(e.other_name);
        ctx_->event("bumper", JsonFields().add("value", true).add("with", e.other_name));
        publish_bumper();
      }
    } else if (touching_.erase(e.other_name) && touching_.empty()) {
      ctx_->event("bumper", JsonFields().add("value", false).add("with", e.other_name));
      publish_bumper();
    }
  }

  void post_step(const StepInfo& info) override {
    update_docked();
    if (!pose_pub_ || info.sim_time + 1e-9 < next_pose_) return;
    next_pose_ = info.sim_time + pose_period_;
    publish_pose(info.sim_time);
  }

  void reset() override {
    start_run();
    ctx_->world().set_local_pose(body_, pose());
    publish_bumper();
    publish_docked();
    publish_safety();
  }

  double read_io(const std::string& point) const override {
    if (point == "safety") return safety_;
    if (point == "safety_speed") return safety_speed_;
    return std::hypot(drive_->velocity().vx, drive_->velocity().vy);  // speed_actual
  }
  std::string write_io(const std::string& point, double value) override {
    if (point == "safety_speed") {
      safety_speed_ = value;
      return "";
    }
    const int state = int(value);
    if (state == safety_) return "";
    ctx_->event("safety", JsonFields().add("state", kSafetyNames[state]).add("was", kSafetyNames[safety_]));
    safety_ = state;
    publish_safety();
    return "";
  }

  void set_fault(const std::string& fault, bool active, const Params& p) override {
    if (fault == "drive_failure") drive_failed_ = active;
    if (fault == "localizer_dropout") localizer_lost_ = active;
    if (fault == "localizer_offset")
      localizer_bias_ = active ? Vec3(p.get_double("dx"), p.get_double("dy"), p.get_double("dyaw")) : Vec3::Zero();
  }

  void diagnostics(DiagnosticValues& out) const override {
    const auto& v = drive_->velocity();
    out.emplace_back("vx", std::to_string(v.vx));
    out.emplace_back("wz", std::to_string(v.wz));
    out.emplace_back("bumper", touching_.empty() ? "false" : "true");
    out.emplace_back("docked", docked_);
    out.emplace_back("safety", kSafetyNames[safety_]);
    if (!last_error_.empty()) out.emplace_back("last_error", last_error_);
  }

 private:
  // What a run begins with, at configure and at reset: at its scene pose, still, nothing felt.
  void start_run() {
    drive_.emplace(limits_of(ctx_->params()));
    const Pose start = ctx_->pose();
    x_ = start.p.x();
    y_ = start.p.y();
    z_ = start.p.z();
    yaw_ = start.rpy().z();
    odom_ = {x_, y_, yaw_};
    now_ = next_turn_ = wander_wz_ = next_pose_ = backoff_until_ = 0;
    history_.clear();
    touching_.clear();
    docked_.clear();
    last_error_.clear();
    had_command_ = timed_out_logged_ = clamped_logged_ = false;
    safety_ = kClear;
    safety_speed_ = ctx_->params().get_vec3("max_speed").x();
  }

  Pose pose() const { return Pose(Vec3(x_, y_, z_), Quat(Eigen::AngleAxisd(yaw_, Vec3::UnitZ()))); }

  void on_cmd(const geometry_msgs::Twist& m) {
    bool clamped = false;
    const std::string err = drive_->command({m.linear.x, m.linear.y, m.angular.z}, now_, clamped);
    had_command_ = true;
    timed_out_logged_ = false;
    if (!err.empty()) {
      last_error_ = err;
      ctx_->event("bad_command", JsonFields().add("error", err));
      return;
    }
    if (clamped && !clamped_logged_) {
      ctx_->event("clamped", JsonFields().add("vx", m.linear.x).add("vy", m.linear.y).add("wz", m.angular.z));
      clamped_logged_ = true;  // once, not at the command rate
    }
    if (!clamped) clamped_logged_ = false;
  }

  // A collision is a hard stop: what was frozen on the plate is loose again (it may slide or fall).
  void shake_off_load(const std::string& cause) {
    WorkpieceManager& wp = ctx_->workpieces();
    std::vector<std::uint32_t> loose;
    for (const EntityId c : ctx_->world().get(body_)->children)
      if (std::uint32_t id = wp.of_entity(c)) loose.push_back(id);
    for (auto id : loose) {
      wp.unfreeze(id);
      ctx_->event("load_loosened", JsonFields().add("workpiece", long(id)).add("by", cause));
    }
  }

  bool bumper_ignores(EntityId other, const std::string& name) const {
    if (ignore_.count(name)) return true;
    const World& w = ctx_->world();
    for (const Entity* e = w.get(other); e; e = e->parent ? w.get(e->parent) : nullptr)
      if (e->id == body_) return true;  // its own load
    const Entity* o = w.get(other);
    return o && (o->spec.tags.count("workpiece_type") || o->name().rfind("body_pool/", 0) == 0);
  }

  // After a bump an internal behaviour goes the other way from what it hit (back if it was
  // ahead, on if behind) for a second, turning, then wanders on: a fleet keeps moving.
  void back_away_from(EntityId other) {
    const Vec3 d = pose().inverse() * ctx_->world().world_pose(other).p;
    away_ = d.x() > 0 ? -1.0 : 1.0;
    std::uniform_real_distribution<double> u(0.5, 1.0);
    wander_wz_ = (ctx_->rng()() & 1 ? 1 : -1) * u(ctx_->rng()) * behaviour_speed_;
    backoff_until_ = now_ + kBackoff;
    next_turn_ = backoff_until_;
  }

  // Internally controlled AGVs (the paper's section 6.3): no ROS traffic per AGV.
  void behave(const StepInfo& info) {
    const double v = behaviour_speed_;
    bool clamped;
    if (now_ < backoff_until_) {
      drive_->command({away_ * v / 2, 0, wander_wz_}, now_, clamped);
      return;
    }
    if (behaviour_ == Behaviour::Circle) {
      drive_->command({v, 0, v / 2.0}, now_, clamped);  // a 2 m radius
      return;
    }
    if (now_ >= next_turn_) {
      std::uniform_real_distribution<double> u(-1, 1);
      wander_wz_ = u(ctx_->rng()) * v;
      next_turn_ = now_ + 2.0 + 2.0 * (u(ctx_->rng()) + 1);
    }
    drive_->command({v, 0, wander_wz_}, now_, clamped);
    (void)info;
  }

  void integrate_odometry(double dt) {
    // Wheel odometry: what the drive believes it did, with a scale error and a yaw bias.
    const auto& v = drive_->velocity();
    const double scale = 1 + (noise_ ? drift_ : 0.0);
    const double bias = noise_ ? yaw_bias_ : 0.0;
    const double c = std::cos(odom_[2]), s = std::sin(odom_[2]);
    odom_[0] += scale * (c * v.vx - s * v.vy) * dt;
    odom_[1] += scale * (s * v.vx + c * v.vy) * dt;
    odom_[2] = std::remainder(odom_[2] + (v.wz + bias) * dt, 2 * M_PI);
  }

  void publish_pose(double t) {
    // The localizer: the true pose, or with noise and latency when the scene asks for them.
    double px = x_, py = y_, pyaw = yaw_;
    if (noise_) {
      history_.push_back({t, x_, y_, yaw_});
      const double latency = ctx_->params().get_double("latency");
      while (history_.size() > 1 && history_[1][0] <= t - latency) history_.pop_front();
      px = history_.front()[1];
      py = history_.front()[2];
      pyaw = history_.front()[3];
      std::normal_distribution<double> n(0, 1);
      px += n(ctx_->rng()) * ctx_->params().get_double("pos_sigma");
      py += n(ctx_->rng()) * ctx_->params().get_double("pos_sigma");
      pyaw += n(ctx_->rng()) * ctx_->params().get_double("yaw_sigma");
    }
    geometry_msgs::PoseStamped ps;
    ps.header.stamp = ros::Time(t);
    ps.header.frame_id = "world";
    px += localizer_bias_.x();
    py += localizer_bias_.y();
    pyaw += localizer_bias_.z();
    const Pose estimate(Vec3(px, py, z_), Quat(Eigen::AngleAxisd(pyaw, Vec3::UnitZ())));
    ps.pose = to_msg(estimate);
    const bool localized = localizer_ && !localizer_lost_;
    if (localized) pose_pub_.publish(ps);
    nav_msgs::Odometry od;
    od.header = ps.header;
    od.header.frame_id = ctx_->name() + "/odom";
    od.child_frame_id = ctx_->name() + "/base_link";
    const Pose odom(Vec3(odom_[0], odom_[1], z_), Quat(Eigen::AngleAxisd(odom_[2], Vec3::UnitZ())));
    od.pose.pose = to_msg(odom);
    const auto& v = drive_->velocity();
    od.twist.twist.linear.x = v.vx;
    od.twist.twist.linear.y = v.vy;
    od.twist.twist.angular.z = v.wz;
    odom_pub_.publish(od);
    // REP 105: odom -> base_link from the odometry, and map -> odom from the localizer's
    // estimate, so that map -> base_link is where the AGV believes it is (the true body is
    // world -> <name>; the ROS bridge puts map on the world, identity). Without a localizer a
    // controller publishes map -> odom itself, from what it fuses.
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(transform(t, od.header.frame_id, od.child_frame_id, odom));
    if (localized) tf.transforms.push_back(transform(t, "map", od.header.frame_id, estimate * odom.inverse()));
    tf_pub_.publish(tf);
  }

  static geometry_msgs::TransformStamped transform(double t, const std::string& parent, const std::string& child,
                                                   const Pose& p) {
    geometry_msgs::TransformStamped m;
    m.header.stamp = ros::Time(t);
    m.header.frame_id = parent;
    m.child_frame_id = child;
    m.transform.translation.x = p.p.x(), m.transform.translation.y = p.p.y(), m.transform.translation.z = p.p.z();
    m.transform.rotation.x = p.q.x(), m.transform.rotation.y = p.q.y(), m.transform.rotation.z = p.q.z();
    m.transform.rotation.w = p.q.w();
    return m;
  }

  void update_docked() {
    const auto& v = drive_->velocity();
    std::string now;
    if (std::abs(v.vx) + std::abs(v.vy) + std::abs(v.wz) < 1e-6) {
      const double tol = dock_tol_, ytol = dock_ytol_;
      for (const Region& r : ctx_->world().regions()) {
        const Vec3 d = r.pose.inverse() * Vec3(x_, y_, r.pose.p.z());
        if (std::abs(d.x()) > tol || std::abs(d.y()) > tol) continue;
        const double dyaw = std::remainder(yaw_ - r.pose.rpy().z(), M_PI);  // either way round
        if (std::abs(dyaw) <= ytol) {
          now = r.name;
          break;
        }
      }
    }
    if (now != docked_) {
      docked_ = now;
      ctx_->event("docked", JsonFields().add("region", docked_));
      publish_docked();
    }
  }

  void publish_bumper() {
    if (!bumper_pub_) return;
    std_msgs::Bool m;
    m.data = !touching_.empty();
    bumper_pub_.publish(m);
  }
  void publish_safety() {
    if (!safety_pub_) return;
    std_msgs::String m;
    m.data = kSafetyNames[safety_];
    safety_pub_.publish(m);
  }

  void publish_docked() {
    if (!docked_pub_) return;
    std_msgs::String m;
    m.data = docked_;
    docked_pub_.publish(m);
  }

  static constexpr int kClear = 0, kWarning = 1, kProtective = 2;
  static constexpr const char* kSafetyNames[] = {"clear", "warning", "protective"};
  int safety_ = kClear;
  double safety_speed_ = 0;  // m/s while in a warning field

  DeviceContext* ctx_ = nullptr;
  std::optional<Drive> drive_;  // in the device, not apart: 10,000 AGVs read it every frame
  EntityId body_ = kNoEntity;
  Vec3 footprint_;
  double x_ = 0, y_ = 0, z_ = 0, yaw_ = 0, now_ = 0;
  std::array<double, 3> odom_{};
  enum class Behaviour { None, Circle, Wander } behaviour_ = Behaviour::None;
  static constexpr double kBackoff = 1.0;  // s an internal behaviour backs away after a bump
  double next_turn_ = 0, wander_wz_ = 0, backoff_until_ = 0, away_ = -1;
  bool noise_ = false;
  double behaviour_speed_ = 0.5, dock_tol_ = 0.05, dock_ytol_ = 0.05, drift_ = 0, yaw_bias_ = 0;
  std::deque<std::array<double, 4>> history_;
  double pose_period_ = 0.05, next_pose_ = 0;
  std::set<std::string> touching_, ignore_;
  std::string docked_, last_error_;
  bool had_command_ = false, timed_out_logged_ = false, clamped_logged_ = false;
  bool drive_failed_ = false, localizer_lost_ = false;  // faults
  Vec3 localizer_bias_ = Vec3::Zero();                  // x, y (m), yaw (rad)
  ros::Subscriber cmd_sub_;
  ros::Publisher pose_pub_, odom_pub_, bumper_pub_, docked_pub_, safety_pub_, tf_pub_;
  bool localizer_ = true;
};

}  // namespace
}  // namespace agv

EMULATOR_REGISTER_DEVICES(registry) {
  using emu::ParamType;
  {
    auto t = emu::DeviceType::of<agv::Agv>("agv");
    t.doc =
        "AGV low level: /<name>/cmd_vel (Twist, watchdog), /<name>/pose, /<name>/odom, /<name>/bumper, /<name>/docked";
    t.params = {
        emu::ParamSpec{"footprint", ParamType::Vec3, "[0.9, 0.6, 0.3]",
                       "length, width, height of the body (m); its top is the plate"}
            .in(0.01, 100),
        emu::ParamSpec{"drive", ParamType::String, "omni", "omni (vx, vy, wz) or differential (vy is ignored)"}.one_of(
            {"omni", "differential"}),
        emu::ParamSpec{"max_speed", ParamType::Vec3, "[1.0, 0.5, 1.0]", "limits of vx, vy (m/s) and wz (rad/s)"}
            .above_zero(100),
        emu::ParamSpec{"max_accel", ParamType::Vec3, "[0.5, 0.5, 1.0]", "limits of their rates of change"}.above_zero(
            1000),
        emu::ParamSpec{"cmd_timeout", ParamType::Double, "0.5", "s without a cmd_vel: the drive stops"}.above_zero(60),
        emu::ParamSpec{"pose_rate", ParamType::Double, "20", "Hz of /<name>/pose and /<name>/odom"}.above_zero(1000),
        {"noise", ParamType::Bool, "false", "localization noise and latency, odometry drift (seeded)"},
        {"localizer", ParamType::Bool, "true",
         "false: no /<name>/pose and no map -> <name>/odom: a controller localizes from odometry and a tracker"},
        emu::ParamSpec{"pos_sigma", ParamType::Double, "0.005", "m, localization noise (with noise)"}.in(0, 10),
        emu::ParamSpec{"yaw_sigma", ParamType::Double, "0.003", "rad, localization noise (with noise)"}.in(0, 3.2),
        emu::ParamSpec{"latency", ParamType::Double, "0.05", "s, localization latency (with noise)"}.in(0, 10),
        emu::ParamSpec{"odom_drift", ParamType::Double, "0.01", "odometry scale error (with noise)"}.in(-0.5, 0.5),
        emu::ParamSpec{"odom_yaw_bias", ParamType::Double, "0.002", "rad/s odometry yaw drift (with noise)"}.in(-1, 1),
        emu::ParamSpec{"dock_tolerance", ParamType::Double, "0.05", "m from a region's centre that counts as docked"}
            .above_zero(10),
        emu::ParamSpec{"dock_yaw_tolerance", ParamType::Double, "0.05", "rad from a region's axis (either way round)"}
            .above_zero(3.2),
        emu::ParamSpec{"behaviour", ParamType::String, "none",
                       "none, circle or wander: internal control, for fleets without ROS traffic (after a bump it "
                       "backs away for 1 s, turning)"}
            .one_of({"none", "circle", "wander"}),
        emu::ParamSpec{"behaviour_speed", ParamType::Double, "0.5", "m/s of the internal behaviour"}.in(0, 100),
        {"ros", ParamType::Bool, "true", "false: no ROS interfaces (internally controlled fleets)"},
        {"bumper_ignore", ParamType::StringList, "[]", "entities the bumper does not feel"},
        {"color", ParamType::String, "yellow", "for pictures"},
    };
    t.faults = {
        {"drive_failure", "commands are accepted, the AGV does not move (odometry and pose say so)", {}},
        {"localizer_dropout", "no /<name>/pose messages (odometry goes on)", {}},
        {"localizer_offset",
         "/<name>/pose is off by a bias",
         {emu::ParamSpec{"dx", ParamType::Double, "0.1", "m, in the world's x"}.in(-100, 100),
          emu::ParamSpec{"dy", ParamType::Double, "0", "m, in the world's y"}.in(-100, 100),
          emu::ParamSpec{"dyaw", ParamType::Double, "0", "rad"}.in(-3.2, 3.2)}},
    };
    t.io_points = {
        emu::IoPointSpec{"safety", emu::IoType::Int, emu::IoDirection::In,
                         "0 clear, 1 warning (speed capped), 2 protective (the drive stops): a safety scanner's word"}
            .in(0, 2),
        emu::IoPointSpec{"safety_speed", emu::IoType::Float, emu::IoDirection::In, "m/s: the cap while warning"}.in(
            0, 100),
        {"speed_actual", emu::IoType::Float, emu::IoDirection::Out, "m/s: the drive's linear speed now"},
    };
    registry.add(std::move(t));
  }
}
