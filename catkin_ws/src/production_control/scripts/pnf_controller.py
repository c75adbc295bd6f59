#!/usr/bin/python3
"""The PnF controller: runs the loading stops of the power-and-free conveyor. It keeps their
beams in, so that carriers wait at them; it sends filled carriers on (towards the painting
line) and lets an empty carrier go on from a stop to the next stop downstream when that one
has none (the stops are in series on the track: otherwise the first stop's carrier would
starve the others; see production_control.carrier_flow). An unloading robot's controller holds
a stop's reservation while it hangs a workpiece; when done it calls
/pnf_controller/<stop>/send_on (SendOn, naming the trolley). The controller only operates a
stop it can reserve, so a carrier never leaves while a robot works on it; it tells the robot on
/pnf_controller/<stop>/empty_carrier (String, latched: the trolley, or "") when an empty
carrier waits at its stop — a filled one may stand there on its way through."""
import rospy
from emulator_msgs.msg import PnfStopState
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger, TriggerResponse

from production_control.carrier_flow import CarrierFlow, held
from production_control.plant import Latest, Reservations, stations
from production_control.srv import SendOn, SendOnResponse


class PnfController:
    def __init__(self):
        stops = list(stations()["pnf"]["stops_in_flow_order"])
        # what the stops do not tell is kept on the parameter server, so that a restarted
        # controller (killed, respawned) carries on where it was
        self.flow = CarrierFlow(stops, rospy.get_param("~filled", []), rospy.get_param("~on_the_way", {}))
        self.saved = None
        self.res = Reservations("pnf_controller")
        self.state, self.release, self.empty_pub = {}, {}, {}
        for s in stops:
            rospy.wait_for_service("/%s/block" % s)
            rospy.ServiceProxy("/%s/block" % s, SetBool)(True)
            self.state[s] = Latest("/%s/state" % s, PnfStopState)
            self.release[s] = rospy.ServiceProxy("/%s/release_one" % s, Trigger)
            self.empty_pub[s] = rospy.Publisher("~%s/empty_carrier" % s, String, queue_size=1, latch=True)
            rospy.Service("~%s/send_on" % s, SendOn, lambda req, s=s: self.send_on(s, req.trolley))
            # a predecessor killed while it held a stop (letting a carrier go) keeps it held for
            # good otherwise, and an empty carrier there is never worked on
            self.res.release(s)

    def save(self):
        now = self.flow.snapshot()
        if now != self.saved:
            rospy.set_param("~filled", now[0])
            rospy.set_param("~on_the_way", now[1])
            self.saved = now
        for w in self.flow.take_warnings():
            rospy.logwarn("pnf controller: %s", w)

    def send_on(self, stop, trolley):
        # called by the stop's unloading robot, which holds the stop: its carrier is filled
        if not trolley:
            return SendOnResponse(False, "send_on at %s: name the trolley" % stop)
        at = held(self.state[stop].msg)
        if at != trolley:
            if self.flow.is_filled(trolley):  # repeated: the first call was done, by this or a killed predecessor
                return SendOnResponse(True, "%s was already sent on from %s" % (trolley, stop))
            return SendOnResponse(False, "send_on at %s: %s is not held there (held: %s)"
                                  % (stop, trolley, at or "none"))
        self.flow.fill(trolley)
        r = self.let_go(stop, trolley)
        return SendOnResponse(r.success, r.message)

    def let_go(self, stop, trolley):
        """Called holding the stop (its reservation): the state the stop publishes shows the
        release before this returns, so whoever reserves the stop next sees a fresh state (with
        the old one, an unloader takes the carrier behind for the one it saw)."""
        added = self.flow.leaving(stop, trolley)
        self.save()
        try:
            r = self.release[stop]()
        except rospy.ServiceException as e:  # the emulator restarting: the next look tries again
            r = TriggerResponse(False, "%s/release_one: %s" % (stop, e))
        if not r.success:
            self.flow.not_left(stop, trolley, added)
        elif self.state[stop].wait(lambda m: m.releasing or m.held_trolley != trolley, timeout=2.0) is None:
            rospy.logwarn("pnf controller: %s let %s go but its state does not show it", stop, trolley)
        if r.success and self.flow.downstream[stop]:
            nxt = self.flow.downstream[stop]
            rospy.loginfo("pnf controller: %s on its way from %s to %s (on the way there: %s)",
                          trolley, stop, nxt, self.flow.others_on_the_way(nxt))
        self.save()
        return r

    def try_release(self, stop, trolley, why):
        try:
            with self.res.hold(stop, timeout=0.05):
                # the stop may have changed while a robot held it
                if held(self.state[stop].msg) == trolley:
                    r = self.let_go(stop, trolley)
                    rospy.loginfo("pnf controller: %s lets %s go (%s): %s", stop, trolley, why, r.message)
        except RuntimeError:
            pass  # a robot is working at it: next time

    def run(self):
        rate = rospy.Rate(5)
        filled, way = self.flow.snapshot()
        if filled or any(way.values()):
            rospy.loginfo("pnf controller: carrying on with %d filled carriers, on the way: %s", len(filled), way)
        while not rospy.is_shutdown():
            looks = {s: m.msg for s, m in self.state.items()}   # one look at every stop
            for s, t in self.flow.empty_carriers(looks).items():
                self.empty_pub[s].publish(String(data=t))
            for stop, trolley, why in self.flow.decide(looks):
                self.try_release(stop, trolley, why)
            self.save()
            rate.sleep()


if __name__ == "__main__":
    rospy.init_node("pnf_controller")
    PnfController().run()
