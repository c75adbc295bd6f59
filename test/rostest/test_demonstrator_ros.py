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
import xmlrpc.client

import rosgraph
import rospy
import rostest
from production_control.msg import OrderStatus

from demonstrator_checks import problems, read_events
from ros_helpers import Collector

CONTROLLERS = ["order_manager", "cell_1_controller", "cell_2_controller", "loader_1_controller", "loader_2_controller",
               "dispatcher", "unload_1_controller", "unload_2_controller", "pnf_controller", "reservations",
               "motion_controller", "planner", "traffic_manager", "agv_1_follower", "agv_2_follower", "agv_3_follower"]


class Demonstrator(unittest.TestCase):
    def test_the_short_order_list_runs_to_completion(self):
        rospy.init_node("test_demonstrator")
        status = Collector("/order_manager/status", OrderStatus)
        # every controller is a node of its own, in a process of its own
        time.sleep(5.0)
        master = rosgraph.Master("/test_demonstrator")
        pids = {}
        for name in CONTROLLERS:
            api = master.lookupNode("/" + name)
            pids[name] = xmlrpc.client.ServerProxy(api).getPid("/test_demonstrator")[2]
        self.assertEqual(len(set(pids.values())), len(CONTROLLERS), pids)
        # mid-run, the PnF controller dies; roslaunch starts it again
        self.assertTrue(status.wait_for(lambda ms: ms and ms[-1].done >= 2, timeout=600), "no progress")
        os.kill(pids["pnf_controller"], signal.SIGKILL)
        deadline = time.time() + 60
        new_pid = pids["pnf_controller"]
        while time.time() < deadline and new_pid == pids["pnf_controller"]:
            time.sleep(1.0)
            try:
                new_pid = xmlrpc.client.ServerProxy(master.lookupNode("/pnf_controller")).getPid(
                    "/test_demonstrator")[2]
            except Exception:
                pass  # not back yet
        self.assertNotEqual(new_pid, pids["pnf_controller"], "the PnF controller did not come back")
        done = status.wait_for(lambda ms: ms and ms[-1].finished, timeout=850)
        self.assertTrue(done, "orders not done: %s" % (status.msgs[-1] if status.msgs else "no status"))
        st = status.msgs[-1]
        self.assertEqual((st.total, st.done), (6, 6))
        self.assertGreaterEqual(st.changeovers, 1)
        # the core's event log, complete from the first frame (flushed every frame)
        time.sleep(1.0)
        events = read_events(rospy.get_param("~events"))
        self.assertEqual(problems(events, 6), [])


if __name__ == "__main__":
    rostest.rosrun("emulator", "test_demonstrator_ros", Demonstrator)
