#!/usr/bin/python3
"""A CNC cell's controller (~cell: its station name in the plant configuration): takes batches
of one workpiece type from the order manager (as many as an AGV layout holds), has the CNC
machine make them one by one into the box under its outlet, then turns the turntable so that
the box faces the loading robot and tells its controller (~box_ready). It turns again only
when the loading robot has emptied the box it serves (box_emptied), and holds the turntable's
reservation while turning, as the loading robot holds it while picking."""
import threading

import rospy
from emulator_msgs.msg import MachineState, TurntableState
from emulator_msgs.srv import Produce
from production_control.msg import Load
from production_control.srv import NextJob
from std_msgs.msg import String
from std_srvs.srv import Trigger

from production_control.plant import Latest, Peer, Reservations, find, stations


class Cell:
    def __init__(self, name):
        st = stations()
        self.cfg = find(st["cells"], name)
        self.name = name
        self.batch = len(self.cfg["layout_slots_base"])
        self.changeover_time = rospy.get_param("~changeover_time", 5.0)
        cnc, tt = self.cfg["cnc"], self.cfg["turntable"]
        rospy.wait_for_service("/%s/produce" % cnc)
        self.produce = rospy.ServiceProxy("/%s/produce" % cnc, Produce)
        self.rotate = rospy.ServiceProxy("/%s/rotate" % tt, Trigger)
        self.machine = Latest("/%s/state" % cnc, MachineState)
        self.table = Latest("/%s/state" % tt, TurntableState)
        rospy.wait_for_service("/order_manager/next_job")
        self.next_job = Peer("/order_manager/next_job", NextJob)
        self.res = Reservations(name)
        self.ready_pub = rospy.Publisher("~box_ready", Load, queue_size=1, latch=True)
        self.robot_side_full = False
        self.cv = threading.Condition()
        rospy.Subscriber("~box_emptied", String, self.on_emptied)

    def on_emptied(self, msg):
        with self.cv:
            self.robot_side_full = False
            self.cv.notify_all()

    def make(self, kind, order_id):
        while True:
            m = self.machine.wait(lambda m: m.state == "idle")
            before = m.produced
            r = self.produce(workpiece_type=kind, order_id=order_id)
            if r.accepted:
                break
            # a machine that broke down between its idle state and the order takes it again
            # once repaired; any other refusal is this controller's mistake
            if self.machine.wait(lambda m: m.state == "broken_down", timeout=1.0) is None:
                raise RuntimeError("%s: %s refused %s: %s" % (self.name, self.cfg["cnc"], order_id, r.message))
            rospy.logwarn("%s: %s is broken down; %s waits for the repair", self.name, self.cfg["cnc"], order_id)
        # a breakdown while machining pauses the job (state broken_down), which then resumes
        self.machine.wait(lambda m: m.produced > before and m.state == "idle")
        rospy.sleep(1.0)  # the drop: it falls and settles in the box

    def hand_over(self, kind, order_ids):
        with self.cv:
            while self.robot_side_full and not rospy.is_shutdown():
                self.cv.wait(0.2)
        with self.res.hold(self.cfg["turntable"]):
            turns = self.table.wait().turns
            r = self.rotate()
            if not r.success:
                raise RuntimeError("%s: turntable refused: %s" % (self.name, r.message))
            t = self.table.wait(lambda m: m.turns > turns and not m.turning)
        with self.cv:
            self.robot_side_full = True
        self.ready_pub.publish(Load(workpiece_type=kind, order_ids=order_ids, workpieces=[t.box_at_robot]))
        rospy.loginfo("%s: %d %s ready in %s", self.name, len(order_ids), kind, t.box_at_robot)

    def run(self):
        while not rospy.is_shutdown():
            job = self.next_job(cell=self.name, max=self.batch)
            if not job.has_job:
                rospy.sleep(2.0)
                continue
            if job.changeover:
                rospy.loginfo("%s: changeover to %s", self.name, job.workpiece_type)
                rospy.sleep(self.changeover_time)  # the machine's program and tooling change
            for oid in job.order_ids:
                self.make(job.workpiece_type, oid)
            self.hand_over(job.workpiece_type, list(job.order_ids))


if __name__ == "__main__":
    rospy.init_node("cell_controller")
    Cell(rospy.get_param("~cell")).run()
