#!/usr/bin/python3
"""The PnF controller: runs the loading stops of the power-and-free conveyor. It keeps their
beams in, so that carriers wait at them; it sends filled carriers on (towards the painting
line) and lets an empty carrier go on from a stop to the next stop downstream when that one
has none (the stops are in series on the track: otherwise the first stop's carrier would
starve the others). An unloading robot's controller holds a stop's reservation while it hangs
a workpiece; when done it calls /pnf_controller/<stop>/send_on (Trigger). The controller only
operates a stop it can reserve, so a carrier never leaves while a robot works on it."""
import threading

import rospy
from emulator_msgs.msg import PnfStopState
from std_srvs.srv import SetBool, Trigger, TriggerResponse

from production_control.plant import Latest, Reservations, stations


class PnfController:
    def __init__(self):
        st = stations()
        self.stops = list(st["pnf"]["stops_in_flow_order"])
        self.res = Reservations("pnf_controller")
        self.state = {}
        self.release = {}
        self.filled = set()          # trolleys whose carrier holds a workpiece
        self.lock = threading.Lock()
        self.sent_on = 0
        for s in self.stops:
            rospy.wait_for_service("/%s/block" % s)
            rospy.ServiceProxy("/%s/block" % s, SetBool)(True)
            self.state[s] = Latest("/%s/state" % s, PnfStopState)
            self.release[s] = rospy.ServiceProxy("/%s/release_one" % s, Trigger)
            rospy.Service("~%s/send_on" % s, Trigger, lambda req, s=s: self.send_on(s))

    def send_on(self, stop):
        # called by the stop's unloading robot, which holds the stop: its carrier is filled
        m = self.state[stop].msg
        with self.lock:
            if m is not None and m.held_trolley:
                self.filled.add(m.held_trolley)
        r = self.release[stop]()
        if r.success:
            self.sent_on += 1
        return TriggerResponse(r.success, r.message)

    def held(self, stop):
        m = self.state[stop].msg
        return m is not None and m.holding and not m.releasing

    def try_release(self, stop, why):
        try:
            with self.res.hold(stop, timeout=0.05):
                if self.held(stop):
                    r = self.release[stop]()
                    rospy.loginfo("pnf controller: %s lets %s go (%s): %s", stop, self.state[stop].msg.held_trolley, why, r.message)
        except RuntimeError:
            pass  # a robot is working at it: next time

    def run(self):
        rate = rospy.Rate(5)
        while not rospy.is_shutdown():
            for i, stop in enumerate(self.stops):
                if not self.held(stop):
                    continue
                trolley = self.state[stop].msg.held_trolley
                with self.lock:
                    full = trolley in self.filled
                if full:
                    self.try_release(stop, "filled: on to the painting line")
                elif i + 1 < len(self.stops) and not self.held(self.stops[i + 1]) and not self.state[self.stops[i + 1]].msg.releasing:
                    self.try_release(stop, "empty: on to %s, which has none" % self.stops[i + 1])
            rate.sleep()


if __name__ == "__main__":
    rospy.init_node("pnf_controller")
    PnfController().run()
