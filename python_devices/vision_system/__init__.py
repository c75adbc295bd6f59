"""vision_system: a camera that localizes the workpieces it sees in its frustum."""
import math
import time

import numpy as np

from emulator import BadRequest, Device, Param
from emulator.faults import SENSOR_FAULTS, SensorFaults
from emulator.geometry import compose, inverse


class VisionSystem(Device):
    """locates visible workpieces: /<name>/locate (emulator_msgs/Locate); frustum plus occlusion by ray casts"""

    TYPE = "vision_system"
    PARAMS = [
        Param("fov_h_deg", float, 60.0, "horizontal field of view (degrees)", positive=True, max=179),
        Param("fov_v_deg", float, 45.0, "vertical field of view (degrees)", positive=True, max=179),
        Param("near", float, 0.05, "m: the frustum starts here along the optical axis", min=0, max=1e4),
        Param("far", float, 2.0, "m: and ends here", positive=True, max=1e4),
        Param("min_visible", float, 0.3, "fraction of a workpiece's sample points that must be seen", min=0, max=1),
    ]
    # a camera's presence is what it locates: stuck_on repeats the last picture's finds (a frozen
    # image), stuck_off finds nothing, dropout does not answer (locate fails)
    FAULTS = SENSOR_FAULTS

    def configure(self, ctx):
        self.ctx = ctx
        p = ctx.params
        if not p["near"] < p["far"]:
            raise ValueError("%s: device '%s': near (%g) must be less than far (%g)"
                             % (ctx.where, ctx.name, p["near"], p["far"]))
        self.tan_h = math.tan(math.radians(p["fov_h_deg"]) / 2)
        self.tan_v = math.tan(math.radians(p["fov_v_deg"]) / 2)
        self.apex, self.q = ctx.pose  # the optical axis is the device frame's z (ROS optical convention)
        self.faults = SensorFaults()
        self.reset()
        if ctx.ros is not None:
            from emulator_msgs.msg import LocatedWorkpiece
            from emulator_msgs.srv import Locate, LocateResponse
            from geometry_msgs.msg import Point, Pose, Quaternion
            self._msgs = (LocatedWorkpiece, LocateResponse, Pose, Point, Quaternion)
            ctx.ros.service("locate", Locate, self.on_locate)

    def reset(self):
        self.calls = 0
        self.now = 0.0
        self.last_ms = self.max_ms = self.sum_ms = 0.0
        self.last_found = {}  # (type, frame) -> what the last picture found, for a frozen image

    def set_fault(self, fault, active, params):
        self.faults.set(fault, active)

    def _rotation(self):
        x, y, z, w = self.q
        return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])

    def locate(self, wtype="", frame="world"):
        """[(id, type, entity, pose in `frame`, visible fraction)] of the workpieces seen."""
        if self.faults.silent:
            raise BadRequest("%s does not answer (no image)" % self.ctx.name)
        if not self.faults.reading(True):
            return []  # stuck off: sees nothing
        if self.faults.reading(False):
            return self.last_found.get((wtype, frame or "world"), [])  # stuck on: the frozen image
        found = self._locate(wtype, frame)
        self.last_found[(wtype, frame or "world")] = found
        return found

    def _locate(self, wtype, frame):
        t0 = time.perf_counter()  # for diagnostics only: emulation logic never reads the clock
        wp = self.ctx.workpieces
        if wtype and wtype not in wp.types():
            raise BadRequest("unknown workpiece type %r (known: %s)" % (wtype, ", ".join(wp.types())))
        frame = frame or "world"
        if frame != "world" and not self.ctx.world.exists(frame):
            raise BadRequest("unknown frame %r: give 'world' or an entity's name" % frame)
        self.calls += 1
        ids = wp.ids(wtype)
        pts, owner = [], []
        for k, wid in enumerate(ids):
            sp = wp.sample_points(wid)
            pts.extend(sp)
            owner.extend([k] * len(sp))
        if not pts:
            return self._done(t0, [])
        P = np.asarray(pts, dtype=float)
        owner = np.asarray(owner)
        apex = np.asarray(self.apex, dtype=float)
        C = (P - apex) @ self._rotation()  # in the camera frame: optical axis z
        p_ = self.ctx.params
        z = C[:, 2]
        inside = ((z >= p_["near"]) & (z <= p_["far"])
                  & (np.abs(C[:, 0]) <= z * self.tan_h) & (np.abs(C[:, 1]) <= z * self.tan_v))
        idx = np.nonzero(inside)[0]
        if len(idx) == 0:
            return self._done(t0, [])
        targets = P[idx]
        origins = np.repeat(apex[None, :], len(idx), axis=0)
        names, dist = self.ctx.world.raycast_batch(origins, targets - origins, p_["far"] * 2)
        to_target = np.linalg.norm(targets - origins, axis=1)
        totals = np.bincount(owner, minlength=len(ids))
        seen = np.zeros(len(ids))
        skins = ["workpiece_%d" % wid for wid in ids]
        for j, k in enumerate(idx):
            o = owner[k]
            # seen when the first thing the ray meets is the workpiece, or nothing before it
            if names[j] == skins[o] or names[j] is None or dist[j] >= to_target[j] - 1e-3:
                seen[o] += 1
        frame_inv = inverse(self.ctx.world.pose(frame)) if frame != "world" else None
        found = []
        for o in np.nonzero(seen / np.maximum(totals, 1) >= p_["min_visible"])[0]:
            wid = ids[o]
            info = wp.info(wid)
            pose = self.ctx.world.pose(info["entity"])
            if frame_inv is not None:
                pose = compose(frame_inv, pose)
            found.append((wid, info["type"], info["entity"], pose, float(seen[o] / totals[o])))
        return self._done(t0, found)

    def _done(self, t0, found):
        ms = (time.perf_counter() - t0) * 1000
        self.last_ms = ms
        self.max_ms = max(self.max_ms, ms)
        self.sum_ms += ms
        return found

    def on_locate(self, req):
        LocatedWorkpiece, LocateResponse, Pose, Point, Quaternion = self._msgs
        try:
            found = self.locate(req.workpiece_type, req.frame)
        except BadRequest as e:
            self.ctx.event("bad_request", error=str(e))
            return LocateResponse(success=False, message=str(e))
        res = LocateResponse(success=True, message="%d visible" % len(found))
        res.header.frame_id = req.frame or "world"
        import rospy
        res.header.stamp = rospy.Time.from_sec(self.now)
        for wid, wtype, entity, (xyz, q), frac in found:
            res.workpieces.append(LocatedWorkpiece(id=wid, type=wtype, entity=entity, visible_fraction=frac,
                                                   pose=Pose(position=Point(*xyz), orientation=Quaternion(*q))))
        self.ctx.event("located", count=len(found), type=req.workpiece_type, frame=res.header.frame_id)
        return res

    def post_step(self, info):
        self.now = info.sim_time

    def diagnostics(self):
        return {"locate_calls": self.calls, "locate_ms_last": "%.3f" % self.last_ms,
                "locate_ms_mean": "%.3f" % (self.sum_ms / max(self.calls, 1)), "locate_ms_max": "%.3f" % self.max_ms}
