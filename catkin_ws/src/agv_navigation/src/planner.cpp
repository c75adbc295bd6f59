#include "planner.hpp"

#include <cmath>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace agvnav {

PlanResult plan(const FloorGrid& grid, const PlanRequest& r) {
  PlanResult out;
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  auto valid_pose = [&](const Pose2& p) { return grid.footprint_free(p.x, p.y, p.yaw, r.length, r.width, r.margin); };
  if (!valid_pose(r.start)) {
    out.message = "the start pose is in collision (or off the map)";
    return out;
  }
  if (!valid_pose(r.goal)) {
    out.message = "the goal pose is in collision (or off the map)";
    return out;
  }
  ob::StateSpacePtr space = r.differential
                                ? ob::StateSpacePtr(std::make_shared<ob::ReedsSheppStateSpace>(r.turning_radius))
                                : ob::StateSpacePtr(std::make_shared<ob::SE2StateSpace>());
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, grid.min_x());
  bounds.setLow(1, grid.min_y());
  bounds.setHigh(0, grid.max_x());
  bounds.setHigh(1, grid.max_y());
  space->as<ob::SE2StateSpace>()->setBounds(bounds);
  og::SimpleSetup ss(space);
  ss.setStateValidityChecker([&](const ob::State* s) {
    const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    return valid_pose({se2->getX(), se2->getY(), se2->getYaw()});
  });
  // motions are checked every grid cell of travel
  ss.getSpaceInformation()->setStateValidityCheckingResolution(grid.resolution / space->getMaximumExtent());
  ob::ScopedState<ob::SE2StateSpace> start(space), goal(space);
  start->setXY(r.start.x, r.start.y);
  start->setYaw(r.start.yaw);
  goal->setXY(r.goal.x, r.goal.y);
  goal->setYaw(r.goal.yaw);
  ss.setStartAndGoalStates(start, goal);
  ss.setPlanner(std::make_shared<og::RRTConnect>(ss.getSpaceInformation()));
  const ob::PlannerStatus st = ss.solve(r.time_limit);
  if (st != ob::PlannerStatus::EXACT_SOLUTION) {
    out.message = std::string("no path found within ") + std::to_string(r.time_limit) + " s (" + st.asString() + ")";
    return out;
  }
  ss.simplifySolution(std::min(0.2, r.time_limit / 4));  // shortcutting has diminishing returns
  og::PathGeometric path = ss.getSolutionPath();
  out.length = path.length();
  path.interpolate(std::max(2u, unsigned(std::ceil(out.length / r.spacing))));
  for (size_t i = 0; i < path.getStateCount(); ++i) {
    const auto* se2 = path.getState(i)->as<ob::SE2StateSpace::StateType>();
    out.poses.push_back({se2->getX(), se2->getY(), se2->getYaw()});
  }
  out.ok = true;
  out.message = "path of " + std::to_string(out.length) + " m";
  return out;
}

}  // namespace agvnav
