"""A site where workpieces enter the plant: what the workpiece producer, the CNC machine and the
vibrating feeder's O-ring producer have in common."""
from .device import BadRequest
from .geometry import distance


class Site:
    """Makes workpieces at a pose, checks types and whether the outlet is clear.

    `types`: the types this site may make ([] : any the scene defines); `clearance`: metres
    round the outlet that must be free of workpieces before the next one drops (0: no check).
    """

    def __init__(self, ctx, types=(), clearance=0.0):
        self.ctx = ctx
        self.xyz, self.quat = ctx.pose
        self.types = list(types)
        self.clearance = clearance
        self.made = 0
        for t in self.types:
            if t not in ctx.workpieces.types():
                raise ValueError("%s: device '%s': workpiece type '%s' is not defined in the scene (known: %s)"
                                 % (ctx.where, ctx.name, t, ", ".join(ctx.workpieces.types())))

    def check_type(self, wtype):
        known = self.ctx.workpieces.types()
        if wtype not in known:
            raise BadRequest("unknown workpiece type %r (known: %s)" % (wtype, ", ".join(known)))
        if self.types and wtype not in self.types:
            raise BadRequest("%s makes %s, not %r" % (self.ctx.name, ", ".join(self.types), wtype))

    def outlet_blocked(self):
        if self.clearance <= 0:
            return False
        for wid in self.ctx.workpieces.ids():
            entity = self.ctx.workpieces.info(wid)["entity"]
            if distance(self.ctx.world.pose(entity)[0], self.xyz) < self.clearance:
                return True
        return False

    def make(self, wtype, order_id=""):
        self.check_type(wtype)
        wid = self.ctx.workpieces.create(wtype, self.xyz, self.quat)
        self.made += 1
        self.ctx.event("produced", workpiece=wid, type=wtype, order=order_id)
        return wid
