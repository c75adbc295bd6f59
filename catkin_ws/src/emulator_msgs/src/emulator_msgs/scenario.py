"""Scenario tests against the emulator, from a rostest node of one's own
(docs/testing_with_the_emulator.md).

    from emulator_msgs.scenario import Emulator
    emu = Emulator()                       # waits for the emulator's services
    emu.wait_for_device("stop_1")
    emu.step(10)                           # step mode (or paused): exactly 10 frames
    emu.inject("stop_1", "beam_jammed", duration=5.0)
    ev = emu.wait_for_event("stop_1", "fault_end", timeout=10.0)   # s of sim time
    emu.reset()                            # the scene's initial state; sim time goes on
    log = read_event_log("/tmp/run/events.jsonl")

Only ROS and the emulator's own services are used: a test written with it runs against any
scene, and the production controllers it exercises see nothing of it.
"""
import json
import threading
import time

import rosgraph
import rospy
from emulator_msgs.msg import Event
from emulator_msgs.srv import AddDevices, ClearFault, InjectFault, ResetDevice, Step
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger


class Refused(RuntimeError):
    """The emulator refused a request (an unknown device or fault, a step while running...)."""


def read_event_log(path):
    """The events of a run's events.jsonl (--out DIR) as dicts: t (sim time), frame, device,
    event and the event's own fields (events() has them in the same form)."""
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def since_reset(events):
    """The events after the last reset, their frames and times counted from it (as a run's
    from its start): two runs of the same inputs compare equal."""
    starts = [i for i, e in enumerate(events) if e["device"] == "emulator" and e["event"] == "reset"]
    if not starts:
        return [dict(e) for e in events]
    reset = events[starts[-1]]
    out = []
    for e in events[starts[-1] + 1:]:
        e = dict(e)
        e["frame"] -= reset["frame"]
        e["t"] = round(e["t"] - reset["t"], 9)
        out.append(e)
    return out


