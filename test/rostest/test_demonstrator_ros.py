#!/usr/bin/python3
"""The demonstrator through ROS: the short order list runs to completion; every workpiece
machined ends frozen onto a carrier's hook, one per carrier, none is lost or made twice; no AGV's bumper was
ever pressed; every controller ran as a node of its own (a process of its own); and the PnF
controller, killed mid-run (SIGKILL) and respawned by roslaunch, carries on: the run still
completes."""
import os
import signal
import time
import unittest

import rospy
import rostest
from production_control.msg import OrderStatus

from demonstrator_checks import CONTROLLERS, finished_by, problems, read_events, where_it_stands
from ros_helpers import Collector, node_pid


class Demonstrator(unittest.TestCase):
    def test_the_short_order_list_runs_to_completion(self):
        rospy.init_node("test_demonstrator")
        status = Collector("/order_manager/status", OrderStatus)
        # every controller is a node of its own, in a process of its own
        time.sleep(5.0)
        pids = {name: node_pid("/test_demonstrator", "/" + name) for name in CONTROLLERS}
        self.assertEqual(len(set(pids.values())), len(CONTROLLERS), pids)
        # mid-run, the PnF controller dies; roslaunch starts it again
        events_file = rospy.get_param("~events")
        if not status.wait_for(lambda ms: ms and ms[-1].done >= 2, timeout=120):
            self.fail("no progress: %s" % where_it_stands(os.path.dirname(events_file)))
        os.kill(pids["pnf_controller"], signal.SIGKILL)
        deadline = time.time() + 60
        new_pid = pids["pnf_controller"]
        while time.time() < deadline and new_pid == pids["pnf_controller"]:
            time.sleep(1.0)
            try:
                new_pid = node_pid("/test_demonstrator", "/pnf_controller")
            except Exception:
                pass  # not back yet
        self.assertNotEqual(new_pid, pids["pnf_controller"], "the PnF controller did not come back")
        finished_by(self, status, rospy.get_param("~sim_time_limit"), os.path.dirname(events_file))
        st = status.msgs[-1]
        self.assertEqual((st.total, st.done), (6, 6))
        self.assertGreaterEqual(st.changeovers, 1)
        # the core's event log, complete from the first frame (flushed every frame)
        time.sleep(1.0)
        events = read_events(events_file)
        self.assertEqual(problems(events, 6), [])


if __name__ == "__main__":
    rostest.rosrun("emulator", "test_demonstrator_ros", Demonstrator)
