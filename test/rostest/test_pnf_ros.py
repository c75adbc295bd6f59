#!/usr/bin/python3
"""rostest: the paper's 16 steps of two trolleys approaching a PnF stop (section 5.1.1), each
step asserted through what ROS shows: the stop's state, the presence sensor, the event log
(which trolley is subscribed) and /tf. Then bad commands."""
import json
import math
import unittest

import rospy
import rostest
from emulator_msgs.msg import Event, PnfStopState
from emulator_msgs.srv import Step
from std_msgs.msg import Bool, Float64
from std_srvs.srv import SetBool, Trigger
from tf2_msgs.msg import TFMessage

from ros_helpers import Collector, wait_service


class PnfScenario(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("pnf_scenario_test")
        cls.events = Collector("/emulator/events", Event)
        cls.state = Collector("/stop_1/state", PnfStopState)
        cls.presence = Collector("/sensor_1/presence", Bool)
        cls.tf = Collector("/tf", TFMessage)
        cls.step = wait_service("/emulator/step", Step)
        cls.block = wait_service("/stop_1/block", SetBool)
        cls.release_one = wait_service("/stop_1/release_one", Trigger)
        cls.release_empty = wait_service("/stop_2/release_one", Trigger)
        cls.speed = rospy.Publisher("/pnf/set_speed", Float64, queue_size=1, latch=True)
        cls.frame = 0

    # -- helpers ---------------------------------------------------------------------------
    def advance(self, frames):
        r = self.step(frames=frames)
        self.assertTrue(r.success, r.message)
        self.__class__.frame = r.frame
        return r

    def trolley_events(self, kind):
        return [(json.loads(e.fields_json)["trolley"], json.loads(e.fields_json).get("blocked_by", ""))
                for e in self.events.msgs if e.device == "pnf" and e.event == kind]

    def step_until(self, cond, what, max_frames=3000, chunk=5):
        for _ in range(max_frames // chunk):
            self.advance(chunk)
            if self.events.wait_for(lambda m: cond(), timeout=0.05):
                return
        self.fail("never happened: " + what)

    def frames_moving_over(self, frames):
        """The tf frames whose transform changed during the next `frames` frames (after `frames`
        to settle). Stationary frames are on /tf too, refreshed once a second."""
        self.advance(frames)
        n = len(self.tf.msgs)
        r = self.advance(frames)
        # /tf arrives on its own connection, after the step's reply: wait for the window's end
        self.tf.wait_for(lambda m: len(m) > n and m[-1].transforms and
                         m[-1].transforms[0].header.stamp.to_sec() >= r.sim_time - 0.06, timeout=5)
        seen = {}
        for m in self.tf.msgs[n:]:
            for t in m.transforms:
                v = t.transform.translation
                seen.setdefault(t.child_frame_id, set()).add((round(v.x, 9), round(v.y, 9), round(v.z, 9)))
        return {f for f, poses in seen.items() if len(poses) > 1}

    def last_state(self):
        self.assertTrue(self.state.wait_for(lambda m: len(m) > 0))
        return self.state.msgs[-1]

    def wait_state(self, pred, what):
        self.assertTrue(self.state.wait_for(lambda m: m and pred(m[-1]), timeout=10),
                        what + ": " + str(self.last_state()))

    # -- the scenario: one run from the scene's start, in this order ----------------------
    def test_sixteen_steps_then_bad_commands(self):
        self.sixteen_steps()
        self.bad_commands()

    def sixteen_steps(self):
        self.advance(1)
        self.wait_state(lambda s: not s.beam_in and not s.holding, "initially out and empty")
        # (1) production control orders the stop into blocking; (2) the beam goes in
        r = self.block(True)
        self.assertTrue(r.success, r.message)
        self.advance(1)
        self.wait_state(lambda s: s.beam_in, "(2) beam in")
        # (3) the first trolley meets the beam, (4) and unsubscribes from the chain
        self.step_until(lambda: ("t1", "stop stop_1") in self.trolley_events("unsubscribed"), "(3-4) t1 blocked")
        self.wait_state(lambda s: s.holding and s.held_trolley == "t1", "(4) t1 held")
        self.assertEqual(self.trolley_events("unsubscribed"), [("t1", "stop stop_1")])  # t2 still subscribed
        # (5) the second trolley meets the rear of the first, (6) and unsubscribes
        self.step_until(lambda: ("t2", "trolley t1") in self.trolley_events("unsubscribed"), "(5-6) t2 blocked by t1")
        self.assertTrue(self.presence.wait_for(lambda m: m and m[-1].data is False))
        # both stand still: their frames are no longer on /tf
        moved = self.frames_moving_over(50)
        self.assertNotIn("pnf/t1", moved)
        self.assertNotIn("pnf/t2", moved)
        # (7) production control orders release of one trolley; (8) the beam retracts
        r = self.release_one()
        self.assertTrue(r.success, r.message)
        self.assertIn("t1", r.message)
        self.advance(1)
        self.wait_state(lambda s: not s.beam_in and s.releasing, "(8) beam out, releasing")
        # (9) the first trolley's interference has cleared, (10) it resubscribes
        self.assertTrue(self.events.wait_for(lambda m: ("t1", "") in self.trolley_events("resubscribed"), timeout=5))
        self.assertNotIn(("t2", ""), self.trolley_events("resubscribed"))
        # (11) as the first moves away the second's interference clears, (12) it resubscribes
        self.step_until(lambda: ("t2", "") in self.trolley_events("resubscribed"), "(11-12) t2 resubscribed")
        # (13) the presence sensor sees the first trolley, then sees it completely past
        self.step_until(lambda: [m.data for m in self.presence.msgs][-2:] == [True, False], "(13) t1 past the sensor")
        # (14) the stop re-inserts its beam
        self.advance(1)
        self.wait_state(lambda s: s.beam_in and not s.releasing, "(14) beam in again")
        # (15) the second trolley meets the beam, (16) and unsubscribes
        self.step_until(lambda: ("t2", "stop stop_1") in self.trolley_events("unsubscribed"),
                        "(15-16) t2 blocked by the beam")
        self.wait_state(lambda s: s.holding and s.held_trolley == "t2" and s.releases == 1, "(16) t2 held")
        # final: the first trolley moves on downstream, the second is held at the stop
        moved = self.frames_moving_over(50)
        self.assertIn("pnf/t1", moved)
        self.assertNotIn("pnf/t2", moved)

    def bad_commands(self):
        r = self.release_empty()
        self.assertFalse(r.success)
        self.assertIn("beam is out", r.message)

        def bad_count():
            return len([e for e in self.events.msgs if e.event == "bad_command" and e.device == "pnf"])
        # one at a time: the publisher's queue holds one, so a second sent at once can replace the first
        self.speed.publish(Float64(data=math.nan))
        self.step_until(lambda: bad_count() >= 1, "a bad_command event for a NaN speed", max_frames=200, chunk=1)
        self.speed.publish(Float64(data=-1.0))
        self.step_until(lambda: bad_count() >= 2, "a bad_command event for a negative speed", max_frames=200, chunk=1)
        bad = [json.loads(e.fields_json)["error"] for e in self.events.msgs
               if e.event == "bad_command" and e.device == "pnf"]
        self.assertTrue(bad, "no bad_command event for a NaN speed")
        self.assertIn("speed: must be finite, not nan", bad[0])
        self.assertIn("speed: must be in [0, 10], not -1", bad[1])
        # the emulator runs on
        before = self.frame
        self.advance(10)
        self.assertEqual(self.frame, before + 10)


if __name__ == "__main__":
    rostest.rosrun("emulator", "pnf_scenario", PnfScenario)
