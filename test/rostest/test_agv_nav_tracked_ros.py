#!/usr/bin/python3
"""rostest: an AGV without a localizer (`localizer: false`) goes from its buffer to the task
area, its path follower localizing from the ceiling camera's sightings and the AGV's drifting
odometry; the REP 105 frames are on /tf; its navigation scanner's LaserScan sees the pillar.
A second AGV driven at a crate is slowed by its safety scanner's warning field and stopped by
its protective field short of the crate, without a bumper."""
import math
import unittest

import rospy
import rostest
import tf2_ros
from emulator_msgs.msg import Event, TrackedPoses
from emulator_msgs.srv import GoTo
from geometry_msgs.msg import Pose2D, PoseStamped, Twist, Vector3
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String

from ros_helpers import Collector, wait_service


def true_pose(buffer, frame, timeout=5.0):
    t = buffer.lookup_transform("world", frame, rospy.Time(0), rospy.Duration(timeout)).transform
    return t.translation.x, t.translation.y, 2 * math.atan2(t.rotation.z, t.rotation.w)


class TrackedNavigation(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("agv_nav_tracked_test")
        cls.tf = tf2_ros.Buffer(cache_time=rospy.Duration(60))
        cls.listener = tf2_ros.TransformListener(cls.tf)
        cls.events = Collector("/emulator/events", Event)
        cls.pose = Collector("/agv_1/pose", PoseStamped)
        cls.docked = Collector("/agv_1/docked", String)
        cls.tracked = Collector("/ceiling_camera/poses", TrackedPoses)
        cls.scan = Collector("/agv_1_scanner/scan", LaserScan)
        cls.safety = Collector("/agv_2/safety", String)
        cls.go = wait_service("/agv_1_follower/go", GoTo, timeout=60)

    def test_1_it_navigates_on_the_tracker_and_odometry(self):
        self.assertTrue(self.docked.wait_for(lambda m: m and m[-1].data == "buffer_1", 20))
        self.assertTrue(self.tracked.wait_for(lambda m: len(m) > 5, 20), "no pictures from the tracker")
        r = self.go(region="task_1", goal=Pose2D())
        self.assertTrue(r.success, "%s; %s" % (r.message, self.where("agv_1")))
        self.assertEqual(self.docked.msgs[-1].data, "task_1")
        x, y, _ = true_pose(self.tf, "agv_1")
        self.assertLess(math.hypot(x - 3.0, y), 0.05, "docked at %.3f %.3f" % (x, y))
        self.assertEqual(self.pose.msgs, [], "an AGV without a localizer published /agv_1/pose")
        self.assertEqual([e for e in self.events.msgs if e.device == "agv_1" and e.event == "bumper"], [])
        # the tracker's pictures: stamped when taken, each with agv_1 while it is in view
        seen = [p for m in self.tracked.msgs for p in m.poses if p.agv == "agv_1"]
        self.assertGreater(len(seen), 0.8 * len(self.tracked.msgs))
        self.assertAlmostEqual(seen[-1].pose.covariance[0], 0.003 ** 2, places=9)
        # REP 105: map -> agv_1/odom (the follower's fusion) -> agv_1/base_link (odometry)
        # is where it believes it is: within its docking tolerance of the truth, and odometry
        # alone is not (it drifts 2 % and 0.01 rad/s)
        bx, by, _ = true_pose(self.tf, "agv_1/base_link")  # through world -> map -> agv_1/odom
        self.assertLess(math.hypot(bx - x, by - y), 0.03, "believes %.3f %.3f, is at %.3f %.3f" % (bx, by, x, y))
        odom = self.tf.lookup_transform("agv_1/odom", "agv_1/base_link", rospy.Time(0), rospy.Duration(5))
        self.assertGreater(math.hypot(odom.transform.translation.x - x, odom.transform.translation.y - y), 0.005)

    def test_2_the_navigation_scanner_sees_the_pillar(self):
        self.assertTrue(self.scan.wait_for(lambda m: m, 20))
        s = self.scan.msgs[-1]
        self.assertEqual(s.header.frame_id, "agv_1_scanner")
        self.assertEqual(len(s.ranges), 541)
        self.assertTrue(any(math.isfinite(r) for r in s.ranges))  # the pillar, from wherever it stands
        self.tf.lookup_transform("agv_1", "agv_1_scanner", rospy.Time(0), rospy.Duration(5))  # on /tf

    def test_3_the_safety_scanner_stops_the_agv_short_of_the_crate(self):
        cmd = rospy.Publisher("/agv_2/cmd_vel", Twist, queue_size=1)
        rate = rospy.Rate(20)
        start = rospy.get_time()
        while rospy.get_time() - start < 12 and not rospy.is_shutdown():
            cmd.publish(Twist(linear=Vector3(0.6, 0, 0)))
            rate.sleep()
        states = [m.data for m in self.safety.msgs]
        self.assertIn("warning", states, self.where("agv_2"))
        self.assertEqual(states[-1], "protective")
        x, _, _ = true_pose(self.tf, "agv_2")
        # its nose (0.45 m ahead of its centre) short of the crate's face (x = 3.2), not touching
        self.assertLess(x + 0.45, 3.2)
        self.assertGreater(x + 0.45, 3.2 - 0.45, "stopped %.2f m short: the field is 0.4 m" % (3.2 - x - 0.45))
        self.assertEqual([e for e in self.events.msgs if e.device == "agv_2" and e.event == "bumper"], [])

    def where(self, agv):
        """For a failure message: where the AGV truly is, and its events (a bumper says what it
        touched), with the sim time."""
        try:
            at = "at %.3f %.3f yaw %.3f" % true_pose(self.tf, agv, timeout=1.0)
        except tf2_ros.TransformException as e:
            at = "pose unknown (%s)" % e
        events = ["%.2f %s %s" % (e.sim_time, e.event, e.fields_json) for e in self.events.msgs if e.device == agv]
        return "%s %s at %.2f s of sim time; its events: %s" % (agv, at, rospy.get_time(), events)


if __name__ == "__main__":
    rostest.rosrun("emulator", "agv_nav_tracked", TrackedNavigation)
