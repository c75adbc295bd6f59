"""tally: counts the entities within `radius` of its pose, and says so when the count changes.
An example of a Python device type in a package of one's own."""
import math

from emulator import Device, Param


class Tally(Device):
    """counts the entities within radius of its pose: event tally (count) when it changes"""

    TYPE = "tally"
    PARAMS = [Param("radius", float, 1.0, "m round its pose", positive=True, max=1e4)]

    def configure(self, ctx):
        self.ctx = ctx
        self.reset()

    def reset(self):
        self.count = None  # says its count again at the next frame

    def post_step(self, info):
        here = self.ctx.pose[0]
        r = self.ctx.params["radius"]
        n = sum(1 for e in self.ctx.world.entities() if math.dist(self.ctx.world.pose(e)[0], here) < r)
        if n != self.count:
            self.count = n
            self.ctx.event("tally", count=n)
