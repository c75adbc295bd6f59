#!/usr/bin/python3
"""rostest: three AGVs sent off at once on crossing trips; the traffic manager lets them through
one crossing at a time: all arrive and dock, and no bumper ever fires. A fourth AGV, parked
across agv_a's straight line and never sent anywhere, is driven round (the planner gets the
traffic manager's parked cells), not waited for."""
import threading
import unittest

import rospy
import rostest
from emulator_msgs.msg import Event
from emulator_msgs.srv import GoTo
from geometry_msgs.msg import Pose2D, PoseStamped
from std_msgs.msg import String

from ros_helpers import Collector, wait_service


class AgvTraffic(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("agv_traffic_test")
        cls.events = Collector("/emulator/events", Event)
        cls.docked = {a: Collector("/%s/docked" % a, String) for a in ("agv_a", "agv_b", "agv_c")}
        cls.parked_pose = Collector("/agv_d/pose", PoseStamped)
        cls.go = {a: wait_service("/%s_follower/go" % a, GoTo, timeout=60) for a in ("agv_a", "agv_b", "agv_c")}
        # the parked AGV's follower offers ~go only once the traffic manager holds where it stands:
        # sent off before that, agv_a would plan straight through it
        wait_service("/agv_d_follower/go", GoTo, timeout=60)

    def test_crossing_trips(self):
        for a, start in (("agv_a", "a_start"), ("agv_b", "b_start"), ("agv_c", "c_start")):
            self.assertTrue(self.docked[a].wait_for(lambda m: m and m[-1].data == start, 20), a)
        results = {}

        def trip(agv, region):
            results[agv] = self.go[agv](region=region, goal=Pose2D())

        threads = [threading.Thread(target=trip, args=a)
                   for a in (("agv_a", "a_goal"), ("agv_b", "b_goal"), ("agv_c", "c_goal"))]
        for t in threads:
            t.start()
        for t in threads:
            t.join(200)
        for agv, goal in (("agv_a", "a_goal"), ("agv_b", "b_goal"), ("agv_c", "c_goal")):
            self.assertIn(agv, results)
            self.assertTrue(results[agv].success, "%s: %s" % (agv, results[agv].message))
            self.assertEqual(self.docked[agv].msgs[-1].data, goal)
        xs = [m.pose.position.x for m in self.parked_pose.msgs]
        self.assertGreater(len(xs), 10)
        self.assertLess(max(xs) - min(xs), 0.01)  # agv_d stayed where it was parked
        bumps = [(e.device, e.fields_json) for e in self.events.msgs if e.event == "bumper"]
        self.assertEqual(bumps, [])


if __name__ == "__main__":
    rostest.rosrun("emulator", "agv_traffic", AgvTraffic)
