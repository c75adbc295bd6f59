"""cnc_machine: machines workpieces to single-piece order and drops them from its outlet."""
from emulator import BadRequest, Device, Fault, IoPoint, Param
from emulator.production import Site


class CncMachine(Device):
    """machines to order: /<name>/produce (emulator_msgs/Produce), /<name>/state (latched); drops at its pose"""

    TYPE = "cnc_machine"
    PARAMS = [
        Param("machining_time", float, 5.0, "s of sim time per workpiece", positive=True, max=1e6),
        Param("types", (str,), [], "workpiece types it can make ([] : any defined)"),
        Param("clearance", float, -1.0,
              "the outlet must be clear before the next: -1 (default) no body of a new workpiece inside one lying "
              "there (bounding spheres); > 0 m round the outlet free of workpieces; 0 no check", min=-1, max=10),
    ]
    FAULTS = [Fault("breakdown", "the machine stops: a job in progress pauses (state broken_down), orders are "
                                 "refused; after the repair it resumes where it stopped")]
    IO_POINTS = [IoPoint("busy", "bool", "out", "an order is in the machine (machining, outlet blocked, broken down)"),
                 IoPoint("done", "bool", "out", "the last order's workpiece is dropped (cleared by the next order)")]

    def configure(self, ctx):
        self.ctx = ctx
        self.site = Site(ctx, ctx.params["types"], ctx.params["clearance"])
        self.pub = None
        self.broken = False
        self.start_run()
        if ctx.ros is not None:
            from emulator_msgs.msg import MachineState
            from emulator_msgs.srv import Produce, ProduceResponse
            self._State, self._Response = MachineState, ProduceResponse
            self.pub = ctx.ros.publisher("state", MachineState, latch=True)
            ctx.ros.service("produce", Produce, self.on_produce)
            self.publish()

    def start_run(self):
        self.state = "idle"
        self.order = None       # (type, order id)
        self.remaining = 0.0
        self.site.made = 0
        self.done = False

    def reset(self):
        self.start_run()
        self.publish()

    def set_fault(self, fault, active, params):
        if fault != "breakdown":
            return
        self.broken = active
        if active:
            self.before = self.state
            self.ctx.event("breakdown", order=self.order[1] if self.order else "", remaining=self.remaining)
            self.set_state("broken_down")
        else:
            self.ctx.event("repaired", order=self.order[1] if self.order else "", remaining=self.remaining)
            self.set_state(self.before)

    # --- the machine ----------------------------------------------------------------------
    def on_produce(self, req):
        # the reply says accepted or why not: a refused order is an answer, not an error
        try:
            self.accept(req.workpiece_type, req.order_id)
        except BadRequest as e:
            self.ctx.event("order_refused", type=req.workpiece_type, order=req.order_id, why=str(e))
            return self._Response(accepted=False, message=str(e), workpiece_id=0)
        return self._Response(accepted=True, message="machining %s for order %r" % (req.workpiece_type, req.order_id),
                              workpiece_id=0)

    def accept(self, wtype, order_id):
        self.site.check_type(wtype)  # a bad order is bad whether or not the machine is busy
        if self.broken:
            raise BadRequest("%s is broken down: it takes no order until it is repaired" % self.ctx.name)
        if self.state != "idle":
            raise BadRequest("%s is %s (order %r); it takes one order at a time"
                             % (self.ctx.name, self.state.replace("_", " "), self.order[1]))
        self.order = (wtype, order_id)
        self.done = False
        self.remaining = self.ctx.params["machining_time"]
        self.set_state("machining")
        self.ctx.event("order_accepted", type=wtype, order=order_id)

    def pre_step(self, info):
        if self.broken:
            return
        if self.state == "machining" and self.remaining > 0:
            self.remaining = max(0.0, self.remaining - info.dt)
            if self.remaining <= 0:
                self.ctx.event("machined", type=self.order[0], order=self.order[1])
        if self.state in ("machining", "outlet_blocked") and self.remaining <= 0:
            if self.site.outlet_blocked(self.order[0]) is not None:
                if self.state != "outlet_blocked":
                    self.ctx.event("outlet_blocked", order=self.order[1])
                    self.set_state("outlet_blocked")
                return
            wid = self.site.make(*self.order)
            self.ctx.event("dropped", workpiece=wid, type=self.order[0], order=self.order[1])
            self.order = None
            self.done = True
            self.set_state("idle")

    def read_io(self, point):
        return self.state != "idle" if point == "busy" else self.done

    def set_state(self, state):
        if state != self.state:
            self.state = state
            self.publish()

    def publish(self):
        if self.pub is None:
            return
        wtype, order = self.order if self.order else ("", "")
        self.pub.publish(self._State(state=self.state, order_id=order, workpiece_type=wtype, remaining=self.remaining,
                                     produced=self.site.made))

    def diagnostics(self):
        return {"state": self.state, "produced": self.site.made}
