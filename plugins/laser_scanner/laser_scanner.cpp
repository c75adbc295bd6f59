// laser_scanner: a 2D safety/navigation laser scanner mounted on any entity (see README.md).
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>

#include <set>

#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/world.hpp"
#include "scan.hpp"

namespace laser_scanner {
namespace {

using namespace emu;

class LaserScanner final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const Params& p = ctx.params();
    spec_.fov = p.get_double("fov");
    spec_.beams = int(p.get_int("beams"));
    spec_.range_min = p.get_double("range_min");
    spec_.range_max = p.get_double("range_max");
    spec_.noise_sigma = p.get_double("noise_sigma");
    spec_.dropout = p.get_double("dropout");
    if (spec_.range_min >= spec_.range_max)
      throw p.invalid("range_min", "must be below range_max (" + std::to_string(spec_.range_max) + ")");
    World& w = ctx.world();
    // Its own frame, on /tf under what it is mounted on: the device's `parent` (an entity of the
    // scene), or `mount` (any entity, also one a device made, such as an AGV's body; its pose
    // is then relative to that entity).
    EntitySpec f;
    f.name = ctx.name();
    const std::string guards = p.get_string("guards");
    const std::string mount = p.get_string("mount").empty() ? guards : p.get_string("mount");
    if (!mount.empty() && !ctx.parent().empty())
      throw p.invalid("mount", "give `parent` or `mount`, not both (parent is '" + ctx.parent() + "')");
    f.parent = mount.empty() ? ctx.parent() : mount;
    const Entity* parent = f.parent.empty() ? nullptr : w.find(f.parent);
    if (!mount.empty() && !parent)
      throw p.invalid("mount", "no entity '" + mount +
                                   "' (an entity a device makes exists once that device is configured: declare it "
                                   "before this one)");
    f.body = parent && !parent->static_chain ? BodyType::Kinematic : BodyType::Static;
    if (!mount.empty())
      f.pose = ctx.pose();  // with no `parent`, the device's pose is given relative to the mount
    else
      f.pose = parent ? w.world_pose(parent->id).inverse() * ctx.pose() : ctx.pose();
    frame_ = w.add(f);
    mount_ = parent ? parent->id : kNoEntity;
    for (const auto& n : p.get_strings("ignore")) {
      const EntityId id = w.id_of(n);
      if (id == kNoEntity) throw p.invalid("ignore", "no entity '" + n + "' in the scene");
      ignore_.insert(id);
    }
    ignore_mount_ = p.get_bool("ignore_mount");
    protective_ = field_of(p, "protective_field");
    warning_ = field_of(p, "warning_field");
    growth_ = p.get_double("field_growth");
    if (!guards.empty()) guard(ctx, guards, p.get_double("warning_speed"));
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) pub_ = nh->advertise<sensor_msgs::LaserScan>("scan", 2);
  }

  void post_step(const StepInfo& info) override {
    last_ = sweep(
        ctx_->world(), ctx_->world().world_pose(frame_), spec_, [this](EntityId id) { return ignored(id); },
        ctx_->rng());
    ++scans_;
    if (safety_) {
      const double grow = growth_ * std::max(0.0, speed_->read());
      safety_->write(field_state(last_, spec_, protective_, warning_, grow), ctx_->name());
    }
    if (!pub_) return;
    sensor_msgs::LaserScan m;
    m.header.stamp = ros::Time(info.sim_time);
    m.header.frame_id = ctx_->name();
    m.angle_min = float(spec_.angle_min());
    m.angle_max = float(spec_.angle_min() + (spec_.beams - 1) * spec_.angle_increment());
    m.angle_increment = float(spec_.angle_increment());
    m.scan_time = float(info.dt);
    m.time_increment = spec_.beams > 1 ? float(info.dt / spec_.beams) : 0.f;
    m.range_min = float(spec_.range_min);
    m.range_max = float(spec_.range_max);
    m.ranges = last_;
    pub_.publish(m);
  }

  void reset() override {
    last_.clear();
    scans_ = 0;
  }

  void diagnostics(DiagnosticValues& out) const override {
    out.emplace_back("scans", std::to_string(scans_));
    out.emplace_back("beams", std::to_string(spec_.beams));
  }

  const std::vector<float>& last_scan() const { return last_; }  // for tests

 private:
  static Field field_of(const Params& p, const std::string& key) {
    const auto& v = p.get_list(key);
    if (v.empty()) return {};
    if (v.size() != 2) throw p.invalid(key, "must be [length, width] (m), or [] for none");
    return {v[0], v[1]};
  }

  // Wired to the AGV's safety inputs, as a safety scanner is to its drive.
  void guard(DeviceContext& ctx, const std::string& agv, double warning_speed) {
    std::string why;
    safety_ = ctx.io_port(agv, "safety", why);
    emu::IoPort* cap = safety_ ? ctx.io_port(agv, "safety_speed", why) : nullptr;
    speed_ = cap ? ctx.io_port(agv, "speed_actual", why) : nullptr;
    if (!speed_) throw ctx.params().invalid("guards", why);
    if (protective_.length <= 0 && warning_.length <= 0)
      throw ctx.params().invalid("guards", "guarding an AGV needs a protective_field or a warning_field");
    if (const std::string refused = cap->write(warning_speed, ctx.name()); !refused.empty())
      throw ctx.params().invalid("warning_speed", refused);
  }

  // Its own vehicle and what rides on it, and the entities it was told to ignore.
  bool ignored(EntityId id) const {
    if (ignore_.count(id)) return true;
    return ignore_mount_ && mount_ != kNoEntity && ctx_->world().is_within(id, mount_);
  }

  DeviceContext* ctx_ = nullptr;
  ScanSpec spec_;
  EntityId frame_ = kNoEntity, mount_ = kNoEntity;
  std::set<EntityId> ignore_;
  bool ignore_mount_ = true;
  Field protective_, warning_;
  double growth_ = 0;
  emu::IoPort* safety_ = nullptr;  // the guarded AGV's safety inputs, and its speed
  emu::IoPort* speed_ = nullptr;
  std::vector<float> last_;
  std::uint64_t scans_ = 0;
  ros::Publisher pub_;
};

}  // namespace
}  // namespace laser_scanner

