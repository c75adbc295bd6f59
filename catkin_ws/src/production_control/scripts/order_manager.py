#!/usr/bin/python3
"""The order manager: reads the order list (~orders, a YAML file: a list of {type, count}),
hands CNC cells batches of one type (~next_job), counts workpieces reported hung on carriers
(~job_done) and publishes the progress on ~status (latched). A change of type between batches
is a changeover: the cell that gets it is told so."""
import threading

import rospy
from production_control.msg import OrderStatus
from production_control.srv import JobDone, JobDoneResponse, NextJob, NextJobResponse

from production_control.plant import load_yaml


class OrderManager:
    def __init__(self, path):
        spec = load_yaml(path)
        self.jobs = []
        for k, o in enumerate(spec["orders"]):
            if not isinstance(o, dict) or "type" not in o or int(o.get("count", 0)) < 1:
                raise ValueError("%s: order %d: needs type and a count of at least 1" % (path, k + 1))
            for i in range(int(o["count"])):
                self.jobs.append(("order_%d_%s_%d" % (k + 1, o["type"], i + 1), o["type"]))
        self.total = len(self.jobs)
        self.released, self.done = 0, set()
        self.last_type = {}
        self.changeovers = 0
        self.current = ""
        self.lock = threading.Lock()
        self.pub = rospy.Publisher("~status", OrderStatus, queue_size=1, latch=True)
        rospy.Service("~next_job", NextJob, self.next_job)
        rospy.Service("~job_done", JobDone, self.job_done)
        rospy.loginfo("order manager: %d workpieces in %d orders from %s", self.total, len(spec["orders"]), path)
        self.publish()

    def publish(self):
        self.pub.publish(OrderStatus(total=self.total, released=self.released, done=len(self.done),
                                     finished=len(self.done) >= self.total, current_type=self.current,
                                     changeovers=self.changeovers))

    def next_job(self, req):
        with self.lock:
            if not self.jobs:
                return NextJobResponse(has_job=False)
            kind = self.jobs[0][1]
            ids = []
            while self.jobs and self.jobs[0][1] == kind and len(ids) < max(1, req.max):
                ids.append(self.jobs.pop(0)[0])
            self.released += len(ids)
            change = req.cell in self.last_type and self.last_type[req.cell] != kind
            if kind != self.current and self.current:
                self.changeovers += 1
            self.current = kind
            self.last_type[req.cell] = kind
            self.publish()
            rospy.loginfo("order manager: %s gets %s %s%s", req.cell, len(ids), kind, " (changeover)" if change else "")
            return NextJobResponse(has_job=True, workpiece_type=kind, order_ids=ids, changeover=change)

    def job_done(self, req):
        with self.lock:
            self.done.add(req.order_id or req.workpiece)
            self.publish()
            rospy.loginfo("order manager: %s done (%s on %s): %d of %d", req.order_id, req.workpiece, req.carrier_stop,
                          len(self.done), self.total)
        return JobDoneResponse(ok=True)


if __name__ == "__main__":
    rospy.init_node("order_manager")
    OrderManager(rospy.get_param("~orders"))
    rospy.spin()
