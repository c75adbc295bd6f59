#!/usr/bin/python3
"""traffic_manager: floor-cell reservations so that several AGVs never collide.

  rosrun agv_navigation traffic_manager.py [_cell:=0.25 _margin:=0.25]

~reserve (emulator_msgs/Reserve): the cells a path sweeps (its footprint, inflated by ~margin,
at every pose) are granted when no other AGV holds any of them; until then the request waits,
in order of arrival, so a request never overtakes an earlier one that wants the same cells.
~release (emulator_msgs/Release): an AGV keeps only the cells under its footprint where it
stands (a parked AGV is an obstacle until it leaves). A follower releases once when it starts,
so that an AGV that never moved is known where it stands too.
~parked (emulator_msgs/Parked): the cells held by AGVs not on a trip, as squares grown by
~margin: a path planned clear of them sweeps cells that can be granted, so nobody waits for
an AGV that stays where it is (it may be waiting, itself, for the one that wants to pass).
"""
import math
import threading

import rospy
from emulator_msgs.msg import Footprint
from emulator_msgs.srv import Parked, ParkedResponse, Release, ReleaseResponse, Reserve, ReserveResponse
from geometry_msgs.msg import Pose2D

from agv_navigation.steering import yaw_of


class TrafficManager:
    def __init__(self):
        self.cell = rospy.get_param("~cell", 0.25)
        self.margin = rospy.get_param("~margin", 0.25)
        self.held = {}       # cell -> agv
        self.queue = []      # waiting requests, in order of arrival: (ticket, agv, cells)
        self.ticket = 0
        self.on_trip = set()  # AGVs granted a path and not yet released
        self.cv = threading.Condition()
        rospy.Service("~reserve", Reserve, self.on_reserve)
        rospy.Service("~release", Release, self.on_release)
        rospy.Service("~parked", Parked, self.on_parked)

    def footprint_cells(self, x, y, yaw, length, width):
        hl, hw = length / 2 + self.margin, width / 2 + self.margin
        c, s = math.cos(yaw), math.sin(yaw)
        step = self.cell / 2
        out = set()
        nu, nv = int(math.ceil(2 * hl / step)), int(math.ceil(2 * hw / step))
        for i in range(nu + 1):
            for j in range(nv + 1):
                u, v = -hl + 2 * hl * i / nu, -hw + 2 * hw * j / nv
                out.add((int(math.floor((x + c * u - s * v) / self.cell)),
                         int(math.floor((y + s * u + c * v) / self.cell))))
        return out

    def free_for(self, agv, cells):
        return all(self.held.get(c, agv) == agv for c in cells)

    def on_reserve(self, req):
        cells = set()
        for p in req.path.poses:
            cells |= self.footprint_cells(p.pose.position.x, p.pose.position.y, yaw_of(p.pose.orientation),
                                          req.length, req.width)
        timeout = req.timeout or 120.0
        with self.cv:
            self.ticket += 1
            me = (self.ticket, req.agv, cells)
            self.queue.append(me)
            deadline = rospy.get_time() + timeout
            while True:
                # first in line among those who want any of these cells, and the cells are free
                ahead = [q for q in self.queue if q[0] < me[0] and q[2] & cells and q[1] != req.agv]
                if not ahead and self.free_for(req.agv, cells):
                    for c in cells:
                        self.held[c] = req.agv
                    self.on_trip.add(req.agv)
                    self.queue.remove(me)
                    self.cv.notify_all()
                    return ReserveResponse(granted=True, message="granted", cells=len(cells))
                if rospy.get_time() > deadline or rospy.is_shutdown():
                    self.queue.remove(me)
                    self.cv.notify_all()
                    holders = sorted({self.held[c] for c in cells if self.held.get(c, req.agv) != req.agv})
                    return ReserveResponse(granted=False,
                                           message="timed out waiting for cells held by %s" % ", ".join(holders))
                self.cv.wait(0.1)

    def on_release(self, req):
        keep = self.footprint_cells(req.at.x, req.at.y, req.at.theta, req.length, req.width)
        with self.cv:
            for c in [c for c, a in self.held.items() if a == req.agv and c not in keep]:
                del self.held[c]
            for c in keep:
                self.held.setdefault(c, req.agv)
            self.on_trip.discard(req.agv)
            self.cv.notify_all()
        return ReleaseResponse(success=True, message="kept %d cells" % len(keep))

    def on_parked(self, req):
        side = self.cell + 2 * self.margin
        out = ParkedResponse()
        with self.cv:
            for (i, j), agv in sorted(self.held.items()):
                if agv != req.agv and agv not in self.on_trip:
                    out.parked.append(Footprint(pose=Pose2D((i + 0.5) * self.cell, (j + 0.5) * self.cell, 0.0),
                                                length=side, width=side))
                    out.agvs.append(agv)
        return out


if __name__ == "__main__":
    rospy.init_node("traffic_manager")
    TrafficManager()
    rospy.spin()
