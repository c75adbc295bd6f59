// floor_map: what a plant's map server would offer its AGVs: the static obstacles at AGV height
// as an occupancy grid (/floor_map, nav_msgs/OccupancyGrid, latched) and the named regions
// (/floor_regions, emulator_msgs/RegionArray, latched). Planners read these, not the scene file.
#include <emulator_msgs/RegionArray.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>

#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/ros_conversions.hpp"
#include "emulator/world.hpp"
#include "raster.hpp"

namespace {

using namespace emu;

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
    const floor_map::Grid grid = floor_map::rasterize(ctx.world(), b[0], b[1], b[2], b[3], res, band[0], band[1]);
    nav_msgs::OccupancyGrid& g = map_;
    g.header.frame_id = "world";
    g.info.resolution = float(res);
    g.info.width = grid.width;
    g.info.height = grid.height;
    g.info.origin.position.x = b[0];
    g.info.origin.position.y = b[1];
    g.info.origin.orientation.w = 1;
    g.data = grid.cells;
    const std::size_t obstacles = grid.obstacle_shapes;
    ctx.event("map", JsonFields()
                         .add("width", long(g.info.width))
                         .add("height", long(g.info.height))
                         .add("obstacle_shapes", long(obstacles)));
    emulator_msgs::RegionArray& ra = regions_;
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
      reset();
    }
  }

  // The map is of the static geometry as the scene has it, which a reset brings back: said again.
  void reset() override {
    if (!map_pub_) return;
    map_pub_.publish(map_);
    regions_pub_.publish(regions_);
  }

 private:
  nav_msgs::OccupancyGrid map_;
  emulator_msgs::RegionArray regions_;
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
