#!/usr/bin/python3
"""rostest, step mode: a scenario driven through ROS, then /emulator/reset and the same inputs
at the same frames of the new run: the event log of the second run is the first's, event for
event, apart from the time offset. ~scenario: pnf (the paper's 16 steps with a jammed beam on
top) or cnc (the CNC cell's order, drop, turn, and a breakdown while machining). Also the
reset and fault services' refusals."""
import rospy
import rostest
from emulator_msgs.scenario import Emulator, Refused, read_event_log, since_reset
from emulator_msgs.srv import Produce
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from std_srvs.srv import SetBool, Trigger

from ros_helpers import Collector, Scenario


class Script:
    """Inputs given at frames: recorded while the first run is driven by what happens, then
    replayed at exactly those frames."""

    def __init__(self, emu, log_path):
        self.emu, self.log_path = emu, log_path
        self.inputs = []  # (frames stepped before it, what, call)
        self.since = 0

    def log(self):
        return since_reset(read_event_log(self.log_path))

    def step(self, frames):
        self.emu.step(frames)
        self.since += frames

    def until(self, cond, what, max_frames=6000, chunk=5):
        for _ in range(max_frames // chunk):
            self.step(chunk)
            if cond(self.log()):
                return
        raise AssertionError("never happened: " + what)

    def give(self, what, call):
        self.inputs.append((self.since, what, call))
        self.since = 0
        return call()

    def replay(self):
        for frames, what, call in self.inputs:
            if frames:
                self.emu.step(frames)
            call()
        self.emu.step(self.since)  # as many frames after the last input as the first run had


def has(log, device, event, **fields):
    return any(e["device"] == device and e["event"] == event and all(e.get(k) == v for k, v in fields.items())
               for e in log)


def pnf_first_run(s):
    block = rospy.ServiceProxy("/stop_1/block", SetBool)
    release = rospy.ServiceProxy("/stop_1/release_one", Trigger)
    s.step(1)
    s.give("block", lambda: block(True))
    s.until(lambda log: has(log, "pnf", "unsubscribed", trolley="t1"), "t1 held at the beam")
    s.until(lambda log: has(log, "pnf", "unsubscribed", trolley="t2"), "t2 behind t1")
    s.give("release one", lambda: release())
    s.until(lambda log: has(log, "stop_1", "trolley_past"), "t1 past")
    s.until(lambda log: [e["trolley"] for e in log if e["event"] == "unsubscribed"][-1:] == ["t2"]
            and len([e for e in log if e["event"] == "unsubscribed" and e["trolley"] == "t2"]) == 2, "t2 held")
    # a jammed beam takes the command and holds t2 all the same, for 2 s
    s.give("jam", lambda: s.emu.inject("stop_1", "beam_jammed", duration=2.0))
    s.give("release while jammed", lambda: release())
    s.step(300)
    s.give("release after the repair", lambda: release())
    return 200


def cnc_first_run(s):
    produce = rospy.ServiceProxy("/cnc_1/produce", Produce)
    rotate = rospy.ServiceProxy("/tt_1/rotate", Trigger)
    s.step(1)
    s.give("order 1", lambda: produce(workpiece_type="bracket", order_id="order-1"))
    s.until(lambda log: has(log, "workpieces", "frozen"), "order 1 frozen in the box")
    s.give("turn", lambda: rotate())
    s.until(lambda log: has(log, "tt_1", "rotate_done"), "the turn")
    s.give("order 2", lambda: produce(workpiece_type="plate", order_id="order-2"))
    s.step(100)
    s.give("breakdown", lambda: s.emu.inject("cnc_1", "breakdown", duration=3.0))
    s.until(lambda log: has(log, "cnc_1", "dropped", order="order-2"), "order 2 made after the repair")
    return 300


class ResetRepeats(Scenario):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("reset_test")

    def step_1_the_same_inputs_after_a_reset_give_the_same_event_log(self):
        emu = Emulator()
        self.assertTrue(emu.steps_on_request, "run the emulator with --mode step")
        s = Script(emu, rospy.get_param("~events"))
        tail = {"pnf": pnf_first_run, "cnc": cnc_first_run}[rospy.get_param("~scenario")](s)
        s.step(tail)
        first = [e for e in s.log() if e["frame"] >= 1]  # the start and the configuration are frame 0
        emu.reset()
        s.replay()
        second = s.log()
        self.assertGreater(len(first), 10)
        self.assertTrue(any(e["event"] == "fault_begin" for e in first))
        for i, (a, b) in enumerate(zip(first, second)):
            self.assertEqual(a, b, "event %d of the run" % i)
        self.assertEqual(len(first), len(second))

    def step_2_refusals_name_what_is_wrong(self):
        emu = Emulator()
        with self.assertRaisesRegex(Refused, "no device 'ghost'"):
            emu.inject("ghost", "stopped")
        with self.assertRaisesRegex(Refused, "has no fault 'melted'"):
            emu.inject(rospy.get_param("~a_device"), "melted")
        with self.assertRaisesRegex(Refused, "no device 'ghost'"):
            emu.reset_device("ghost")
        with self.assertRaisesRegex(Refused, "does not suffer"):
            emu.clear(rospy.get_param("~a_device"), "stopped")
        emu.reset_device(rospy.get_param("~a_device"))  # accepted
        frame, _ = emu.step(2)
        self.assertGreater(frame, 0)

    def step_3_diagnostics_show_a_faulted_device_at_error_while_it_lasts(self):
        emu = Emulator()
        device = rospy.get_param("~a_device")
        fault = rospy.get_param("~a_fault")
        diag = Collector("/diagnostics", DiagnosticArray)

        def status():  # the device's status in the last report
            n = len(diag.msgs)
            emu.step(110)  # diagnostics are said once a second of sim time
            diag.wait_for(lambda m: len(m) > n, timeout=5)
            return [s for s in diag.msgs[-1].status if s.name == "emulator: " + device][0]
        emu.inject(device, fault)  # until cleared
        st = status()
        self.assertEqual(st.level, DiagnosticStatus.ERROR)
        self.assertIn(fault, st.message)
        emu.clear(device)
        self.assertEqual(status().level, DiagnosticStatus.OK)


if __name__ == "__main__":
    rostest.rosrun("emulator", "reset_test", ResetRepeats)
