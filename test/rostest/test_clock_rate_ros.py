#!/usr/bin/python3
"""rostest: a scene's clock_rate thins /clock, and /emulator/clock still has every frame.

In step mode, so that which frames ran is exact: 100 frames at 100 Hz with --clock-rate 25 put
every frame's time on /emulator/clock, and one in four, 0.04 s of sim time apart, on /clock."""
import unittest

import rospy
import rostest
from emulator_msgs.srv import Step
from rosgraph_msgs.msg import Clock

from ros_helpers import Collector, wait_service


class ClockRate(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("clock_rate_test")
        cls.step = wait_service("/emulator/step", Step)
        cls.clock = Collector("/clock", Clock)
        cls.frame_clock = Collector("/emulator/clock", Clock)

    def test_clock_is_thinned_and_the_frame_clock_has_every_frame(self):
        self.assertEqual(rospy.get_param("/emulator/clock_rate"), 25.0)
        start = self.step(frames=1)
        self.assertTrue(start.success, start.message)
        self.assertTrue(self.frame_clock.wait_for(lambda m: m and abs(m[-1].clock.to_sec() - start.sim_time) < 1e-9))
        end = self.step(frames=100)
        self.assertTrue(end.success, end.message)
        self.assertTrue(self.frame_clock.wait_for(lambda m: m and abs(m[-1].clock.to_sec() - end.sim_time) < 1e-9))
        self.assertTrue(self.clock.wait_for(lambda m: m and m[-1].clock.to_sec() >= end.sim_time - 0.04 - 1e-9))
        frames = {round(m.clock.to_sec() * 100) for m in self.frame_clock.msgs}
        missing = set(range(start.frame + 1, end.frame + 1)) - frames
        self.assertFalse(missing, "frames missing on /emulator/clock: %s" % sorted(missing))
        # This node's own rospy takes /clock too, with a queue of one that our subscription
        # shares (rospy keeps one queue per topic and process): some /clock messages are lost
        # here, none on the wire. Those that arrive must all lie on the 0.04 s grid; with /clock
        # at every frame, most would not. (The idle clock repeats the step's start and end.)
        inside = sorted({m.clock.to_sec() for m in self.clock.msgs
                         if start.sim_time + 1e-9 < m.clock.to_sec() < end.sim_time - 1e-9})
        self.assertTrue(1 <= len(inside) <= 25, inside)
        off_grid = [t for t in inside if abs(t / 0.04 - round(t / 0.04)) > 1e-6]
        self.assertFalse(off_grid, "on /clock between the grid's times: %s" % off_grid)


if __name__ == "__main__":
    rostest.rosrun("emulator", "clock_rate", ClockRate)
