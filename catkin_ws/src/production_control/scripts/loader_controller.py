#!/usr/bin/python3
"""A loading robot's controller (~cell): when its cell says a box is ready, it has the
dispatcher bring an AGV to its task area, locates the workpieces in the box with the cell's
camera, picks each and places it on a slot of the AGV's layout, and sends the loaded AGV on
with where each workpiece lies in the AGV's own frame. It holds the turntable while picking."""
import numpy as np
import rospy
from emulator_msgs.srv import Locate
from geometry_msgs.msg import PoseStamped
from production_control.msg import Load
from production_control.srv import Deliver, Fetch
from std_msgs.msg import String

from production_control.plant import (Arm, Peer, Latest, Reservations, find, matrix_pose, pose_matrix, stations,
                                      yaw_matrix)

GRASP_ABOVE = 0.025    # the tcp above a workpiece's origin when it grasps: fingertips 1 cm clear
# and when it lets go on an AGV: 1 mm into the plate, so it freezes there at once, exactly where the layout says
RELEASE_ABOVE = 0.024


class Loader:
    def __init__(self, cell):
        st = stations()
        self.cfg = find(st["cells"], cell)
        self.cell = cell
        self.arm = Arm(self.cfg["robot"])
        self.base = yaw_matrix(*self.cfg["robot_base"])
        self.locate = rospy.ServiceProxy("/%s/locate" % self.cfg["camera"], Locate)
        rospy.wait_for_service("/dispatcher/fetch")
        self.fetch = Peer("/dispatcher/fetch", Fetch)
        self.deliver = Peer("/dispatcher/deliver", Deliver)
        self.res = Reservations(self.cfg["robot"])
        self.emptied = rospy.Publisher("/%s_controller/box_emptied" % cell, String, queue_size=1)
        self.ready = Latest("/%s_controller/box_ready" % cell, Load)
        self.done_batches = 0

    def most_visible(self, kind):
        """The workpiece of `kind` the camera sees best, or None: picking one may uncover the next."""
        for _ in range(10):
            r = self.locate(workpiece_type=kind, frame=self.arm.base)
            seen = sorted((w for w in r.workpieces if w.visible_fraction > 0.1), key=lambda w: -w.visible_fraction)
            if seen:
                return seen[0]
            rospy.sleep(0.5)
        return None

    def load(self, batch):
        kind, n = batch.workpiece_type, len(batch.order_ids)
        f = self.fetch(area=self.cfg["task_area"], requester=self.cfg["robot"])
        if not f.success:
            raise RuntimeError("%s: no AGV: %s" % (self.cell, f.message))
        agv = f.agv
        agv_pose = rospy.wait_for_message("/%s/pose" % agv, PoseStamped, timeout=10).pose
        names, slots = [], []
        with self.res.hold(self.cfg["turntable"]):
            for k in range(n):
                w = self.most_visible(kind)
                if w is None:
                    rospy.logerr("%s: the camera sees no %s for slot %d of %d", self.cell, kind, k + 1, n)
                    break
                p = w.pose.position
                slot = np.array(self.cfg["layout_slots_base"][k])
                names.append(self.arm.pick_place([p.x, p.y, p.z + GRASP_ABOVE], slot + [0, 0, RELEASE_ABOVE],
                                                 approach=0.2))
                # the slot in the AGV's frame, from where its localizer says it stands
                t = np.eye(4)
                t[:3, 3] = slot
                slots.append(matrix_pose(np.linalg.inv(pose_matrix(agv_pose)) @ self.base @ t))
        self.emptied.publish(String(data=batch.workpieces[0] if batch.workpieces else ""))
        r = self.deliver(Load(agv=agv, workpiece_type=kind, workpieces=names, order_ids=list(batch.order_ids),
                              slots=slots))
        if not r.accepted:
            raise RuntimeError("%s: dispatcher refused the load: %s" % (self.cell, r.message))
        rospy.loginfo("%s: %s loaded with %s", self.cell, agv, names)

    def run(self):
        seen = None
        while not rospy.is_shutdown():
            b = self.ready.wait(lambda m: m is not seen)
            if b is None:
                break
            seen = b
            self.load(b)


if __name__ == "__main__":
    rospy.init_node("loader_controller")
    Loader(rospy.get_param("~cell")).run()
