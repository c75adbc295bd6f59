// agv_tracker: the paper's external localization (section 5.2), a ceiling camera that tracks the
// AGVs' LEDs and reports their poses with its noise, latency, calibration error, and the AGVs it
// cannot see (out of its view, or hidden behind something). See README.md.
#include <emulator_msgs/TrackedPoses.h>
#include <ros/ros.h>

#include <cmath>

#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/ros_conversions.hpp"
#include "emulator/world.hpp"
#include "sighting.hpp"

namespace agv_tracker {
namespace {

using namespace emu;

class AgvTracker final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const Params& p = ctx.params();
    const auto& fov = p.get_list("fov");
    if (fov.size() != 2) throw p.invalid("fov", "must be [across x, across y] (rad)");
    camera_.fov_x = fov[0], camera_.fov_y = fov[1];
    camera_.range = p.get_double("range");
    camera_.pose = ctx.pose();
    const auto& cal = p.get_list("calibration");
    if (cal.size() != 3) throw p.invalid("calibration", "must be [dx, dy, dyaw] (m, m, rad)");
    calibration_ = {cal[0], cal[1], cal[2]};
    noise_ = {p.get_double("pos_sigma"), p.get_double("yaw_sigma"), p.get_double("dropout")};
    latency_ = p.get_double("latency");
    // the floor under the camera's centre: what a calibration error turns about
    nadir_ = camera_.pose.p;
    World& w = ctx.world();
    std::vector<std::string> names = p.get_strings("agvs");
    if (names.empty())
      w.for_each([&names](const Entity& e) {
        if (e.spec.tags.count("agv")) names.push_back(e.name());
      });
    for (const std::string& n : names) {
      const Entity* e = w.find(n);
      if (!e || !e->spec.tags.count("agv"))
        throw p.invalid("agvs", "no AGV '" + n +
                                    "' (an AGV's body exists once its device is configured: declare "
                                    "the AGVs before the tracker)");
      tracked_.push_back({n, e->id, marker_height(*e)});
    }
    if (tracked_.empty()) throw p.invalid("agvs", "no AGV to track: declare the AGVs before the tracker");
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) pub_ = nh->advertise<emulator_msgs::TrackedPoses>("poses", 10);
  }

  // A picture each call (the device's rate); each goes out `latency` later, stamped when taken.
  void post_step(const StepInfo& info) override {
    take_picture(info.sim_time);
    for (const Picture& pic : outbox_.out(info.sim_time)) publish(pic);
  }

  void reset() override {
    outbox_.clear();
    pictures_ = sighted_ = hidden_ = out_of_view_ = 0;
  }

  void diagnostics(DiagnosticValues& out) const override {
    out.emplace_back("pictures", std::to_string(pictures_));
    out.emplace_back("sighted", std::to_string(sighted_));
    out.emplace_back("hidden", std::to_string(hidden_));
    out.emplace_back("out_of_view", std::to_string(out_of_view_));
  }

 private:
  struct Tracked {
    std::string name;
    EntityId body;
    double marker;  // height of its LEDs above its frame: the top of its body
  };

  static double marker_height(const Entity& e) {
    double top = 0;
    for (const Shape& s : e.spec.shapes)
      top = std::max(top, s.offset.p.z() + (s.kind == Shape::Kind::Box ? s.size.z() / 2 : 0.0));
    return top;
  }

  void take_picture(double now) {
    World& w = ctx_->world();
    std::vector<Sighting> truth;
    std::vector<Vec3> origins, dirs;
    std::vector<const Tracked*> candidates;
    std::vector<Pose> bodies;
    for (const Tracked& t : tracked_) {
      const Pose& body = w.world_pose(t.body);
      const Vec3 marker = body * Vec3(0, 0, t.marker);
      if (!camera_.sees(marker)) {
        ++out_of_view_;
        continue;
      }
      origins.push_back(camera_.pose.p);
      dirs.push_back(marker - camera_.pose.p);
      candidates.push_back(&t);
      bodies.push_back(body);
    }
    // a ray to each AGV's LEDs: what it meets first, if not that AGV or what rides on it, hides it
    const auto hits = candidates.empty() ? std::vector<std::optional<RayHit>>() : w.raycast_batch(origins, dirs, 1e4);
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const Tracked& t = *candidates[i];
      const double to_marker = dirs[i].norm();
      if (hits[i] && hits[i]->distance < to_marker - 1e-3 && !w.is_within(hits[i]->entity, t.body)) {
        ++hidden_;
        continue;
      }
      const Pose& body = bodies[i];
      const Vec3 x = body.q * Vec3::UnitX();
      truth.push_back({t.name, {body.p.x(), body.p.y(), std::atan2(x.y(), x.x())}});
    }
    Picture pic;
    pic.taken = now;
    pic.due = now + latency_;
    pic.seen = report(truth, calibration_, nadir_, noise_, ctx_->rng());
    sighted_ += pic.seen.size();
    ++pictures_;
    outbox_.add(std::move(pic));
  }

  void publish(const Picture& pic) {
    if (!pub_) return;
    emulator_msgs::TrackedPoses m;
    m.header.stamp = ros::Time(pic.taken);
    m.header.frame_id = "world";
    const double pv = noise_.pos_sigma * noise_.pos_sigma, yv = noise_.yaw_sigma * noise_.yaw_sigma;
    for (const Sighting& s : pic.seen) {
      emulator_msgs::TrackedPose t;
      t.agv = s.agv;
      t.pose.pose = to_msg(Pose(Vec3(s.pose.x, s.pose.y, 0), Quat(Eigen::AngleAxisd(s.pose.yaw, Vec3::UnitZ()))));
      // x, y and yaw as the tracker knows them; z, roll and pitch it does not measure
      const double unknown = 1e6;
      t.pose.covariance = {pv, 0, 0, 0,       0, 0, 0, pv, 0, 0, 0,       0, 0, 0, unknown, 0, 0, 0,
                           0,  0, 0, unknown, 0, 0, 0, 0,  0, 0, unknown, 0, 0, 0, 0,       0, 0, yv};
      m.poses.push_back(t);
    }
    pub_.publish(m);
  }

  DeviceContext* ctx_ = nullptr;
  Camera camera_;
  Calibration calibration_;
  Noise noise_;
  double latency_ = 0;
  Vec3 nadir_ = Vec3::Zero();
  std::vector<Tracked> tracked_;
  Outbox outbox_;
  std::uint64_t pictures_ = 0, sighted_ = 0, hidden_ = 0, out_of_view_ = 0;
  ros::Publisher pub_;
};

}  // namespace
}  // namespace agv_tracker

