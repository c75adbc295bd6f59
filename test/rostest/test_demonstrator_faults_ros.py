#!/usr/bin/python3
"""The demonstrator survives what a plant survives: with the scheduled faults of
models/demonstrator/faults.yaml the short order list still completes, every workpiece machined
ends on a carrier's hook (none lost, none twice), each fault began and (but the stuck sensor)
ended as planned, the broken machine took no order and its work went on after the repair, and
the run summary lists the faults with their downtime."""
import os
import subprocess
import time
import unittest

import rospy
import rostest
from production_control.msg import OrderStatus

from demonstrator_checks import breakdown_problems, finished_by, problems, read_events
from emulator.event_log import fault_spans
from ros_helpers import Collector

HERE = os.path.dirname(os.path.realpath(__file__))


class DemonstratorWithFaults(unittest.TestCase):
    def test_the_order_list_completes_through_the_faults(self):
        rospy.init_node("test_demonstrator_faults")
        status = Collector("/order_manager/status", OrderStatus)
        out = rospy.get_param("~out")
        finished_by(self, status, rospy.get_param("~sim_time_limit"), out)
        st = status.msgs[-1]
        self.assertEqual((st.total, st.done), (6, 6))
        time.sleep(1.0)  # the log is flushed every frame
        events = read_events(os.path.join(out, "events.jsonl"))
        self.assertEqual(problems(events, 6), [])
        spans = {(f["device"], f["fault"]): f for f in fault_spans(events)}
        self.assertEqual(set(spans), {("cnc_1", "breakdown"), ("agv_2", "drive_failure"),
                                      ("pnf_sensor_1", "stuck_on")}, spans)
        self.assertAlmostEqual(spans[("cnc_1", "breakdown")]["begin"], 7.0, delta=0.05)
        self.assertAlmostEqual(spans[("cnc_1", "breakdown")]["lasted"], 60.0, delta=0.05)
        self.assertAlmostEqual(spans[("agv_2", "drive_failure")]["lasted"], 30.0, delta=0.05)
        self.assertIsNone(spans[("pnf_sensor_1", "stuck_on")]["end"])  # stuck to the end
        self.assertEqual(breakdown_problems([e for e in events if e["device"] == "cnc_1"]), [])
        # the stuck sensor said nothing of the carriers that came and went
        self.assertEqual([e for e in events if e["device"] == "pnf_sensor_1" and e["event"] == "presence"
                          and e["t"] > 5.0 and not e.get("fault")], [])
        # the summary says what was broken and for how long
        summary = subprocess.run(["/usr/bin/python3", os.path.join(HERE, "../../scripts/summarize_run.py"), out],
                                 capture_output=True, text=True, timeout=120)
        self.assertEqual(summary.returncode, 0, summary.stderr)
        self.assertIn("faults: 3", summary.stdout)
        self.assertIn("cnc_1 breakdown (schedule) from 7.0 s to 67.0 s, over: 60.0 s", summary.stdout)


if __name__ == "__main__":
    rostest.rosrun("emulator", "test_demonstrator_faults_ros", DemonstratorWithFaults)