using emu::ParamType;

EMULATOR_REGISTER_DEVICES(registry) {
  auto t = emu::DeviceType::of<laser_scanner::LaserScanner>("laser_scanner");
  t.doc =
      "2D laser scanner on any entity: sensor_msgs/LaserScan on /<name>/scan in its own frame, at the device's rate";
  t.params = {
      emu::ParamSpec{"fov", ParamType::Double, "4.71238898", "rad, centred on the frame's +x (270 degrees)"}.above_zero(
          6.2831853),
      emu::ParamSpec{"beams", ParamType::Int, "541", "beams across the field of view"}.in(1, 10000),
      emu::ParamSpec{"range_min", ParamType::Double, "0.05", "m: nearer returns are -inf (REP 117)"}.in(0, 1000),
      emu::ParamSpec{"range_max", ParamType::Double, "20", "m: no return within it is +inf"}.above_zero(1000),
      emu::ParamSpec{"noise_sigma", ParamType::Double, "0", "m, Gaussian on each return (seeded)"}.in(0, 10),
      emu::ParamSpec{"dropout", ParamType::Double, "0", "share of beams that return nothing (+inf), seeded"}.in(0, 1),
      {"ignore", ParamType::StringList, "[]", "entities it does not see (e.g. a fixture in front of it)"},
      {"mount", ParamType::String, "''",
       "entity it is mounted on, also one a device makes (an AGV's body): its pose is then relative to it"},
      {"ignore_mount", ParamType::Bool, "true", "it does not see what it is mounted on, nor what rides on that"},
      emu::ParamSpec{"guards", ParamType::String, "''",
                     "the AGV whose drive its fields slow and stop (mounted on it unless `mount` says otherwise)"}
          .names_device("agv"),
      emu::ParamSpec{"protective_field", ParamType::DoubleList, "[]",
                     "[length, width] m ahead of it: something there stops the guarded AGV"}
          .in(0, 100),
      emu::ParamSpec{"warning_field", ParamType::DoubleList, "[]",
                     "[length, width] m ahead of it: something there caps the AGV's speed"}
          .in(0, 100),
      emu::ParamSpec{"warning_speed", ParamType::Double, "0.3", "m/s: the cap in the warning field"}.in(0, 100),
      emu::ParamSpec{"field_growth", ParamType::Double, "0",
                     "s: both fields grow by the AGV's speed times this (speed-dependent fields)"}
          .in(0, 100),
  };
  registry.add(std::move(t));
}
