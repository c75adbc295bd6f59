#!/usr/bin/python3
"""The vibrating feeder through ROS, stepped: rings produced at the feed end reach the box at
the far end; an inserted barrier holds them in the first pocket; retracted, it lets them go;
the feeder stopped, they stop; bad amplitudes and rates are refused while it runs on."""
import time
import unittest

import rospy
import rostest
import tf2_ros
from emulator_msgs.msg import Event
from emulator_msgs.srv import Step
from std_msgs.msg import Bool, Float64, UInt32
from std_srvs.srv import SetBool

from ros_helpers import Collector, event_fields, wait_service

TOP = 0.8  # the plate's top


class FeederThroughRos(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_feeder")
        cls.step = wait_service("/emulator/step", Step)
        cls.events = Collector("/emulator/events", Event)
        cls.consumed = Collector("/ring_box/consumed", UInt32)
        cls.barrier = Collector("/barrier_1/inserted", Bool)
        cls.tf = tf2_ros.Buffer(cache_time=rospy.Duration(600))
        cls.listener = tf2_ros.TransformListener(cls.tf)
        cls.rate = rospy.Publisher("/ring_producer/set_rate", Float64, queue_size=1, latch=True)
        cls.amplitude = rospy.Publisher("/feeder_1/set_amplitude", Float64, queue_size=1, latch=True)
        time.sleep(1.0)

    def run_s(self, seconds):
        r = self.step(frames=int(seconds * 100))
        self.assertTrue(r.success, r.message)
        time.sleep(0.3)  # the last /tf and topics of those frames arrive
        return r

    def count(self):
        return self.consumed.msgs[-1].data if self.consumed.msgs else 0

    def rings(self):
        """(x, z) of every O-ring alive, from tf."""
        out = []
        alive = {}
        for m in self.events.msgs:
            f = event_fields(m)
            if m.event == "produced":
                alive[f["workpiece"]] = True
            elif m.event == "destroyed":
                alive.pop(f.get("workpiece"), None)
        for wid in alive:
            name = "workpiece_%d" % wid
            try:
                t = self.tf.lookup_transform("world", name, rospy.Time(0), rospy.Duration(1.0))
            except tf2_ros.TransformException:
                continue
            out.append((t.transform.translation.x, t.transform.translation.z))
        return out

    def test_the_flow_the_barrier_and_bad_commands(self):
        # free flow: rings reach the box at the far end (1.2 m at about 0.09 m/s), none below the plate
        self.run_s(25)
        first = self.count()
        self.assertGreater(first, 5, "no O-ring reached the box")
        for x, z in self.rings():
            if 0.0 < x < 1.2:
                self.assertGreater(z, TOP - 0.001, "a ring in the plate at x = %.3f" % x)
        # the barrier in: after those beyond it have drained (0.75 m to go, at most 9 s), none passes
        insert = wait_service("/barrier_1/insert", SetBool)
        self.assertTrue(insert(True).success)
        self.run_s(12)
        self.assertTrue(self.barrier.msgs and self.barrier.msgs[-1].data, "barrier_1 not reported in")
        held = self.count()
        self.run_s(12)
        self.assertEqual(self.count(), held, "rings passed the inserted barrier")
        pocket = [x for x, z in self.rings() if x < 0.45]
        self.assertGreater(len(pocket), 20, "the pocket did not fill")
        # the barrier out: the pile goes on to the box
        self.assertTrue(insert(False).success)
        self.run_s(20)
        self.assertGreater(self.count(), held + 10, "the pile did not move on when the barrier went out")
        # the feeder stopped: nothing moves on
        enable = wait_service("/feeder_1/enable", SetBool)
        self.assertTrue(enable(False).success)
        self.rate.publish(Float64(0.0))
        self.run_s(5)
        still = self.count()
        self.run_s(10)
        self.assertEqual(self.count(), still)
        # bad commands are refused, and the feeder runs on
        self.amplitude.publish(Float64(float("nan")))
        self.rate.publish(Float64(-3.0))
        self.run_s(0.5)
        bad = [(m.device, event_fields(m)) for m in self.events.msgs if m.event == "bad_command"]
        self.assertTrue(any(d == "feeder_1" for d, _ in bad), bad)
        self.assertTrue(any(d == "ring_producer" for d, _ in bad), bad)
        self.assertTrue(enable(True).success)
        self.run_s(10)
        self.assertGreater(self.count(), still, "the feeder did not start again")


if __name__ == "__main__":
    rostest.rosrun("emulator", "test_feeder_ros", FeederThroughRos)
