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

    def test_resume_is_refused_in_step_mode(self):
        r = self.resume()
        self.assertFalse(r.success)
        self.assertIn("step mode", r.message)


if __name__ == "__main__":
    rostest.rosrun("emulator", "step_mode", StepMode)
