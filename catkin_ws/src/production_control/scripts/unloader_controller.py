#!/usr/bin/python3
"""An unloading robot's controller (~station): when the dispatcher reports a loaded AGV docked
at its task area, it waits for an empty carrier held at its PnF stop, takes each workpiece off
the AGV (where the loading robot's layout says it lies, from where the AGV's localizer says it
stands) and hangs it on the carrier's hook, reports it done to the order manager, has the PnF
controller send the filled carrier on and, when the AGV is empty, dismisses it."""
import numpy as np
import rospy
from emulator_msgs.msg import PnfStopState
from geometry_msgs.msg import PoseStamped
from production_control.msg import Load
from production_control.srv import Fetch, JobDone, SendOn
from std_msgs.msg import Bool, String

from production_control.plant import Arm, Peer, Latest, Reservations, find, pose_matrix, stations, yaw_matrix

GRASP_ABOVE = 0.025  # as the loading robot grasps: fingertips 1 cm above the AGV's plate
HANG_ABOVE = 0.025   # the workpiece's origin on the hook pin's axis: let go, it touches it whatever its shape
SETTLE = 0.2         # s after the stop is reserved before its state is trusted


class Unloader:
    def __init__(self, station):
        st = stations()
        self.cfg = find(st["unloaders"], station)
        self.station = station
        self.arm = Arm(self.cfg["robot"])
        self.base_inv = np.linalg.inv(yaw_matrix(*self.cfg["robot_base"]))
        self.stop = Latest("/%s/state" % self.cfg["stop"], PnfStopState)
        self.presence = Latest("/%s/presence" % self.cfg["sensor"], Bool)
        self.empty = Latest("/pnf_controller/%s/empty_carrier" % self.cfg["stop"], String)
        self.send_on = Peer("/pnf_controller/%s/send_on" % self.cfg["stop"], SendOn)
        self.job_done = Peer("/order_manager/job_done", JobDone)
        self.dismiss = Peer("/dispatcher/dismiss", Fetch)
        self.res = Reservations(self.cfg["robot"])
        self.loads = []
        rospy.Subscriber("~agv_arrived", Load, lambda m: self.loads.append(m), queue_size=4)

    def unload(self, load):
        agv_world = pose_matrix(rospy.wait_for_message("/%s/pose" % load.agv, PoseStamped, timeout=10).pose)
        with self.res.hold(load.agv):
            for name, oid, slot in zip(load.workpieces, load.order_ids, load.slots):
                while True:
                    # an empty carrier at the stop (the PnF controller knows which are filled),
                    # then the stop reserved, and the carrier still the same one
                    carrier = self.empty.wait(lambda m: m.data != "").data
                    self.res.reserve(self.cfg["stop"])
                    # the PnF controller gives the stop up once its state shows what it did with
                    # it; that state reaches this node a moment later than the controller
                    rospy.sleep(SETTLE)
                    stop = self.stop.msg
                    if (self.empty.msg.data == carrier and stop.holding and not stop.releasing
                            and stop.held_trolley == carrier
                            and self.presence.wait(lambda p: p.data, timeout=2.0)):
                        break
                    self.res.release(self.cfg["stop"])
                    rospy.sleep(0.2)
                try:
                    at = (self.base_inv @ agv_world @ pose_matrix(slot))[:3, 3]
                    hook = np.array(self.cfg["hook_base"]) + [0, 0, HANG_ABOVE]
                    got = self.arm.pick_place(at + [0, 0, GRASP_ABOVE], hook, approach=0.15)
                    r = self.send_on(trolley=carrier)
                    if not r.success:  # the PnF controller does not know this carrier is filled
                        rospy.logerr("%s: send on refused: %s", self.station, r.message)
                finally:
                    self.res.release(self.cfg["stop"])
                self.job_done(order_id=oid, workpiece=got, carrier_stop="%s (%s)" % (self.cfg["stop"], carrier))
                rospy.loginfo("%s: %s (%s) hung on %s", self.station, got, oid, carrier)
        self.dismiss(area=self.cfg["task_area"], requester=load.agv)

    def run(self):
        while not rospy.is_shutdown():
            if self.loads:
                self.unload(self.loads.pop(0))
            else:
                rospy.sleep(0.2)


if __name__ == "__main__":
    rospy.init_node("unloader_controller")
    Unloader(rospy.get_param("~station")).run()
