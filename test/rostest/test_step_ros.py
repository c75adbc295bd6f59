#!/usr/bin/python3
"""rostest: step mode advances exactly the frames asked for, and nothing else."""
import time
import unittest

import rospy
import rostest
from emulator_msgs.srv import Step
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from ros_helpers import Collector, wait_service


class StepMode(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("step_mode_test")
        cls.step = wait_service("/emulator/step", Step)
        cls.resume = wait_service("/emulator/resume", Trigger)
        cls.clock = Collector("/clock", Clock)

    def test_step_advances_exactly(self):
        r = self.step(frames=10)
        self.assertTrue(r.success, r.message)
        first = r.frame
        self.assertAlmostEqual(r.sim_time, first / 100.0, places=9)
        r = self.step(frames=25)
        self.assertEqual(r.frame, first + 25)
        self.assertAlmostEqual(r.sim_time, (first + 25) / 100.0, places=9)
        # nothing runs between requests
        time.sleep(0.5)
        r2 = self.step(frames=1)
        self.assertEqual(r2.frame, r.frame + 1)
        self.assertTrue(self.clock.wait_for(lambda m: m and abs(m[-1].clock.to_sec() - r2.sim_time) < 1e-9))

    def test_a_huge_request_is_refused_at_once_and_nothing_runs(self):
        # issue 14: frames = 2^32 - 1 was accepted, never answered, and ran frames unpaced
        before = self.step(frames=1).frame
        t0 = time.time()
        r = self.step(frames=4294967295)
        self.assertLess(time.time() - t0, 5.0)
        self.assertFalse(r.success)
        self.assertIn("more than one hour of sim time (360000 frames", r.message)
        self.assertEqual(r.frame, before)
        self.assertEqual(self.step(frames=1).frame, before + 1)  # and it still steps

    def test_resume_is_refused_in_step_mode(self):
        r = self.resume()
        self.assertFalse(r.success)
        self.assertIn("step mode", r.message)


if __name__ == "__main__":
    rostest.rosrun("emulator", "step_mode", StepMode)
