// planner: serves ~plan (emulator_msgs/PlanPath) over the plant's floor map (/floor_map,
// /floor_regions). Knows nothing of the emulator: a map server on a real plant offers the same.
#include <emulator_msgs/PlanPath.h>
#include <emulator_msgs/RegionArray.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <chrono>
#include <cmath>
#include <mutex>

#include "planner.hpp"

namespace {

agvnav::FloorGrid g_grid;
bool g_have_map = false;
bool g_have_regions = false;
emulator_msgs::RegionArray g_regions;
std::mutex g_mutex;

double yaw_of(const geometry_msgs::Quaternion& q) {
  return std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

bool serve(emulator_msgs::PlanPath::Request& req, emulator_msgs::PlanPath::Response& res) {
  // A request may come before the latched map and regions have arrived (nodes start in any
  // order, and the two topics connect one after the other): wait a little for what it needs.
  const bool needs_regions = !req.goal_region.empty();
  for (int i = 0; i < 100; ++i) {
    {
      std::lock_guard<std::mutex> lk(g_mutex);
      if (g_have_map && (g_have_regions || !needs_regions)) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  std::lock_guard<std::mutex> lk(g_mutex);
  if (!g_have_map) {
    res.success = false;
    res.message = "no floor map yet (is /floor_map published?)";
    return true;
  }
  agvnav::PlanRequest r;
  r.start = {req.start.x, req.start.y, req.start.theta};
  r.goal = {req.goal.x, req.goal.y, req.goal.theta};
  if (!req.goal_region.empty()) {
    bool found = false;
    for (const auto& reg : g_regions.regions)
      if (reg.name == req.goal_region) {
        r.goal = {reg.pose.position.x, reg.pose.position.y, yaw_of(reg.pose.orientation)};
        found = true;
      }
    if (!found) {
      res.success = false;
      res.message = "no region '" + req.goal_region + "' on /floor_regions";
      return true;
    }
  }
  for (double v : {r.start.x, r.start.y, r.start.yaw, r.goal.x, r.goal.y, r.goal.yaw, req.length, req.width})
    if (!std::isfinite(v)) {
      res.success = false;
      res.message = "NaN or infinite value in the request";
      return true;
    }
  if (req.length > 0) r.length = req.length;
  if (req.width > 0) r.width = req.width;
  r.differential = req.differential;
  if (req.time_limit > 0) r.time_limit = req.time_limit;
  ros::param::param("~margin", r.margin, 0.05);
  ros::param::param("~turning_radius", r.turning_radius, 0.5);
  const auto t0 = std::chrono::steady_clock::now();
  // what the request adds (parked AGVs) goes on a copy: the map itself stays the static floor.
  // An obstacle that overlaps the AGV where it starts or where it is to end is left out: those
  // are near neighbours (in the next buffer, at the next station), and keeping the two apart
  // there is the traffic manager's job; marked, they would leave no valid start or goal.
  agvnav::FloorGrid with_obstacles;
  const agvnav::FloorGrid* grid = &g_grid;
  if (!req.obstacles.empty()) {
    with_obstacles = g_grid;
    const double grow = 2 * r.margin;
    const agvnav::Rect start{r.start.x, r.start.y, r.start.yaw, r.length + grow, r.width + grow};
    const agvnav::Rect goal{r.goal.x, r.goal.y, r.goal.yaw, r.length + grow, r.width + grow};
    for (const auto& o : req.obstacles) {
      if (!std::isfinite(o.pose.x) || !std::isfinite(o.pose.y) || !std::isfinite(o.pose.theta) || !(o.length > 0) ||
          !(o.width > 0)) {
        res.success = false;
        res.message = "obstacle " + std::to_string(&o - &req.obstacles[0]) + ": NaN pose or a size not above 0";
        return true;
      }
      const agvnav::Rect rect{o.pose.x, o.pose.y, o.pose.theta, o.length, o.width};
      if (agvnav::overlap(rect, start) || agvnav::overlap(rect, goal)) continue;
      with_obstacles.mark_rectangle(o.pose.x, o.pose.y, o.pose.theta, o.length, o.width);
    }
    with_obstacles.prepare();
    grid = &with_obstacles;
  }
  agvnav::PlanResult out = agvnav::plan(*grid, r);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  res.success = out.ok;
  res.message = out.message + " (" + std::to_string(int(ms)) + " ms)";
  res.goal.x = r.goal.x;
  res.goal.y = r.goal.y;
  res.goal.theta = r.goal.yaw;
  res.path.header.frame_id = "world";
  res.path.header.stamp = ros::Time::now();
  for (const auto& p : out.poses) {
    geometry_msgs::PoseStamped ps;
    ps.header = res.path.header;
    ps.pose.position.x = p.x;
    ps.pose.position.y = p.y;
    ps.pose.orientation.z = std::sin(p.yaw / 2);
    ps.pose.orientation.w = std::cos(p.yaw / 2);
    res.path.poses.push_back(ps);
  }
  return true;
}

void on_map(const nav_msgs::OccupancyGrid::ConstPtr& m) {
  std::lock_guard<std::mutex> lk(g_mutex);
  g_grid.origin_x = m->info.origin.position.x;
  g_grid.origin_y = m->info.origin.position.y;
  g_grid.resolution = m->info.resolution;
  g_grid.width = int(m->info.width);
  g_grid.height = int(m->info.height);
  g_grid.cells.assign(m->data.begin(), m->data.end());
  g_grid.prepare();
  g_have_map = true;
  ROS_INFO("planner: floor map %dx%d at %.3f m", g_grid.width, g_grid.height, g_grid.resolution);
}

void on_regions(const emulator_msgs::RegionArray::ConstPtr& m) {
  std::lock_guard<std::mutex> lk(g_mutex);
  g_regions = *m;
  g_have_regions = true;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "planner");
  ros::NodeHandle nh, pnh("~");
  // The map arrives on a queue of its own: plan requests may wait for it, and must not hold the
  // threads that would deliver it.
  ros::CallbackQueue map_queue;
  ros::NodeHandle map_nh;
  map_nh.setCallbackQueue(&map_queue);
  auto map_sub = map_nh.subscribe("/floor_map", 1, on_map);
  auto regions_sub = map_nh.subscribe("/floor_regions", 1, on_regions);
  ros::AsyncSpinner map_spinner(1, &map_queue);
  map_spinner.start();
  auto srv = pnh.advertiseService("plan", serve);
  ros::AsyncSpinner spinner(4);  // plans in parallel for several AGVs
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
