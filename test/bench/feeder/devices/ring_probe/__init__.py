"""ring_probe: the emulator's side of the feeder comparison, inside the emulator. It places
the pre-placed O-rings of spec.initial_poses at start, and at every frame boundary records the
wall time of the frame that just ran (less its own sampling) and where the rings are; at the
end it writes the numbers of spec.RESULT_FIELDS to a JSON file."""
import json
import math
import os
import sys
import time

from emulator import Device, Param

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
import spec  # noqa: E402

PENETRATION_Z = -0.001


class RingProbe(Device):
    """places N O-rings at spec.initial_poses and measures the vibration phase"""

    TYPE = "ring_probe"
    PARAMS = [
        Param("n", int, 10, "O-rings placed at start"),
        Param("seed", int, 1, "of spec.initial_poses"),
        Param("variant", str, "free", "free or barrier (only reported)"),
        Param("out", str, "", "JSON file written at the end"),
    ]

    def configure(self, ctx):
        self.ctx = ctx
        p = ctx.params
        self.n = p["n"]
        self.ids = [ctx.workpieces.create("o_ring", list(xyz), list(q))
                    for xyz, q in spec.initial_poses(self.n, p["seed"])]
        self.penetrated = set()
        self.start = None
        self.wall = 0.0
        self.frames = 0
        self.last_end = None
        self.settle_frames = int(round(spec.SETTLE_TIME / spec.FRAME_DT))
        self.vibrate_frames = int(round(spec.VIBRATE_TIME / spec.FRAME_DT))
        self.done = False

    def positions(self):
        w, wp = self.ctx.world, self.ctx.workpieces
        return [w.pose(wp.info(i)["entity"])[0] for i in self.ids]

    def post_step(self, info):
        now = time.perf_counter()
        if self.done:
            return
        k = info.frame
        if self.settle_frames < k <= self.settle_frames + self.vibrate_frames and self.last_end is not None:
            self.wall += now - self.last_end  # the whole frame, less this device's own sampling
            self.frames += 1
        pos = self.positions()
        for i, p in enumerate(pos):
            if p[2] < PENETRATION_Z:
                self.penetrated.add(i)
        if k == self.settle_frames:
            self.start = pos
        if k == self.settle_frames + self.vibrate_frames:
            self.finish(pos)
        self.last_end = time.perf_counter()

    def finish(self, end):
        self.done = True
        steps = self.frames * int(round(spec.FRAME_DT / spec.PHYSICS_DT))
        half_w = spec.PLATE_WIDTH / 2 + spec.SIDE_LENGTH * math.sin(spec.SIDE_ANGLE)
        row = {"engine": "emulator", "variant": self.ctx.params["variant"], "n": self.n,
               "physics_dt": spec.PHYSICS_DT, "steps": steps, "wall_s": round(self.wall, 6),
               "ms_per_step": round(self.wall / steps * 1000, 6),
               "real_time_factor": round(spec.VIBRATE_TIME / self.wall, 6),
               "forward_speed": round(sum(e[0] - s[0] for s, e in zip(self.start, end))
                                      / self.n / spec.VIBRATE_TIME, 6),
               "penetrated_fraction": round(len(self.penetrated) / self.n, 6),
               "on_plate_end": sum(1 for p in end
                                   if p[2] > PENETRATION_Z and 0 <= p[0] <= spec.PLATE_LENGTH and abs(p[1]) <= half_w)}
        assert tuple(row) == spec.RESULT_FIELDS
        with open(self.ctx.params["out"], "w") as f:
            json.dump(row, f)