class Emulator:
    """The emulator's control face as a scenario test uses it."""

    def __init__(self, ns="/emulator", timeout=30.0):
        self.ns = ns.rstrip("/")
        if not rospy.core.is_initialized():
            rospy.init_node("scenario_test", anonymous=True)
        self._cv = threading.Condition()
        self._events = []
        self._clock = 0.0
        self._subs = [rospy.Subscriber(self.ns + "/events", Event, self._on_event, queue_size=10000),
                      # every frame's time, also where the scene thins /clock (clock_rate)
                      rospy.Subscriber(self.ns + "/clock", Clock, self._on_clock, queue_size=10)]
        self._step = self._service("step", Step, timeout)
        self._reset = self._service("reset", Trigger, timeout)
        self._reset_device = self._service("reset_device", ResetDevice, timeout)
        self._inject = self._service("faults/inject", InjectFault, timeout)
        self._clear = self._service("faults/clear", ClearFault, timeout)
        self._add_devices = self._service("add_devices", AddDevices, timeout)
        self.mode = rospy.get_param(self.ns + "/mode", "realtime")

    def _service(self, name, cls, timeout):
        rospy.wait_for_service(self.ns + "/" + name, timeout=timeout)
        return rospy.ServiceProxy(self.ns + "/" + name, cls)

    def _on_event(self, m):
        with self._cv:
            self._events.append({"t": m.sim_time, "frame": m.frame, "device": m.device, "event": m.event,
                                 **json.loads(m.fields_json or "{}")})
            self._cv.notify_all()

    def _on_clock(self, m):
        with self._cv:
            self._clock = max(self._clock, m.clock.to_sec())
            self._cv.notify_all()

    # --- what runs ------------------------------------------------------------------------
    @property
    def steps_on_request(self):
        """True when frames run only on step() (step mode, or paused)."""
        return self.mode == "step"

    def sim_time(self):
        with self._cv:
            return self._clock

    def step(self, frames=1):
        """Runs `frames` frames (step mode or paused) and returns (frame, sim_time) after them."""
        r = self._step(frames=frames)
        if not r.success:
            raise Refused(r.message)
        with self._cv:
            self._clock = max(self._clock, r.sim_time)
        return r.frame, r.sim_time

    def reset(self):
        """The scene's initial state (the reply comes after the first frame of the new run, or
        at once in step mode); events() starts afresh."""
        r = self._reset()
        if not r.success:
            raise Refused(r.message)
        with self._cv:
            self._events = [e for e in self._events if e["device"] == "emulator" and e["event"] == "reset"][-1:]

    def reset_device(self, device):
        r = self._reset_device(device=device)
        if not r.success:
            raise Refused(r.message)

    def add_devices(self, entries):
        """Devices added to the running plant: `entries` as a scene's `devices:` (YAML text, or
        a list of dicts, or one dict). Returns their names; any refusal raises Refused with every
        reason (and, when some were added all the same, their names as `added`)."""
        import yaml
        if isinstance(entries, dict):
            entries = [entries]
        text = entries if isinstance(entries, str) else yaml.safe_dump(list(entries))
        r = self._add_devices(yaml=text)
        if not r.success:
            e = Refused(r.message)
            e.added = list(r.added)
            raise e
        return list(r.added)

    # --- faults ---------------------------------------------------------------------------
    def inject(self, device, fault, duration=0.0, **params):
        """A declared fault of `device` begins now for `duration` s of sim time (0: until
        clear()); its parameters as keywords. Refused (an unknown device or fault, a parameter
        out of its range) raises Refused with the emulator's reason."""
        r = self._inject(device=device, fault=fault, duration=float(duration),
                         params=json.dumps(params) if params else "")
        if not r.accepted:
            raise Refused(r.message)

    def clear(self, device, fault=""):
        r = self._clear(device=device, fault=fault)
        if not r.success:
            raise Refused(r.message)

    # --- devices and events ---------------------------------------------------------------
    def wait_for_device(self, name, timeout=30.0):
        """Waits (wall time) until the device has an interface on the ROS graph (a topic or a
        service under /<name>/); every device is configured before the emulator's own services
        appear, so this is about the graph, not the device."""
        master = rosgraph.Master(rospy.get_name())
        prefix = "/" + name.strip("/") + "/"
        end = time.time() + timeout
        while time.time() < end:
            pubs, subs, srvs = master.getSystemState()
            if any(n.startswith(prefix) for n, _ in pubs + subs + srvs):
                return
            time.sleep(0.1)
        raise TimeoutError("device %r has no topic or service on the ROS graph after %g s" % (name, timeout))

    def events(self, device=None, event=None):
        """What the emulator said since this object began or since the last reset()."""
        with self._cv:
            return [e for e in self._events
                    if (device is None or e["device"] == device) and (event is None or e["event"] == event)]

    def wait_for_event(self, device, event, timeout=10.0, where=None, after=0, chunk=5, wall_limit=120.0):
        """The first event `event` of `device` (and for which `where(e)` holds) beyond the first
        `after` such events, waiting at most `timeout` s of sim time. In step mode it steps the
        emulator `chunk` frames at a time meanwhile; otherwise it waits for the clock. Raises
        TimeoutError naming what was awaited."""
        def found():
            hits = [e for e in self.events(device, event) if where is None or where(e)]
            return hits[after] if len(hits) > after else None
        start = self.sim_time()
        wall_end = time.time() + wall_limit
        while True:
            with self._cv:
                hit = found()
                if hit is None and not self.steps_on_request:
                    self._cv.wait(0.05)
                    hit = found()
            if hit is not None:
                return hit
            if self.sim_time() - start > timeout or time.time() > wall_end:
                raise TimeoutError("no %r event of %r within %g s of sim time" % (event, device, timeout))
            if self.steps_on_request:
                self.step(chunk)
                with self._cv:  # events reach us on their own connection, after the reply
                    self._cv.wait_for(lambda: found() is not None, timeout=0.05)
