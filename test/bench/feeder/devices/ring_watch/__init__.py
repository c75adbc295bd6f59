"""ring_watch: for the feeder experiments, every `every` frames it looks at every O-ring and
notes those whose centre is more than 1 mm under the plate's top within its footprint (a ring
in or through the plate); at shutdown it writes how many rings it saw and how many of them
ever were. Sampling every 25th frame costs under 1 % of a frame here."""
import json

from emulator import Device, Param


class RingWatch(Device):
    """notes O-rings found in or under the feeder's plate; JSON at shutdown"""

    TYPE = "ring_watch"
    PARAMS = [
        Param("top", float, 0.8, "z of the plate's top (world)"),
        Param("length", float, 1.2, "the plate's length from the device's x"),
        Param("width", float, 0.2, ""),
        Param("every", int, 25, "frames between looks"),
        Param("out", str, "", "JSON file written at shutdown"),
    ]

    def configure(self, ctx):
        self.ctx = ctx
        self.x0 = ctx.pose[0][0]
        self.seen, self.under = set(), set()

    def post_step(self, info):
        p = self.ctx.params
        if info.frame % p["every"]:
            return
        w, wp = self.ctx.world, self.ctx.workpieces
        for i in wp.ids("o_ring"):
            self.seen.add(i)
            x, y, z = w.pose(wp.info(i)["entity"])[0]
            if (self.x0 < x < self.x0 + p["length"] and abs(y) < p["width"] / 2
                    and p["top"] - 0.05 < z < p["top"] - 0.001):
                self.under.add(i)

    def shutdown(self):
        if self.ctx.params["out"]:
            with open(self.ctx.params["out"], "w") as f:
                json.dump({"rings_seen": len(self.seen), "rings_under_plate": len(self.under)}, f)
