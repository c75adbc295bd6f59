"""A site where workpieces enter the plant: what the workpiece producer, the CNC machine and the
vibrating feeder's O-ring producer have in common."""
from .device import BadRequest
from .geometry import distance


# The default clearance of a site: the outlet is taken while a workpiece lies where the new one
# would be, judged by the bounding spheres of both bodies.
AUTO = -1.0


class Site:
    """Makes workpieces at a pose, checks types and whether the outlet is clear.

    `types`: the types this site may make ([] : any the scene defines); `clearance`: AUTO (-1,
    the default) refuses to make a workpiece whose body would overlap one lying at the outlet
    (their bounding spheres); a positive number is metres round the outlet that must be free
    of workpiece origins; 0 checks nothing (workpieces may then be made inside one another).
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

    def outlet_blocked(self, wtype=None):
        """The workpiece that takes the outlet for a new one of `wtype`, or None."""
        if self.clearance == 0:
            return None
        wp = self.ctx.workpieces
        mine = wp.type_radius(wtype) if wtype in wp.types() else 0.0
        for wid in wp.ids():
            info = wp.info(wid)
            reach = self.clearance if self.clearance > 0 else mine + wp.type_radius(info["type"])
            if distance(self.ctx.world.pose(info["entity"])[0], self.xyz) < reach:
                return wid
        return None

    def make(self, wtype, order_id=""):
        self.check_type(wtype)
        wid = self.ctx.workpieces.create(wtype, self.xyz, self.quat)
        self.made += 1
        self.ctx.event("produced", workpiece=wid, type=wtype, order=order_id)
        return wid
