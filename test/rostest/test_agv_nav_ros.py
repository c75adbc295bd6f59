#!/usr/bin/python3
"""rostest: plan round an obstacle from a buffer area to a task area, follow, dock; the AGV
never touches the obstacle and reports itself docked in the task area."""
import math
import unittest

import rospy
import rostest
from emulator_msgs.msg import Event
from emulator_msgs.srv import GoTo, PlanPath, PlanPathRequest
from geometry_msgs.msg import Pose2D, PoseStamped
from std_msgs.msg import String

from ros_helpers import Collector, wait_service


class AgvNavigation(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("agv_nav_test")
        cls.events = Collector("/emulator/events", Event)
        cls.pose = Collector("/agv_1/pose", PoseStamped)
        cls.docked = Collector("/agv_1/docked", String)
        cls.go = wait_service("/agv_1_follower/go", GoTo, timeout=60)
        cls.plan = wait_service("/planner/plan", PlanPath, timeout=60)

    def test_1_plan_follow_dock(self):
        self.assertTrue(self.docked.wait_for(lambda m: m and m[-1].data == "buffer_1", 20))
        r = self.go(region="task_1", goal=Pose2D())
        self.assertTrue(r.success, r.message)
        self.assertEqual(self.docked.msgs[-1].data, "task_1")
        bumps = [e for e in self.events.msgs if e.device == "agv_1" and e.event == "bumper"]
        self.assertEqual(bumps, [])
        # it went round the pillar (x 1.2..1.8, y -0.6..0.6): its centre always kept clear by
        # more than half its width
        for m in self.pose.msgs:
            p = m.pose.position
            dx = max(0.0, abs(p.x - 1.5) - 0.3)
            dy = max(0.0, abs(p.y) - 0.6)
            self.assertGreater(math.hypot(dx, dy), 0.3 - 1e-3, "too close to the pillar at %.2f %.2f" % (p.x, p.y))
        final = self.pose.msgs[-1].pose.position
        self.assertLess(math.hypot(final.x - 3.0, final.y), 0.05)

    def test_2_bad_plans_say_why(self):
        r = self.plan(PlanPathRequest(start=Pose2D(3, 0, 0), goal_region="nowhere", length=0.9, width=0.6))
        self.assertFalse(r.success)
        self.assertIn("no region 'nowhere'", r.message)
        r = self.plan(PlanPathRequest(start=Pose2D(1.5, 0, 0), goal=Pose2D(3, 0, 0), length=0.9, width=0.6))
        self.assertFalse(r.success)
        self.assertIn("start pose is in collision", r.message)


if __name__ == "__main__":
    rostest.rosrun("emulator", "agv_navigation", AgvNavigation)
