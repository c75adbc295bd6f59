"""The feeder scene of spec.py in MuJoCo, built as an MJCF string.

    bench_out/venv/bin/python test/bench/feeder/mujoco_feeder.py --n 100 --variant free

Modelling choices (README.md has the reasons):
- Friction: MuJoCo takes the larger of two geoms' frictions unless their priorities differ, in
  which case the higher priority geom's friction is used. Every fixed geom and the plate have
  priority 1 and their pair friction from the spec; the O-rings have priority 0 and
  FRICTION_RING_RING (the max of two equal values). condim 3 everywhere (sliding friction only,
  as in the other engines), restitution: MuJoCo has none (solref's damping ratio 1 is its
  default, critically damped contacts).
- The plate is a body on a slide joint along DIRECTION whose qpos and qvel are prescribed
  before every step (qpos = the triangle wave, qvel = its velocity over the step). Because the
  plate's velocity is a degree of freedom, contacts see it and friction drags the rings. It is
  gravity compensated and very heavy (joint armature), so that what the contacts do to it
  within one step is negligible; the prescription then overwrites it. A mocap body would
  teleport instead: contacts see zero velocity on it.
- O-rings: free bodies, eight capsule geoms each (fromto), explicit inertial (mass RING_MASS,
  inertia of the capsules: feeder_common.ring_inertia).
- Contacts between fixed parts and the plate are off (contype/conaffinity): rings collide with
  everything, fixed parts and the plate only with rings.
- Solver: MuJoCo's defaults (Newton, pyramidal cone, Euler integrator, 100 iterations,
  tolerance 1e-8, default solref/solimp); timestep = PHYSICS_DT. The run's dict reports them.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import feeder_common as fc  # noqa: E402
import spec  # noqa: E402

import mujoco  # noqa: E402

PLATE_ARMATURE = 1.0e6     # kg of apparent inertia along the slide: effectively kinematic
PLATE_MASS = 20.0


def _f(v):
    return " ".join("%.9g" % x for x in v)


def _quat_wxyz(q):
    return (q[3], q[0], q[1], q[2])


def mjcf(n, variant, seed=1):
    fixed = []
    for b in fc.static_boxes(variant):
        fixed.append('<geom name="%s" type="box" pos="%s" quat="%s" size="%s" friction="%g 0 0"'
                     ' priority="1" condim="3" contype="2" conaffinity="1" group="1"/>'
                     % (b["name"], _f(b["centre"]), _f(_quat_wxyz(b["quat"])), _f(b["half"]),
                        b["friction"]))
    pb = fc.plate_box()
    caps = []
    for c, u in spec.ring_capsules():
        h = spec.RING_CAPSULE_LENGTH / 2
        a = tuple(c[i] - u[i] * h for i in range(3))
        b = tuple(c[i] + u[i] * h for i in range(3))
        caps.append('<geom type="capsule" size="%g" fromto="%s %s"/>'
                    % (spec.RING_CAPSULE_RADIUS, _f(a), _f(b)))
    caps = "".join(caps)
    inertia = fc.ring_inertia()
    rings = []
    for i, (pos, quat) in enumerate(spec.initial_poses(n, seed)):
        rings.append('<body name="ring%d" pos="%s" quat="%s"><freejoint/>'
                     '<inertial pos="0 0 0" mass="%g" diaginertia="%s"/>%s</body>'
                     % (i, _f(pos), _f(_quat_wxyz(quat)), spec.RING_MASS, _f(inertia), caps))
    return """
<mujoco model="feeder">
  <option timestep="{dt}" gravity="0 0 {g}"/>
  <size memory="{mem}M"/>
  <default>
    <geom condim="3" friction="{fr} 0 0" priority="0" contype="1" conaffinity="1"/>
  </default>
  <worldbody>
    {fixed}
    <body name="plate" pos="0 0 0" gravcomp="1">
      <joint name="vib" type="slide" axis="{axis}" armature="{arm}" damping="0"/>
      <geom name="plate" type="box" pos="{ppos}" size="{psize}" friction="{pf} 0 0"
            priority="1" contype="2" conaffinity="1" mass="{pm}"/>
    </body>
    {rings}
  </worldbody>
</mujoco>
""".format(dt=spec.PHYSICS_DT, g=spec.GRAVITY, fr=spec.FRICTION_RING_RING, fixed="\n    ".join(fixed),
           axis=_f(spec.DIRECTION), arm=PLATE_ARMATURE, ppos=_f(pb["centre"]), psize=_f(pb["half"]),
           pf=pb["friction"], pm=PLATE_MASS, rings="\n    ".join(rings),
           mem=max(64, n // 2))


def build(n, variant, seed=1):
    m = mujoco.MjModel.from_xml_string(mjcf(n, variant, seed))
    d = mujoco.MjData(m)
    return m, d


def run(n, variant, seed=1, sleep=False):
    # MuJoCo has no sleeping bodies: with --sleep it runs as without (the row says so)
    m, d = build(n, variant, seed)
    jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "vib")
    qa, va = m.jnt_qposadr[jid], m.jnt_dofadr[jid]
    ring_bodies = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ring%d" % i) for i in range(n)]
    first = ring_bodies[0] if n else 0
    assert ring_bodies == list(range(first, first + n))

    def settle_step():
        d.qpos[qa] = 0.0
        d.qvel[va] = 0.0
        mujoco.mj_step(m, d)

    def vibrate_step(k):
        d.qpos[qa] = fc.along(fc.plate_offset_at_step(k))
        d.qvel[va] = fc.along(fc.plate_velocity_over_step(k))
        mujoco.mj_step(m, d)

    def ring_positions():
        return d.xpos[first:first + n].tolist()

    row = fc.run_loop("mujoco", variant, n, settle_step, vibrate_step, ring_positions)
    o = m.opt
    row["_solver"] = ("MuJoCo %s: solver=%s cone=%s integrator=%s iterations=%d tolerance=%g "
                      "ls_iterations=%d noslip=%d" % (
                          mujoco.mj_versionString(), mujoco.mjtSolver(o.solver).name,
                          mujoco.mjtCone(o.cone).name, mujoco.mjtIntegrator(o.integrator).name,
                          o.iterations, o.tolerance, o.ls_iterations, o.noslip_iterations))
    row["_ncon_end"] = int(d.ncon)
    return row


if __name__ == "__main__":
    fc.main(run, "The spec's feeder scene in MuJoCo")
