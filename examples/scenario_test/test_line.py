#!/usr/bin/python3
"""An example scenario test of one's own (docs/testing_with_the_emulator.md): a stop holds the
first trolley; while its beam is jammed a release lets nothing through; after the repair one
release lets exactly one trolley past; after a reset the line is as it started and the same
release does the same again. Only emulator_msgs.scenario, the stop's own services and rostest."""
import unittest

import rospy
import rostest
from emulator_msgs.scenario import Emulator, Refused
from std_srvs.srv import Trigger


class StopScenario(unittest.TestCase):
    def test_release_jam_repair_reset(self):
        rospy.init_node("line_scenario")
        emu = Emulator()
        emu.wait_for_device("stop")
        release = rospy.ServiceProxy("/stop/release_one", Trigger)

        def run_once():
            held = emu.wait_for_event("line", "unsubscribed", timeout=20.0, where=lambda e: e["trolley"] == "a")
            self.assertEqual(held["blocked_by"], "stop stop")
            # jammed: the command is taken, the beam stays in and "a" stays held
            emu.inject("stop", "beam_jammed", duration=3.0)
            self.assertTrue(release().success)
            emu.wait_for_event("stop", "fault_end", timeout=5.0)
            self.assertEqual(emu.events("line", "resubscribed"), [])
            # repaired: one release, one trolley past, the next held
            self.assertTrue(release().success)
            emu.wait_for_event("stop", "trolley_past", timeout=30.0)
            emu.wait_for_event("line", "unsubscribed", timeout=30.0,
                               where=lambda e: e["trolley"] == "b" and e["blocked_by"] == "stop stop")
            self.assertEqual([e["trolley"] for e in emu.events("stop", "trolley_past")], ["a"])

        run_once()
        with self.assertRaises(Refused):
            emu.inject("stop", "rusted")  # not a fault a stop declares
        emu.reset()
        self.assertEqual(emu.events("stop", "trolley_past"), [])
        run_once()  # the line started again: the same scenario holds


if __name__ == "__main__":
    rostest.rosrun("emulator", "line_scenario", StopScenario)
