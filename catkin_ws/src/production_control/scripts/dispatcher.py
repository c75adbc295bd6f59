#!/usr/bin/python3
"""The AGV dispatcher: assigns transports to the fleet. ~fetch brings an idle AGV to a task
area (the reply comes when it has docked there); ~deliver takes a loaded AGV to a free
unloading station and, once it has docked, tells that station's controller (on
/<station>_controller/agv_arrived); ~dismiss (Fetch with the AGV's name as requester) sends an
emptied AGV back to a free buffer area. Driving is the path followers' job (/<agv>_follower/go,
which plan with the planner and keep to the traffic manager's reservations)."""
import threading

import rospy
from emulator_msgs.srv import GoTo
from production_control.msg import Load
from production_control.srv import Deliver, DeliverResponse, Fetch, FetchResponse

from production_control.plant import stations


class Dispatcher:
    def __init__(self):
        st = stations()
        self.idle = {}                      # agv -> buffer it waits in
        for agv, buf in zip(st["agvs"], st["buffers"]):
            self.idle[agv] = buf
        self.buffers = list(st["buffers"])
        self.stations = {u["name"]: u["task_area"] for u in st["unloaders"]}
        self.station_busy = {name: False for name in self.stations}
        self.cv = threading.Condition()
        self.go = {}
        for agv in st["agvs"]:
            rospy.wait_for_service("/%s_follower/go" % agv)
            self.go[agv] = rospy.ServiceProxy("/%s_follower/go" % agv, GoTo)
        self.arrived = {name: rospy.Publisher("/%s_controller/agv_arrived" % name, Load, queue_size=4, latch=False)
                        for name in self.stations}
        self.trips = 0
        rospy.Service("~fetch", Fetch, self.fetch)
        rospy.Service("~deliver", Deliver, self.deliver)
        rospy.Service("~dismiss", Fetch, self.dismiss)

    def drive(self, agv, region):
        # a transport must happen: a failed trip (the traffic manager's timeout, a bumper) is
        # tried again until it succeeds, with a warning each time
        while not rospy.is_shutdown():
            r = self.go[agv](region=region)
            if r.success:
                self.trips += 1
                return
            rospy.logwarn("dispatcher: %s to %s failed (%s), again", agv, region, r.message)
            rospy.sleep(2.0)
        raise RuntimeError("%s could not reach %s: shutting down" % (agv, region))

    def fetch(self, req):
        with self.cv:
            while not self.idle and not rospy.is_shutdown():
                self.cv.wait(0.5)
            agv = sorted(self.idle)[0]
            del self.idle[agv]
        rospy.loginfo("dispatcher: %s to %s for %s", agv, req.area, req.requester)
        try:
            self.drive(agv, req.area)
        except RuntimeError as e:
            return FetchResponse(False, str(e), agv)
        return FetchResponse(True, "docked", agv)

    def deliver(self, req):
        load = req.load
        threading.Thread(target=self._deliver, args=(load,), daemon=True).start()
        return DeliverResponse(True, "on its way")

    def _deliver(self, load):
        with self.cv:
            while all(self.station_busy.values()) and not rospy.is_shutdown():
                self.cv.wait(0.5)
            station = sorted(n for n, busy in self.station_busy.items() if not busy)[0]
            self.station_busy[station] = True
        rospy.loginfo("dispatcher: %s with %s to %s", load.agv, list(load.workpieces), station)
        self.drive(load.agv, self.stations[station])
        self.arrived[station].publish(load)

    def dismiss(self, req):
        agv = req.requester
        threading.Thread(target=self._park, args=(agv, req.area), daemon=True).start()
        return FetchResponse(True, "going to a buffer", agv)

    def _park(self, agv, leaving):
        with self.cv:
            taken = set(self.idle.values()) | set(getattr(self, "_parking", {}).values())
            buf = [b for b in self.buffers if b not in taken][0]
            self._parking = getattr(self, "_parking", {})
            self._parking[agv] = buf
        self.drive(agv, buf)
        with self.cv:
            del self._parking[agv]
            self.idle[agv] = buf
            # the station is free once the AGV has left it: sending the next one in while it
            # still stands there would have the two wait on each other's floor cells
            for name, area in self.stations.items():
                if area == leaving:
                    self.station_busy[name] = False
            self.cv.notify_all()


if __name__ == "__main__":
    rospy.init_node("dispatcher")
    Dispatcher()
    rospy.spin()
