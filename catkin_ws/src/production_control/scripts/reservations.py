#!/usr/bin/python3
"""Device reservations: a controller holds a device (a turntable, a docked AGV, a PnF stop)
so that no other controller uses it at once. ~reserve waits until the device is free (first
come, first served) or the timeout; ~release frees it. A holder that dies keeps its devices
until it is restarted under the same name and releases them (or reserves them again: a holder
may reserve what it holds)."""
import threading

import rospy
from production_control.srv import Release, ReleaseResponse, Reserve, ReserveResponse
from std_msgs.msg import String


class Reservations:
    def __init__(self):
        self.held = {}                  # device -> owner
        self.cv = threading.Condition()
        self.queue = {}                 # device -> [owners waiting, in order]
        self.pub = rospy.Publisher("~held", String, queue_size=10, latch=True)
        rospy.Service("~reserve", Reserve, self.reserve)
        rospy.Service("~release", Release, self.release)
        self.publish()

    def publish(self):
        self.pub.publish(String(data=", ".join("%s: %s" % kv for kv in sorted(self.held.items()))))

    def reserve(self, req):
        if not req.device or not req.owner:
            return ReserveResponse(False, "device and owner must be named")
        end = rospy.get_time() + req.timeout if req.timeout > 0 else None
        with self.cv:
            q = self.queue.setdefault(req.device, [])
            q.append(req.owner)
            try:
                while True:
                    owner = self.held.get(req.device)
                    if (owner is None and q[0] == req.owner) or owner == req.owner:
                        self.held[req.device] = req.owner
                        self.publish()
                        return ReserveResponse(True, "%s holds %s" % (req.owner, req.device))
                    if rospy.is_shutdown() or (end is not None and rospy.get_time() > end):
                        return ReserveResponse(False, "%s is held by %s" % (req.device, owner))
                    self.cv.wait(0.1)
            finally:
                q.remove(req.owner)
                self.cv.notify_all()

    def release(self, req):
        with self.cv:
            owner = self.held.get(req.device)
            if owner != req.owner:
                return ReleaseResponse(False, "%s is held by %s, not %s" % (req.device, owner, req.owner))
            del self.held[req.device]
            self.publish()
            self.cv.notify_all()
        return ReleaseResponse(True, "released")


if __name__ == "__main__":
    rospy.init_node("reservations")
    Reservations()
    rospy.spin()
