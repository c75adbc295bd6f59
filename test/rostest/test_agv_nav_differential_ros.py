#!/usr/bin/python3
"""rostest: the navigation scenario with a differential-drive AGV (its own result file): the same
trip round the pillar and the same docking, and the AGV never moved sideways."""
import math

import rostest
from agv_navigation.steering import yaw_of

from test_agv_nav_ros import AgvNavigation


class AgvNavigationDifferential(AgvNavigation):
    def test_1_plan_follow_dock(self):
        AgvNavigation.test_1_plan_follow_dock(self)
        # and never sideways: between two poses it moves along its heading (or turns on the spot)
        poses = [(m.pose.position.x, m.pose.position.y) + (yaw_of(m.pose.orientation),) for m in self.pose.msgs]
        self.assertGreater(len(poses), 100)
        for (x0, y0, a0), (x1, y1, a1) in zip(poses, poses[1:]):
            mid = a0 + math.atan2(math.sin(a1 - a0), math.cos(a1 - a0)) / 2
            sideways = -math.sin(mid) * (x1 - x0) + math.cos(mid) * (y1 - y0)
            self.assertLess(abs(sideways), 1e-3, "moved %.4f m sideways at %.2f %.2f" % (sideways, x1, y1))


if __name__ == "__main__":
    rostest.rosrun("emulator", "agv_navigation_differential", AgvNavigationDifferential)
