#!/usr/bin/python3
"""The PnF controller: runs the loading stops of the power-and-free conveyor. It keeps their
beams in, so that carriers wait at them; it sends filled carriers on (towards the painting
line) and lets an empty carrier go on from a stop to the next stop downstream when that one
has none (the stops are in series on the track: otherwise the first stop's carrier would
starve the others). An unloading robot's controller holds a stop's reservation while it hangs
a workpiece; when done it calls /pnf_controller/<stop>/send_on (Trigger). The controller only
operates a stop it can reserve, so a carrier never leaves while a robot works on it; it tells
the robot on /pnf_controller/<stop>/empty_carrier (String, latched: the trolley, or "") when an
empty carrier waits at its stop — a filled one may stand there on its way through."""
import threading

import rospy
from emulator_msgs.msg import PnfStopState
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger, TriggerResponse

from production_control.plant import Latest, Reservations, stations


class PnfController:
    def __init__(self):
        st = stations()
        self.stops = list(st["pnf"]["stops_in_flow_order"])
        self.res = Reservations("pnf_controller")
        self.state = {}
        self.release = {}
        self.empty_pub = {}          # stop -> the empty carrier's trolley held there, or ""
        # What it knows that the devices do not tell, kept on the parameter server so that a
        # restarted controller (killed, respawned) carries on where it was.
        self.filled = set(rospy.get_param("~filled", []))      # trolleys whose carrier holds a workpiece
        self.on_the_way = dict(rospy.get_param("~on_the_way", {}))  # stop -> trolleys let go towards it
        self.last_held = dict(rospy.get_param("~last_held", {}))    # stop -> the trolley it held when last looked
        self.lock = threading.Lock()
        self.sent_on = 0
        for s in self.stops:
            rospy.wait_for_service("/%s/block" % s)
            rospy.ServiceProxy("/%s/block" % s, SetBool)(True)
            self.state[s] = Latest("/%s/state" % s, PnfStopState)
            self.on_the_way.setdefault(s, 0)
            self.release[s] = rospy.ServiceProxy("/%s/release_one" % s, Trigger)
            self.empty_pub[s] = rospy.Publisher("~%s/empty_carrier" % s, String, queue_size=1, latch=True)
            rospy.Service("~%s/send_on" % s, Trigger, lambda req, s=s: self.send_on(s))
            # a predecessor killed while it held the stop (letting a carrier go) would keep it held
            # for good: an empty carrier there would never be worked on (seen in the rostest)
            self.res.release(s)

    def save(self):
        with self.lock:
            rospy.set_param("~filled", sorted(self.filled))
            rospy.set_param("~on_the_way", dict(self.on_the_way))
            rospy.set_param("~last_held", dict(self.last_held))

    def send_on(self, stop):
        # called by the stop's unloading robot, which holds the stop: its carrier is filled
        m = self.state[stop].msg
        with self.lock:
            if m is not None and m.held_trolley:
                self.filled.add(m.held_trolley)
        r = self.release[stop]()
        if r.success:
            self.sent_on += 1
            self.towards_next(stop)
        self.save()
        return TriggerResponse(r.success, r.message)

    def towards_next(self, stop):
        """A trolley left `stop`: the next stop downstream will get it (the last sends it on
        to the painting line)."""
        i = self.stops.index(stop)
        if i + 1 < len(self.stops):
            with self.lock:
                self.on_the_way[self.stops[i + 1]] += 1

    def arrivals(self):
        for s in self.stops:
            m = self.state[s].msg
            held = m.held_trolley if m is not None and m.holding else ""
            if held and held != self.last_held.get(s):
                with self.lock:
                    self.on_the_way[s] = max(0, self.on_the_way[s] - 1)
            self.last_held[s] = held

    def announce(self):
        """Tells each stop's unloading robot whether an empty carrier waits there for it."""
        for s in self.stops:
            m = self.state[s].msg
            empty = m.held_trolley if m is not None and self.held(s) and m.held_trolley not in self.filled else ""
            self.empty_pub[s].publish(String(data=empty))

    def held(self, stop):
        m = self.state[stop].msg
        return m is not None and m.holding and not m.releasing

    def try_release(self, stop, why):
        try:
            with self.res.hold(stop, timeout=0.05):
                if self.held(stop):
                    r = self.release[stop]()
                    if r.success:
                        self.towards_next(stop)
                    rospy.loginfo("pnf controller: %s lets %s go (%s): %s", stop, self.state[stop].msg.held_trolley, why, r.message)
        except RuntimeError:
            pass  # a robot is working at it: next time

    def run(self):
        rate = rospy.Rate(5)
        if self.filled or any(self.on_the_way.values()):
            rospy.loginfo("pnf controller: carrying on with %d filled carriers, on the way: %s", len(self.filled), self.on_the_way)
        while not rospy.is_shutdown():
            self.arrivals()
            self.announce()
            for i, stop in enumerate(self.stops):
                if not self.held(stop):
                    continue
                trolley = self.state[stop].msg.held_trolley
                with self.lock:
                    full = trolley in self.filled
                if full:
                    self.try_release(stop, "filled: on to the painting line")
                elif i + 1 < len(self.stops):
                    nxt = self.stops[i + 1]
                    m = self.state[nxt].msg
                    # only when the next stop has none, none is on its way there, and it is
                    # not still letting one go: two in a row would reach its beam together
                    if not self.held(nxt) and self.on_the_way[nxt] == 0 and m is not None and not m.releasing and not m.insert_pending:
                        self.try_release(stop, "empty: on to %s, which has none" % nxt)
            self.save()
            rate.sleep()


if __name__ == "__main__":
    rospy.init_node("pnf_controller")
    PnfController().run()