using emu::ParamType;

EMULATOR_REGISTER_DEVICES(registry) {
  auto t = emu::DeviceType::of<agv_tracker::AgvTracker>("agv_tracker");
  t.doc =
      "a ceiling camera tracking AGVs (the paper's LED localization): /<name>/poses (emulator_msgs/TrackedPoses) "
      "at the device's rate, with noise, latency, dropouts, occlusion and a calibration error";
  t.params = {
      emu::ParamSpec{"fov", ParamType::DoubleList, "[1.2, 0.9]",
                     "rad: full view angles across the camera's x and y (it looks along its -z)"}
          .above_zero(3.1),
      emu::ParamSpec{"range", ParamType::Double, "20", "m along its axis it sees"}.above_zero(1000),
      {"agvs", ParamType::StringList, "[]", "the AGVs it tracks ([]: every AGV declared before it)"},
      emu::ParamSpec{"pos_sigma", ParamType::Double, "0.01", "m, Gaussian on each position (seeded)"}.in(0, 10),
      emu::ParamSpec{"yaw_sigma", ParamType::Double, "0.01", "rad, Gaussian on each heading (seeded)"}.in(0, 3.2),
      emu::ParamSpec{"latency", ParamType::Double, "0.1", "s from taking a picture to its message"}.in(0, 10),
      emu::ParamSpec{"dropout", ParamType::Double, "0", "share of sightings lost (seeded)"}.in(0, 1),
      emu::ParamSpec{"calibration", ParamType::DoubleList, "[0, 0, 0]",
                     "[dx, dy, dyaw]: its calibration error, the picture shifted (m) and turned (rad) about its nadir"}
          .in(-100, 100),
  };
  registry.add(std::move(t));
}
