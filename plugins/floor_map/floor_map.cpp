// floor_map: what a plant's map server would offer its AGVs: the static obstacles at AGV height
// as an occupancy grid (/floor_map, nav_msgs/OccupancyGrid, latched) and the named regions
// (/floor_regions, emulator_msgs/RegionArray, latched). Planners read these, not the scene file.
#include <emulator_msgs/RegionArray.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>

#include <cmath>

#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/ros_conversions.hpp"
#include "emulator/world.hpp"

namespace {

using namespace emu;

// The world-frame bounding box of a shape (conservative for rotated shapes).
void shape_bounds(const Pose& entity, const Shape& s, Vec3& lo, Vec3& hi) {
  Vec3 half = Vec3::Zero();
  switch (s.kind) {
    case Shape::Kind::Box:
      half = s.size / 2;
      break;
    case Shape::Kind::Sphere:
      half = Vec3::Constant(s.radius);
      break;
    case Shape::Kind::Cylinder:
      half = Vec3(s.radius, s.radius, s.length / 2);
      break;
    case Shape::Kind::Capsule:
      half = Vec3(s.radius, s.radius, s.length / 2 + s.radius);
      break;
    case Shape::Kind::Mesh: {
      Vec3 a, b;
      s.mesh->bounds(a, b);
      half = (b - a).cwiseAbs() / 2 + (a + b).cwiseAbs() / 2;
      break;
    }
  }
  const Pose w = entity * s.offset;
  const Eigen::Matrix3d r = w.q.toRotationMatrix().cwiseAbs();
  const Vec3 e = r * half;
  lo = w.p - e;
  hi = w.p + e;
}

class FloorMap final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    const Params& p = ctx.params();
    const double res = p.get_double("resolution");
    const auto& b = p.get_list("bounds");
    const auto& band = p.get_list("band");
    if (b.size() != 4 || b[2] <= b[0] || b[3] <= b[1] || band.size() != 2 || band[1] <= band[0])
      throw p.error("bounds", "needs bounds [xmin, ymin, xmax, ymax] and band [zmin, zmax] with min < max");
    if ((b[2] - b[0]) / res * ((b[3] - b[1]) / res) > 1e8)
      throw p.invalid("resolution",
                      "the map would have more than 10^8 cells: coarsen the resolution or shrink the bounds");
    nav_msgs::OccupancyGrid g;
    g.header.frame_id = "world";
    g.info.resolution = float(res);
    g.info.width = unsigned(std::ceil((b[2] - b[0]) / res));
    g.info.height = unsigned(std::ceil((b[3] - b[1]) / res));
    g.info.origin.position.x = b[0];
    g.info.origin.position.y = b[1];
    g.info.origin.orientation.w = 1;
    g.data.assign(size_t(g.info.width) * g.info.height, 0);
    size_t obstacles = 0;
    ctx.world().for_each([&](const Entity& e) {
      if (!e.static_chain || e.spec.sensor) return;  // what never moves is the map
      for (const Shape& s : e.spec.shapes) {
        Vec3 lo, hi;
        shape_bounds(e.world, s, lo, hi);
        if (hi.z() < band[0] || lo.z() > band[1]) continue;  // the floor, or overhead
        ++obstacles;
        const int x0 = std::max(0, int(std::floor((lo.x() - b[0]) / res))),
                  x1 = std::min(int(g.info.width) - 1, int(std::floor((hi.x() - b[0]) / res)));
        const int y0 = std::max(0, int(std::floor((lo.y() - b[1]) / res))),
                  y1 = std::min(int(g.info.height) - 1, int(std::floor((hi.y() - b[1]) / res)));
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) g.data[size_t(y) * g.info.width + x] = 100;
      }
    });
    ctx.event("map", JsonFields()
                         .add("width", long(g.info.width))
                         .add("height", long(g.info.height))
                         .add("obstacle_shapes", long(obstacles)));
    emulator_msgs::RegionArray ra;
    for (const Region& r : ctx.world().regions()) {
      emulator_msgs::Region m;
      m.name = r.name;
      auto k = r.tags.find("kind");
      m.kind = k == r.tags.end() ? "" : k->second;
      m.pose = to_msg(r.pose);
      m.size.x = r.size.x();
      m.size.y = r.size.y();
      m.size.z = r.size.z();
      ra.regions.push_back(m);
    }
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) {
      map_pub_ = nh->advertise<nav_msgs::OccupancyGrid>("/floor_map", 1, true);
      regions_pub_ = nh->advertise<emulator_msgs::RegionArray>("/floor_regions", 1, true);
      map_pub_.publish(g);
      regions_pub_.publish(ra);
    }
  }

 private:
  ros::Publisher map_pub_, regions_pub_;
};

}  // namespace

EMULATOR_REGISTER_DEVICES(registry) {
  auto t = emu::DeviceType::of<FloorMap>("floor_map");
  t.doc =
      "the plant's map server: /floor_map (OccupancyGrid of static obstacles at AGV height) and /floor_regions, "
      "latched";
  t.params = {
      emu::ParamSpec{"resolution", ParamType::Double, "0.05", "m per cell"}.above_zero(100),
      emu::ParamSpec{"bounds", ParamType::DoubleList, "[-10, -10, 10, 10]", "[xmin, ymin, xmax, ymax] of the map (m)"}
          .in(-1e4, 1e4),
      emu::ParamSpec{"band", ParamType::DoubleList, "[0.02, 2.0]",
                     "[zmin, zmax]: what lies in this height band is an obstacle"}
          .in(-1e4, 1e4),
  };
  registry.add(std::move(t));
}
