"""workpiece_producer: creates workpieces of a type at its pose, on order or at a rate."""
from emulator import BadRequest, Device, Param
from emulator.production import Site


class WorkpieceProducer(Device):
    """creates workpieces at its pose: /<name>/produce (emulator_msgs/Produce) or `rate` per second"""

    TYPE = "workpiece_producer"
    PARAMS = [
        Param("type", str, "", "what rate mode makes ('' : rate mode off)"),
        Param("rate", float, 0.0, "workpieces per second of sim time; 0: only on order", min=0, max=1000),
        Param("types", (str,), [], "types it may make on order ([] : any defined)"),
        Param("clearance", float, -1.0,
              "the outlet must be clear before the next: -1 (default) no body of a new workpiece inside one lying "
              "there (bounding spheres); > 0 m round the outlet free of workpieces; 0 no check", min=-1, max=10),
        Param("max_alive", int, 0, "rate mode pauses while this many of its workpieces exist (0: no cap)",
              min=0, max=1000000),
    ]

    def configure(self, ctx):
        self.ctx = ctx
        p = ctx.params
        self.site = Site(ctx, p["types"], p["clearance"])
        if p["type"]:
            try:
                self.site.check_type(p["type"])
            except BadRequest as e:
                raise ValueError("%s: device '%s': param 'type': %s" % (ctx.where, ctx.name, e))
        self.start_run()
        if ctx.ros is not None:
            from emulator_msgs.srv import Produce, ProduceResponse
            from std_msgs.msg import Float64
            self._Response = ProduceResponse
            ctx.ros.service("produce", Produce, self.on_produce)
            ctx.ros.subscriber("set_rate", Float64, lambda m: self.set_rate(m.data))

    def start_run(self):
        self.rate = self.ctx.params["rate"]
        self.next_due = 0.0  # in run time: a reset run makes its workpieces when the first did
        self.mine = []
        self.site.made = 0

    def reset(self):
        self.start_run()

    def set_rate(self, rate):
        try:
            self.ctx.check("rate", rate)  # the scene's range holds for requests too
        except BadRequest as e:
            self.ctx.event("bad_command", command="set_rate", error=str(e))
            return
        self.rate = rate
        self.ctx.event("rate", value=rate)

    def pre_step(self, info):
        p = self.ctx.params
        if self.rate <= 0 or not p["type"] or info.run_time < self.next_due:
            return
        self.next_due = info.run_time + 1.0 / self.rate
        alive = set(self.ctx.workpieces.ids())
        self.mine = [w for w in self.mine if w in alive]
        if p["max_alive"] and len(self.mine) >= p["max_alive"]:
            return
        if self.site.outlet_blocked(p["type"]) is not None:
            return  # waits for the outlet to clear
        self.mine.append(self.site.make(p["type"]))

    def on_produce(self, req):
        try:
            self.site.check_type(req.workpiece_type)
            blocking = self.site.outlet_blocked(req.workpiece_type)
            if blocking is not None:
                raise BadRequest("outlet blocked: workpiece %d lies at the outlet of %s" % (blocking, self.ctx.name))
            wid = self.site.make(req.workpiece_type, req.order_id)
        except BadRequest as e:
            self.ctx.event("order_refused", type=req.workpiece_type, order=req.order_id, why=str(e))
            return self._Response(accepted=False, message=str(e), workpiece_id=0)
        self.mine.append(wid)
        return self._Response(accepted=True, message="made", workpiece_id=wid)

    def diagnostics(self):
        return {"made": self.site.made, "rate": self.rate}
