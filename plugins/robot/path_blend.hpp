// The velocity an arm takes when no single speed factor along its target's direction keeps every
// joint within its limits (a command late, then two at once, on a curved path): the feasible
// velocity nearest the one wanted, among blends of the velocity it has and the one wanted. A blend
// stays in the plane of the path's tangent and its chord to the target, so the tool bends from the
// one onto the other as the path itself does, instead of each joint heading for its own target.
// No ROS, no world: plain geometry, unit-tested on its own (test_path_blend.cpp).
#pragma once
#include <vector>

namespace emu::robot {

struct VelocityRange {
  double lower, upper;  // what a joint can move at in this step (its speed and acceleration limits)
};

struct Blend {
  double of_current;  // alpha: share of the velocity the arm has
  double of_wanted;   // beta: share of the velocity that would reach the target in this step
};

// The blend u = alpha * current + beta * wanted, alpha and beta in [0, 1], with every joint's u
// within its range and |u - wanted| least. False when no blend is within all ranges.
bool nearest_feasible_blend(const std::vector<double>& current, const std::vector<double>& wanted,
                            const std::vector<VelocityRange>& ranges, Blend& out);

}  // namespace emu::robot
