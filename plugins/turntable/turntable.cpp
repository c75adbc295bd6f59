// turntable: a table with two opposing boxes that turns 180 degrees on command. One box stands
// under the CNC outlet (+x of the device frame), the other serves the robot (-x). Workpieces
// frozen in a box are its children, so they turn with it.
#include <emulator_msgs/TurntableState.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <cmath>

#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/world.hpp"

namespace {

using namespace emu;

class Turntable final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const Params& p = ctx.params();
    speed_ = p.get_double("speed");
    const Vec3 inner = p.get_vec3("box_size");
    const double wall = p.get_double("wall");
    const double r = p.get_double("radius");
    World& w = ctx.world();
    base_ = ctx.pose();
    EntitySpec table;
    table.name = ctx.name();
    table.body = BodyType::Kinematic;
    table.pose = base_;
    table.shapes.push_back(
        Shape::cylinder(p.get_double("table_radius"), 0.04, Pose(Vec3(0, 0, -0.02), Quat::Identity())));
    table.tags["color"] = "grey";
    table_ = w.add(table);
    for (int side = 0; side < 2; ++side) {
      EntitySpec box;
      box.name = ctx.name() + (side == 0 ? "/box_a" : "/box_b");
      box.parent = ctx.name();
      box.body = BodyType::Static;  // static on the table: it turns with it
      box.pose = Pose(Vec3(side == 0 ? r : -r, 0, 0), Quat::Identity());
      box.tags["color"] = side == 0 ? "orange" : "yellow";
      box.material.friction = p.get_double("friction");
      const double hx = inner.x() / 2 + wall / 2, hy = inner.y() / 2 + wall / 2, h = inner.z();
      box.shapes.push_back(Shape::box(Vec3(inner.x() + 2 * wall, inner.y() + 2 * wall, wall),
                                      Pose(Vec3(0, 0, wall / 2), Quat::Identity())));
      for (int s : {-1, 1}) {
        box.shapes.push_back(
            Shape::box(Vec3(wall, inner.y() + 2 * wall, h), Pose(Vec3(s * hx, 0, wall + h / 2), Quat::Identity())));
        box.shapes.push_back(
            Shape::box(Vec3(inner.x(), wall, h), Pose(Vec3(0, s * hy, wall + h / 2), Quat::Identity())));
      }
      boxes_[side] = box.name;
      w.add(box);
    }
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) {
      pub_ = nh->advertise<emulator_msgs::TurntableState>("state", 1, true);
      srv_ = nh->advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
          "rotate", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& r) {
            r.success = rotate(r.message);
            return true;
          });
      publish();
    }
  }

  // Starts a half turn; false (with why) while turning.
  bool rotate(std::string& message) {
    message = start_turn();
    if (!message.empty()) {
      ctx_->event("bad_command", JsonFields().add("command", "rotate").add("error", message));
      return false;
    }
    message = "turning 180 degrees";
    return true;
  }
  // The one way a turn starts, from ROS or from IO: "" when it starts, else why not.
  std::string start_turn() {
    if (turning_)
      return "already turning (" + std::to_string(int(std::round((target_ - angle_) * 180 / M_PI))) + " degrees to go)";
    turning_ = true;
    target_ = angle_ + M_PI;
    ctx_->event("rotate_start", JsonFields().add("from", angle_).add("to", target_));
    publish();
    return "";
  }

  double read_io(const std::string& point) const override { return point == "rotate" ? rotate_in_ : !turning_; }
  std::string write_io(const std::string&, double value) override {
    const bool rising = value != 0 && !rotate_in_;  // a half turn on the rising edge
    rotate_in_ = value != 0;
    return rising ? start_turn() : "";
  }

  void pre_step(const StepInfo& info) override {
    if (!turning_) return;
    angle_ = std::min(target_, angle_ + speed_ * info.dt);
    if (angle_ >= target_ - 1e-12) {
      angle_ = target_;
      turning_ = false;
      ++turns_;
      ctx_->event("rotate_done",
                  JsonFields().add("angle", angle_).add("box_at_cnc", box_at(0)).add("box_at_robot", box_at(1)));
      publish();
    }
    ctx_->world().set_local_pose(table_, base_ * Pose(Vec3::Zero(), Quat(Eigen::AngleAxisd(angle_, Vec3::UnitZ()))));
  }

  void reset() override {
    angle_ = target_ = 0;
    turning_ = false;
    rotate_in_ = false;
    turns_ = 0;
    ctx_->world().set_local_pose(table_, base_);
    publish();
  }

  void diagnostics(DiagnosticValues& out) const override {
    out.emplace_back("turning", turning_ ? "true" : "false");
    out.emplace_back("box_at_cnc", box_at(0));
  }

 private:
  // The box at the CNC side (0) or the robot side (1) now.
  std::string box_at(int side) const { return boxes_[(turns_ + side) % 2]; }
  void publish() {
    if (!pub_) return;
    emulator_msgs::TurntableState m;
    m.turning = turning_;
    m.angle = angle_;
    m.turns = turns_;
    m.box_at_cnc = box_at(0);
    m.box_at_robot = box_at(1);
    pub_.publish(m);
  }

  DeviceContext* ctx_ = nullptr;
  EntityId table_ = kNoEntity;
  Pose base_;
  std::string boxes_[2];
  double speed_ = 1.0, angle_ = 0, target_ = 0;
  bool turning_ = false;
  bool rotate_in_ = false;  // the rotate IO input's level
  unsigned turns_ = 0;
  ros::Publisher pub_;
  ros::ServiceServer srv_;
};

}  // namespace

EMULATOR_REGISTER_DEVICES(registry) {
  auto t = emu::DeviceType::of<Turntable>("turntable");
  t.doc = "table with two opposing boxes; /<name>/rotate (Trigger: 180 degrees, refused while turning), /<name>/state";
  t.params = {
      emu::ParamSpec{"speed", ParamType::Double, "1.0", "rad/s while turning"}.above_zero(100),
      emu::ParamSpec{"radius", ParamType::Double, "0.35",
                     "m from the axis to each box's centre (box A at +x: the CNC side)"}
          .above_zero(100),
      emu::ParamSpec{"box_size", ParamType::Vec3, "[0.3, 0.3, 0.15]", "inside of a box (m)"}.above_zero(100),
      emu::ParamSpec{"wall", ParamType::Double, "0.01", "wall thickness (m)"}.above_zero(10),
      emu::ParamSpec{"table_radius", ParamType::Double, "0.6", "m"}.above_zero(100),
      emu::ParamSpec{"friction", ParamType::Double, "0.7", "of the boxes"}.in(0, 100),
  };
  t.io_points = {
      {"rotate", emu::IoType::Bool, emu::IoDirection::In, "a rising edge starts a half turn"},
      {"in_position", emu::IoType::Bool, emu::IoDirection::Out, "at rest (not turning)"},
  };
  registry.add(std::move(t));
}
