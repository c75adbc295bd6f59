#!/usr/bin/python3
"""rostest: of three workpieces, the one hidden under a plate and the one outside the frustum
are not reported; the visible one is, with its pose within 1 mm of the truth."""
import math
import unittest

import rospy
import rostest
import tf2_ros
from emulator_msgs.msg import Event
from emulator_msgs.srv import Locate, Produce

from ros_helpers import Collector, wait_events, wait_service, world_pose


class Vision(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("vision_test")
        cls.events = Collector("/emulator/events", Event)
        cls.locate = wait_service("/cam/locate", Locate)
        cls.tf = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.tf)
        cls.ids = {}
        for site in ("in_view", "under_cover", "beside"):
            r = wait_service("/%s/produce" % site, Produce)(workpiece_type="plate", order_id=site)
            assert r.accepted, r.message
            cls.ids[site] = r.workpiece_id

    def test_only_the_visible_one_is_reported(self):
        ok = wait_events(self.events, lambda ev: sum(1 for _, e, _ in ev if e == "frozen") >= 3, timeout=60)
        self.assertTrue(ok, [(m.device, m.event) for m in self.events.msgs])
        res = self.locate(workpiece_type="plate", frame="world")
        self.assertTrue(res.success, res.message)
        self.assertEqual([w.id for w in res.workpieces], [self.ids["in_view"]])
        seen = res.workpieces[0]
        p = seen.pose.position
        xyz, _ = world_pose(self.tf, "workpiece_%d" % self.ids["in_view"], timeout=5.0,
                            until=lambda w: math.dist((p.x, p.y, p.z), w) < 0.001)
        self.assertLess(math.dist((p.x, p.y, p.z), xyz), 0.001)
        self.assertGreater(seen.visible_fraction, 0.5)
        # the hidden one is really under the cover, and the other really beside the box
        hidden, _ = world_pose(self.tf, "workpiece_%d" % self.ids["under_cover"], timeout=5.0,
                               until=lambda w: math.dist(w[:2], (0.12, 0.0)) < 0.07 and w[2] < 0.05)
        self.assertLess(math.dist(hidden[:2], (0.12, 0.0)), 0.07)
        self.assertLess(hidden[2], 0.05)
        beside, _ = world_pose(self.tf, "workpiece_%d" % self.ids["beside"], timeout=5.0, until=lambda w: w[0] > 0.8)
        self.assertGreater(beside[0], 0.8)


if __name__ == "__main__":
    rostest.rosrun("emulator", "vision", Vision)
