"""entity_spawner: creates and removes entities, on ROS service calls or at a fixed rate."""
import math

import yaml

from emulator import BadRequest, Device, Param

SHAPE_SIZES = {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2}
OVERLAP_TOLERANCE = 0.002  # m a dynamic spawn may reach into what is there already


def _shape_entry(check, shape, size):
    """The scene entry of a shape; `check(param, value, what)` holds the values to the ranges
    the parameters declare (ctx.check: a request is refused as the scene's value would be)."""
    check("shape", shape, "shape")
    if len(size) != SHAPE_SIZES[shape]:
        raise BadRequest("a %s needs %d size values, got %d" % (shape, SHAPE_SIZES[shape], len(size)))
    for v in size:
        check("size", v, "size values")
    if shape == "box":
        return {"box": [float(v) for v in size]}
    if shape == "sphere":
        return {"sphere": float(size[0])}
    return {shape: {"radius": float(size[0]), "length": float(size[1])}}


class EntitySpawner(Device):
    """spawns entities on /<name>/spawn (emulator_msgs/Spawn) or at a rate; removes on /<name>/remove"""

    TYPE = "entity_spawner"
    PARAMS = [
        Param("shape", str, "box", "shape of what the rate mode spawns", choices=sorted(SHAPE_SIZES)),
        Param("size", (float,), [0.1, 0.1, 0.1],
              "its size (m): box [x, y, z]; sphere [r]; cylinder, capsule [r, length]",
              min=1e-5, max=1e4),
        Param("mass", float, 1.0, "kg, for dynamic bodies", min=1e-6, max=1e6),
        Param("body", str, "dynamic", "what it spawns", choices=["static", "kinematic", "dynamic"]),
        Param("rate", float, 0.0, "entities per second of sim time at the device pose; 0: only on request",
              min=0, max=1000),
        Param("lifetime", float, 0.0, "seconds of sim time after which a spawned entity is removed; 0: never",
              min=0, max=1e6),
        Param("max_entities", int, 100, "at most this many of its entities exist at once", min=1, max=1000000),
        Param("color", str, "orange", "colour tag of spawned entities (for markers and pictures)"),
    ]

    def configure(self, ctx):
        self.ctx = ctx
        p = ctx.params
        try:
            self.default_shape = _shape_entry(ctx.check, p["shape"], p["size"])  # the size count
        except BadRequest as e:
            raise ValueError("%s: device '%s': parameter 'size': %s" % (ctx.where, ctx.name, e))
        self.reset()
        if ctx.ros is not None:
            from emulator_msgs.srv import Remove, RemoveResponse, Spawn, SpawnResponse
            from std_msgs.msg import Int32
            self._SpawnResponse, self._RemoveResponse = SpawnResponse, RemoveResponse
            self.count_pub = ctx.ros.publisher("count", Int32, latch=True)
            ctx.ros.service("spawn", Spawn, self.on_spawn)
            ctx.ros.service("remove", Remove, self.on_remove)
            self._publish_count()

    def reset(self):
        # what it made goes (the emulator's reset has removed it already; its own reset has not)
        for name in getattr(self, "spawned", {}):
            if self.ctx.world.exists(name):
                self.ctx.world.remove(name)
        self.spawned = {}        # name -> run time of birth
        self.serial = 0
        self.next_rate_spawn = 0.0
        self.now = 0.0
        self._publish_count()

    # --- the frame ----------------------------------------------------------------------
    def pre_step(self, info):
        self.now = info.run_time  # a reset run spawns when the first did
        p = self.ctx.params
        if p["rate"] > 0 and self.now >= self.next_rate_spawn:
            self.next_rate_spawn = self.now + 1.0 / p["rate"]
            if len(self.spawned) < p["max_entities"]:
                xyz, quat = self.ctx.pose
                self._spawn("", self.default_shape, p["body"], p["mass"], xyz, quat, "world")
        if p["lifetime"] > 0:
            for name, born in list(self.spawned.items()):
                if self.now - born >= p["lifetime"]:
                    self._remove(name, "lifetime")

    # --- services -----------------------------------------------------------------------
    def on_spawn(self, req):
        shape = _shape_entry(self.ctx.check, req.shape or self.ctx.params["shape"],
                             list(req.size) or self.ctx.params["size"])
        pos, ori = req.pose.position, req.pose.orientation
        xyz = [pos.x, pos.y, pos.z]
        quat = [ori.x, ori.y, ori.z, ori.w]
        for label, vals in (("pose.position", xyz), ("pose.orientation", quat)):
            if not all(math.isfinite(v) for v in vals):
                raise BadRequest("%s has a NaN or infinite value: %r" % (label, vals))
        if all(v == 0 for v in quat):
            quat = [0.0, 0.0, 0.0, 1.0]  # an unset orientation means none
        body = self.ctx.check("body", req.body or self.ctx.params["body"])
        if req.mass != 0:  # 0: unset, the parameter's
            self.ctx.check("mass", req.mass)
        frame = req.frame or "world"
        if frame != "world" and not self.ctx.world.exists(frame):
            raise BadRequest("frame %r is not an entity" % frame)
        if len(self.spawned) >= self.ctx.params["max_entities"]:
            raise BadRequest("already %d entities, the max_entities of this spawner" % len(self.spawned))
        name = self._spawn(req.name, shape, body, req.mass or self.ctx.params["mass"], xyz, quat, frame)
        return self._SpawnResponse(success=True, message="spawned", name=name)

    def on_remove(self, req):
        if req.name not in self.spawned:
            raise BadRequest("%r was not spawned by %s (or is gone)" % (req.name, self.ctx.name))
        self._remove(req.name, "request")
        return self._RemoveResponse(success=True, message="removed")

    # --- the work -----------------------------------------------------------------------
    def _spawn(self, name, shape, body, mass, xyz, quat, frame):
        if not name:
            self.serial += 1
            name = "%s_%d" % (self.ctx.name, self.serial)
            while self.ctx.world.exists(name):
                self.serial += 1
                name = "%s_%d" % (self.ctx.name, self.serial)
        elif self.ctx.world.exists(name):
            raise BadRequest("an entity named %r exists already" % name)
        entry = {
            "name": name,
            "body": body,
            "mass": float(mass),
            "pose": {"xyz": [float(v) for v in xyz], "quat": [float(v) for v in quat]},
            "shapes": [shape],
            "tags": {"spawned_by": self.ctx.name, "color": self.ctx.params["color"]},
        }
        if frame != "world":
            entry["parent"] = frame
        try:
            self.ctx.world.spawn(yaml.safe_dump(entry))
        except ValueError as e:
            raise BadRequest(str(e))
        if body == "dynamic":
            # a body made inside another would be flung out by the solver: refused instead
            # (resting on a surface, or a hair into it, is fine)
            overlap = self.ctx.world.deepest_overlap(name)
            if overlap is not None and overlap[0] > OVERLAP_TOLERANCE:
                self.ctx.world.remove(name)
                raise BadRequest("%r would be made %.3f m inside %r: give a pose clear of it"
                                 % (name, overlap[0], overlap[1]))
        self.spawned[name] = self.now
        self.ctx.event("spawned", entity=name, shape=next(iter(shape)), body=body, xyz=list(xyz), frame=frame)
        self._publish_count()
        return name

    def _remove(self, name, reason):
        if self.ctx.world.exists(name):
            self.ctx.world.remove(name)
        del self.spawned[name]
        self.ctx.event("removed", entity=name, reason=reason)
        self._publish_count()

    def _publish_count(self):
        if getattr(self, "count_pub", None) is not None:
            from std_msgs.msg import Int32
            self.count_pub.publish(Int32(data=len(self.spawned)))

    def diagnostics(self):
        return {"spawned": len(self.spawned)}
