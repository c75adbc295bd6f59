#!/usr/bin/python3
"""Ends a demonstrator run: when the order manager reports the order list finished, or at the
sim-time limit ~max_sim_time, it writes ~out/run_end.json (why, when, the order status) and
exits; the launch file marks it required, so the whole run stops with it."""
import json
import os

import rospy
from production_control.msg import OrderStatus

if __name__ == "__main__":
    rospy.init_node("run_monitor")
    limit = rospy.get_param("~max_sim_time", 1800.0)
    out = rospy.get_param("~out", "")
    status = {}
    rospy.Subscriber("/order_manager/status", OrderStatus, lambda m: status.update(
        total=m.total, done=m.done, finished=m.finished, changeovers=m.changeovers))
    while not rospy.is_shutdown() and rospy.get_time() == 0:
        rospy.sleep(0.1)  # the first /clock
    why = "interrupted"
    while not rospy.is_shutdown():
        if status.get("finished"):
            why = "orders done"
            break
        if rospy.get_time() > limit:
            why = "sim-time limit"
            break
        rospy.sleep(0.5)
    end = {"why": why, "sim_time": rospy.get_time(), "status": status}
    rospy.loginfo("run monitor: %s at %.1f s: %s", why, end["sim_time"], status)
    if out:
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "run_end.json"), "w") as f:
            json.dump(end, f, indent=1)
