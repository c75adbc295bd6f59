#!/usr/bin/python3
"""rostest: the AGV's velocity controller and localizer as a controller sees them."""
import math
import time

import rospy
import rostest
from emulator_msgs.msg import Event
from emulator_msgs.srv import AddDevices
from geometry_msgs.msg import PoseStamped, Twist, Vector3
from nav_msgs.msg import Odometry
from std_msgs.msg import String

from ros_helpers import Collector, Scenario, wait_events, wait_service


def yaw_of(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


class AgvLowLevel(Scenario):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("agv_test")
        cls.pose = Collector("/agv_1/pose", PoseStamped)
        cls.odom = Collector("/agv_1/odom", Odometry)
        cls.docked = Collector("/agv_1/docked", String)
        cls.events = Collector("/emulator/events", Event)
        cls.cmd = rospy.Publisher("/agv_1/cmd_vel", Twist, queue_size=10)
        assert cls.pose.wait_for(lambda m: len(m) > 2, 30)
        deadline = time.time() + 10
        while cls.cmd.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)

    def drive(self, vx, vy, wz, seconds, rate=20):
        for _ in range(int(seconds * rate)):
            self.cmd.publish(Twist(linear=Vector3(vx, vy, 0), angular=Vector3(0, 0, wz)))
            time.sleep(1.0 / rate)

    def step_1_docked_at_start_then_drives_within_limits_and_stops_on_timeout(self):
        self.assertTrue(self.docked.wait_for(lambda m: m and m[-1].data == "buffer_1", 10),
                        [m.data for m in self.docked.msgs])
        self.drive(-5.0, 0, 0, 3.0)  # beyond the 1 m/s limit: clamped (backwards, away from the pillar)
        speeds = [abs(m.twist.twist.linear.x) for m in self.odom.msgs[-20:]]
        self.assertLessEqual(max(speeds), 1.0 + 1e-9)
        self.assertGreater(max(speeds), 0.9)
        self.assertTrue(wait_events(self.events, lambda ev: any(d == "agv_1" and e == "clamped" for d, e, _ in ev), 5))
        self.assertEqual(self.docked.msgs[-1].data, "")  # moving: not docked
        # commands stop: the watchdog stops it within its timeout plus the ramp (1 m/s at 0.5 m/s^2)
        self.assertTrue(self.odom.wait_for(lambda m: abs(m[-1].twist.twist.linear.x) < 1e-9, 10))
        self.assertTrue(wait_events(self.events,
                                    lambda ev: any(d == "agv_1" and e == "cmd_timeout" for d, e, _ in ev), 5))
        time.sleep(0.3)  # pose and odom arrive on their own connections: let both catch up
        x1 = self.pose.msgs[-1].pose.position.x
        time.sleep(0.5)
        self.assertAlmostEqual(self.pose.msgs[-1].pose.position.x, x1, places=9)  # it stands

    def step_2_nan_is_rejected_and_it_stops(self):
        self.drive(0.3, 0, 0, 1.0)
        self.assertGreater(abs(self.odom.msgs[-1].twist.twist.linear.x), 0.1)
        self.cmd.publish(Twist(linear=Vector3(float("nan"), 0, 0)))
        self.assertTrue(wait_events(self.events,
                                    lambda ev: any(d == "agv_1" and e == "bad_command" and "NaN" in f["error"]
                                                   for d, e, f in ev), 5))
        self.assertTrue(self.odom.wait_for(lambda m: abs(m[-1].twist.twist.linear.x) < 1e-9, 5))
        # and the emulator runs on: good commands still move it
        self.drive(0.0, 0, 0.5, 1.0)
        self.assertGreater(abs(self.odom.msgs[-1].twist.twist.angular.z), 0.1)

    def step_3_a_pressed_bumper_holds_a_commanded_agv(self):
        # face the pillar (+x), drive into it: the bumper stops it, and further commands do not
        # move it (an internal behaviour backs away by itself; a controller must steer away)
        for _ in range(200):
            yaw = yaw_of(self.pose.msgs[-1].pose.orientation)
            if abs(yaw) < 0.02:
                break
            self.drive(0, 0, -max(-0.5, min(0.5, 2 * yaw)), 0.05)

        def bumped():
            return any(e.device == "agv_1" and e.event == "bumper" and '"value":true' in e.fields_json
                       for e in self.events.msgs)
        for _ in range(400):
            if bumped():
                break
            self.drive(0.5, 0, 0, 0.05)
        self.assertTrue(bumped(), "never reached the pillar")
        time.sleep(0.3)
        x = self.pose.msgs[-1].pose.position.x
        self.drive(0.5, 0, 0, 1.0)
        time.sleep(0.3)
        self.assertAlmostEqual(self.pose.msgs[-1].pose.position.x, x, places=6)

    def step_4_an_agv_added_while_running_is_driven_like_the_scenes_own(self):
        add = wait_service("/emulator/add_devices", AddDevices)
        pose2 = Collector("/agv_2/pose", PoseStamped)
        odom2 = Collector("/agv_2/odom", Odometry)
        r = add(yaml="- {type: agv, name: agv_2, pose: {xyz: [-2, 2, 0]}}\n")
        self.assertTrue(r.success, r.message)
        self.assertEqual(list(r.added), ["agv_2"])
        self.assertTrue(pose2.wait_for(lambda m: len(m) > 2, 10), "no /agv_2/pose")
        self.assertAlmostEqual(pose2.msgs[-1].pose.position.x, -2.0, places=6)
        cmd2 = rospy.Publisher("/agv_2/cmd_vel", Twist, queue_size=10)
        deadline = time.time() + 10
        while cmd2.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.05)
        for _ in range(20):
            cmd2.publish(Twist(linear=Vector3(0, 0.3, 0)))
            time.sleep(0.05)
        self.assertTrue(odom2.wait_for(lambda m: m and abs(m[-1].twist.twist.linear.y) > 0.1, 5))
        self.assertTrue(wait_events(self.events, lambda ev: any(d == "agv_2" and e == "device_added" for d, e, _ in ev),
                                    5))
        # refused with the entry's line, and nothing added; the emulator runs on
        r = add(yaml="- {type: agv, name: agv_3}\n- {type: agv, name: agv_4, params: {max_speed: [0, 0, 0]}}\n")
        self.assertFalse(r.success)
        self.assertIn("add_devices request:2: device 'agv_4': parameter 'max_speed'", r.message)
        self.assertEqual(list(r.added), [])
        r = add(yaml="- {type: agv, name: agv_2}\n")
        self.assertFalse(r.success)
        self.assertIn("a device named 'agv_2' is already in the plant", r.message)

        def refusal(ev):
            return any(d == "emulator" and e == "bad_command" and f.get("service") == "add_devices" for d, e, f in ev)
        self.assertTrue(wait_events(self.events, refusal, 5))
        n = len(pose2.msgs)
        self.assertTrue(pose2.wait_for(lambda m: len(m) > n + 5, 5))


if __name__ == "__main__":
    rostest.rosrun("emulator", "agv_low_level", AgvLowLevel)
