"""vision_system: a camera that localizes the workpieces it sees in its frustum."""
import math

import numpy as np

from emulator import BadRequest, Device, Param
from emulator.geometry import compose, inverse, rotate


class VisionSystem(Device):
    """locates visible workpieces: /<name>/locate (emulator_msgs/Locate); frustum plus occlusion by ray casts"""

    TYPE = "vision_system"
    PARAMS = [
        Param("fov_h_deg", float, 60.0, "horizontal field of view (degrees)"),
        Param("fov_v_deg", float, 45.0, "vertical field of view (degrees)"),
        Param("near", float, 0.05, "m: the frustum starts here along the optical axis"),
        Param("far", float, 2.0, "m: and ends here"),
        Param("min_visible", float, 0.3, "fraction of a workpiece's sample points that must be seen"),
    ]

    def configure(self, ctx):
        self.ctx = ctx
        p = ctx.params
        if not (0 < p["fov_h_deg"] < 180 and 0 < p["fov_v_deg"] < 180 and 0 <= p["near"] < p["far"]):
            raise ValueError("%s: device '%s': need 0 < fov < 180 degrees and 0 <= near < far" % (ctx.where, ctx.name))
        self.tan_h = math.tan(math.radians(p["fov_h_deg"]) / 2)
        self.tan_v = math.tan(math.radians(p["fov_v_deg"]) / 2)
        self.apex, self.q = ctx.pose  # the optical axis is the device frame's z (ROS optical convention)
        self.calls = 0
        self.now = 0.0
        if ctx.ros is not None:
            from emulator_msgs.msg import LocatedWorkpiece
            from emulator_msgs.srv import Locate, LocateResponse
            from geometry_msgs.msg import Point, Pose, Quaternion
            self._msgs = (LocatedWorkpiece, LocateResponse, Pose, Point, Quaternion)
            ctx.ros.service("locate", Locate, self.on_locate)

    def in_frustum(self, p):
        c = rotate((-self.q[0], -self.q[1], -self.q[2], self.q[3]), tuple(p[i] - self.apex[i] for i in range(3)))
        z = c[2]
        p_ = self.ctx.params
        return p_["near"] <= z <= p_["far"] and abs(c[0]) <= z * self.tan_h and abs(c[1]) <= z * self.tan_v

    def locate(self, wtype="", frame="world"):
        """[(id, type, entity, pose in `frame`, visible fraction)] of the workpieces seen."""
        wp = self.ctx.workpieces
        if wtype and wtype not in wp.types():
            raise BadRequest("unknown workpiece type %r (known: %s)" % (wtype, ", ".join(wp.types())))
        frame = frame or "world"
        if frame != "world" and not self.ctx.world.exists(frame):
            raise BadRequest("unknown frame %r: give 'world' or an entity's name" % frame)
        self.calls += 1
        # candidates: sample points in the frustum; then one batch of rays for all of them
        cands, points = [], []
        for wid in wp.ids(wtype):
            inside = [pt for pt in wp.sample_points(wid) if self.in_frustum(pt)]
            if inside:
                cands.append((wid, len(points), len(inside), len(wp.sample_points(wid))))
                points.extend(inside)
        if not points:
            return []
        targets = np.asarray(points, dtype=float)
        origins = np.repeat(np.asarray([self.apex], dtype=float), len(points), axis=0)
        names, dist = self.ctx.world.raycast_batch(origins, targets - origins, self.ctx.params["far"] * 2)
        to_target = np.linalg.norm(targets - origins, axis=1)
        frame_inv = inverse(self.ctx.world.pose(frame)) if frame != "world" else None
        found = []
        for wid, first, n_in, n_all in cands:
            info = wp.info(wid)
            skin = info["entity"]
            seen = 0
            for k in range(first, first + n_in):
                # seen when the first thing the ray meets is the workpiece, or nothing before it
                if names[k] == skin or names[k] is None or dist[k] >= to_target[k] - 1e-3:
                    seen += 1
            fraction = seen / float(n_all)
            if fraction < self.ctx.params["min_visible"]:
                continue
            pose = self.ctx.world.pose(skin)
            if frame_inv is not None:
                pose = compose(frame_inv, pose)
            found.append((wid, info["type"], skin, pose, fraction))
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
        return {"locate_calls": self.calls}
