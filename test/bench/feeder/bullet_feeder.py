"""The feeder scene of spec.py in PyBullet (DIRECT mode, no GUI).

    bench_out/venv/bin/python test/bench/feeder/bullet_feeder.py --n 100 --variant free

Modelling choices (README.md has the reasons):
- Friction: Bullet combines a pair as the product of the two bodies' frictions. The O-ring gets
  sqrt(FRICTION_RING_RING), every other body FRICTION_RING_X / sqrt(FRICTION_RING_RING), so each
  product is the spec's pair value. Restitution 0 on all; no rolling or spinning friction.
- The plate is the one link of a fixed-base multibody, on a prismatic joint along DIRECTION,
  driven by a velocity motor (target = the triangle wave's velocity, a force limit far above
  anything the rings can push back). Its velocity is a solver variable, so contacts see it and
  friction drags the rings; its position is the integral of that velocity, i.e. the triangle
  wave itself. A static body moved with resetBasePositionAndOrientation would teleport instead
  (zero velocity in contacts), and Bullet treats a mass-0 body as static, not kinematic.
- O-rings: maximal-coordinate rigid bodies (btRigidBody), one shared compound shape of eight
  capsules, mass RING_MASS, inertia of the capsules (feeder_common.ring_inertia), sleeping off unless --sleep.
- Solver: PyBullet's defaults (sequential impulse, 50 iterations, its ERP and split impulse
  settings); fixedTimeStep = PHYSICS_DT, one substep.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import feeder_common as fc  # noqa: E402
import spec  # noqa: E402

import pybullet as p  # noqa: E402

PLATE_MASS = 20.0          # about a steel plate of the spec's size; the motor sets its speed
MOTOR_FORCE = 1.0e6        # N, far above the plate's weight and any push from the rings
GROUP_RING, GROUP_FIXED = 1, 2   # collision groups: rings meet everything, fixed parts only rings


def _capsule_quat(axis):
    """Quaternion turning a capsule's local z (Bullet's capsule axis) onto `axis` (in x-y)."""
    yaw = math.atan2(-axis[0], axis[1])
    return spec.quat_from_rpy(-math.pi / 2, 0.0, yaw)


def build(n, variant, seed=1, sleep=False):
    cid = p.connect(p.DIRECT)
    p.resetSimulation(physicsClientId=cid)
    p.setGravity(0, 0, spec.GRAVITY, physicsClientId=cid)
    p.setPhysicsEngineParameter(fixedTimeStep=spec.PHYSICS_DT, numSubSteps=1,
                                physicsClientId=cid)
    f_ring = math.sqrt(spec.FRICTION_RING_RING)

    def other(f_pair):
        return f_pair / f_ring

    def dyn(body, link, friction):
        p.changeDynamics(body, link, lateralFriction=friction, rollingFriction=0.0,
                         spinningFriction=0.0, restitution=spec.RESTITUTION,
                         physicsClientId=cid)

    # Fixed boxes
    for b in fc.static_boxes(variant):
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=b["half"], physicsClientId=cid)
        body = p.createMultiBody(0, shape, basePosition=b["centre"],
                                 baseOrientation=b["quat"], useMaximalCoordinates=True,
                                 physicsClientId=cid)
        dyn(body, -1, other(b["friction"]))
        p.setCollisionFilterGroupMask(body, -1, GROUP_FIXED, GROUP_RING, physicsClientId=cid)

    # The plate: link 0 of a fixed base at the origin, prismatic along DIRECTION.
    pb = fc.plate_box()
    plate_shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=pb["half"],
                                         physicsClientId=cid)
    plate = p.createMultiBody(
        baseMass=0, baseCollisionShapeIndex=-1, basePosition=(0, 0, 0),
        linkMasses=[PLATE_MASS], linkCollisionShapeIndices=[plate_shape],
        linkVisualShapeIndices=[-1], linkPositions=[pb["centre"]],
        linkOrientations=[(0, 0, 0, 1)], linkInertialFramePositions=[(0, 0, 0)],
        linkInertialFrameOrientations=[(0, 0, 0, 1)], linkParentIndices=[0],
        linkJointTypes=[p.JOINT_PRISMATIC], linkJointAxis=[spec.DIRECTION],
        physicsClientId=cid)
    dyn(plate, 0, other(spec.FRICTION_RING_PLATE))
    # The plate is a dynamic link: without this it would hit the fixed walls it slides under.
    p.setCollisionFilterGroupMask(plate, 0, GROUP_FIXED, GROUP_RING, physicsClientId=cid)
    p.changeDynamics(plate, 0, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                     physicsClientId=cid)
    # A multibody that has been still falls asleep: it then keeps its velocity in contacts
    # but no longer integrates its position. The plate must never sleep.
    p.changeDynamics(plate, -1, linearDamping=0.0, angularDamping=0.0,
                     activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=cid)

    def drive(v):
        p.setJointMotorControl2(plate, 0, p.VELOCITY_CONTROL, targetVelocity=v,
                                force=MOTOR_FORCE, physicsClientId=cid)

    drive(0.0)

    # O-rings
    caps = spec.ring_capsules()
    ring_shape = p.createCollisionShapeArray(
        [p.GEOM_CAPSULE] * len(caps), radii=[spec.RING_CAPSULE_RADIUS] * len(caps),
        lengths=[spec.RING_CAPSULE_LENGTH] * len(caps),
        collisionFramePositions=[c for c, _ in caps],
        collisionFrameOrientations=[_capsule_quat(u) for _, u in caps], physicsClientId=cid)
    inertia = fc.ring_inertia()
    rings = []
    for pos, quat in spec.initial_poses(n, seed):
        r = p.createMultiBody(spec.RING_MASS, ring_shape, basePosition=pos,
                              baseOrientation=quat, useMaximalCoordinates=True,
                              physicsClientId=cid)
        # rings sleep only when the comparison lets every engine's rest bodies sleep (--sleep)
        p.changeDynamics(r, -1, mass=spec.RING_MASS, localInertiaDiagonal=inertia, linearDamping=0.0,
                         angularDamping=0.0,
                         activationState=(p.ACTIVATION_STATE_ENABLE_SLEEPING if sleep
                                          else p.ACTIVATION_STATE_DISABLE_SLEEPING),
                         physicsClientId=cid)
        dyn(r, -1, f_ring)
        p.setCollisionFilterGroupMask(r, -1, GROUP_RING, GROUP_RING | GROUP_FIXED,
                                      physicsClientId=cid)
        rings.append(r)
    return cid, plate, rings, drive


def run(n, variant, seed=1, sleep=False):
    cid, plate, rings, drive = build(n, variant, seed, sleep)
    last = [None]

    def settle_step():
        p.stepSimulation(physicsClientId=cid)

    def vibrate_step(k):
        v = fc.along(fc.plate_velocity_over_step(k))
        if v != last[0]:
            drive(v)
            last[0] = v
        p.stepSimulation(physicsClientId=cid)

    def ring_positions():
        return [p.getBasePositionAndOrientation(r, physicsClientId=cid)[0] for r in rings]

    try:
        plate_start = p.getJointState(plate, 0, physicsClientId=cid)[0]
        row = fc.run_loop("bullet", variant, n, settle_step, vibrate_step, ring_positions)
        # The plate must have followed the triangle wave (ends where it started after an
        # even number of frames): a check that the motor is in charge.
        plate_end = p.getJointState(plate, 0, physicsClientId=cid)[0]
        row["_plate_drift_m"] = plate_end - plate_start
        row["_solver"] = "PyBullet %s defaults: %s" % (
            p.getAPIVersion(physicsClientId=cid),
            {k: v for k, v in p.getPhysicsEngineParameters(physicsClientId=cid).items()
             if k in ("fixedTimeStep", "numSubSteps", "numSolverIterations")})
    finally:
        p.disconnect(physicsClientId=cid)
    return row


if __name__ == "__main__":
    fc.main(run, "The spec's feeder scene in PyBullet")
