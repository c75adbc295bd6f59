"""What the engine modules of the feeder comparison share beyond spec.py: the static geometry
derived from the spec (side plates, end walls, barriers as boxes), the O-ring's inertia from its
eight capsules, the step schedule, the run loop's bookkeeping (timing, forward speed,
penetration, what is left on the plate) and the command line of a single engine module.

Only numbers from spec.py go in; nothing here is engine specific. Choices the spec leaves open
are made here once, for every engine:
- only the plate vibrates; side plates, end walls and barriers are fixed;
- the end walls take the barriers' friction (FRICTION_RING_BARRIER): spec.py gives none;
- the O-ring's inertia is that of its eight capsules at uniform density (not an engine's own
  approximation, e.g. Bullet's bounding box of a compound shape).
"""
import argparse
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import spec  # noqa: E402

STEPS_PER_FRAME = int(round(spec.FRAME_DT / spec.PHYSICS_DT))
SETTLE_STEPS = int(round(spec.SETTLE_TIME / spec.PHYSICS_DT))
VIBRATE_STEPS = int(round(spec.VIBRATE_TIME / spec.PHYSICS_DT))
PENETRATION_Z = -0.001
VARIANTS = ("free", "barrier")


# ---------------------------------------------------------------- geometry (feeder frame)

def box(name, centre, half, roll=0.0, friction=0.0):
    """A box: centre xyz, half extents, rotation about x (rad), effective pair friction."""
    return {"name": name, "centre": tuple(centre), "half": tuple(half), "roll": roll,
            "quat": spec.quat_from_rpy(roll, 0.0, 0.0), "friction": friction}


def plate_box():
    """The plate at rest: its top face at z = 0, from x = 0 to PLATE_LENGTH."""
    return box("plate", (spec.PLATE_LENGTH / 2, 0.0, -spec.PLATE_THICKNESS / 2),
               (spec.PLATE_LENGTH / 2, spec.PLATE_WIDTH / 2, spec.PLATE_THICKNESS / 2),
               friction=spec.FRICTION_RING_PLATE)


def trough_width(z):
    """Width between the side plates' inner faces at height z, plus both plates' thickness:
    what a wall across the feed reaching up to z spans to close the channel."""
    return spec.PLATE_WIDTH + 2 * z * math.tan(spec.SIDE_ANGLE) + 2 * spec.SIDE_THICKNESS


def static_boxes(variant):
    """Fixed boxes: two side plates, two end walls and, for 'barrier', the two barriers."""
    a = spec.SIDE_ANGLE
    out = []
    for s, name in ((1, "side_left"), (-1, "side_right")):
        # Inner face through the plate's long edge, leaning outwards by SIDE_ANGLE.
        edge = (0.0, s * spec.PLATE_WIDTH / 2, 0.0)
        up = (0.0, s * math.sin(a), math.cos(a))           # along the slope
        out_n = (0.0, s * math.cos(a), -math.sin(a))       # away from the channel
        c = tuple(edge[i] + up[i] * spec.SIDE_LENGTH / 2 + out_n[i] * spec.SIDE_THICKNESS / 2
                  for i in range(3))
        c = (spec.PLATE_LENGTH / 2, c[1], c[2])
        out.append(box(name, c, (spec.PLATE_LENGTH / 2, spec.SIDE_THICKNESS / 2,
                                 spec.SIDE_LENGTH / 2), roll=-s * a,
                       friction=spec.FRICTION_RING_SIDE))
    h = spec.END_WALL_HEIGHT
    for name, x in (("wall_feed", spec.END_WALL_THICKNESS / 2),
                    ("wall_far", spec.PLATE_LENGTH - spec.END_WALL_THICKNESS / 2)):
        out.append(box(name, (x, 0.0, h / 2),
                       (spec.END_WALL_THICKNESS / 2, trough_width(h) / 2, h / 2),
                       friction=spec.FRICTION_RING_BARRIER))
    if variant == "barrier":
        top = spec.BARRIER_GAP + spec.BARRIER_HEIGHT
        for i, x in enumerate(spec.BARRIER_X):
            out.append(box("barrier%d" % i, (x, 0.0, spec.BARRIER_GAP + spec.BARRIER_HEIGHT / 2),
                           (spec.BARRIER_THICKNESS / 2, trough_width(top) / 2,
                            spec.BARRIER_HEIGHT / 2),
                           friction=spec.FRICTION_RING_BARRIER))
    elif variant != "free":
        raise ValueError("variant must be one of %s" % (VARIANTS,))
    return out


# ---------------------------------------------------------------- the O-ring's inertia

def capsule_inertia(m, r, h):
    """(I_axis, I_perp) of a solid capsule of mass m about its centre: radius r, cylinder
    length h between the hemispheres' centres."""
    vc = math.pi * r * r * h
    vs = 4.0 / 3.0 * math.pi * r ** 3
    mc, ms = m * vc / (vc + vs), m * vs / (vc + vs)
    i_axis = mc * r * r / 2 + ms * 2 * r * r / 5
    i_perp = mc * (r * r / 4 + h * h / 12) + ms * (2 * r * r / 5 + h * h / 4 + 3 * h * r / 8)
    return i_axis, i_perp


def ring_inertia():
    """Principal inertia (Ixx, Iyy, Izz) of the O-ring about its centre, in the ring's frame
    (ring in its x-y plane): eight capsules of uniform density and total mass RING_MASS."""
    m = spec.RING_MASS / spec.RING_CAPSULES
    ia, ip = capsule_inertia(m, spec.RING_CAPSULE_RADIUS, spec.RING_CAPSULE_LENGTH)
    inertia = [[0.0] * 3 for _ in range(3)]
    for c, u in spec.ring_capsules():
        for i in range(3):
            for j in range(3):
                d = 1.0 if i == j else 0.0
                # capsule about its own centre, then parallel axis to the ring's centre
                inertia[i][j] += ip * d + (ia - ip) * u[i] * u[j]
                inertia[i][j] += m * (sum(x * x for x in c) * d - c[i] * c[j])
    return (inertia[0][0], inertia[1][1], inertia[2][2])


# ---------------------------------------------------------------- the plate's motion per step

def plate_offset_at_step(k):
    """The plate's offset at the start of vibration step k (time k * PHYSICS_DT)."""
    return spec.plate_offset(k * spec.PHYSICS_DT)


def plate_velocity_over_step(k):
    """The plate's velocity during vibration step k, sampled mid-step so that a frame boundary
    on a step boundary never rounds the wrong way."""
    return spec.plate_velocity((k + 0.5) * spec.PHYSICS_DT)


def along(vec):
    """Component of a feeder-frame vector along DIRECTION."""
    return sum(vec[i] * spec.DIRECTION[i] for i in range(3))


# ---------------------------------------------------------------- the run loop

def run_loop(engine, variant, n, settle_step, vibrate_step, ring_positions, extra=None):
    """The schedule every engine module runs.

    settle_step(): one physics step with the plate still.
    vibrate_step(k): one physics step of vibration, k = 0 .. VIBRATE_STEPS-1; it sets the
        plate's motion for that step and steps the world.
    ring_positions(): the rings' centres [(x, y, z)], read at frame boundaries only, outside
        the timed part.
    Only the vibration steps are timed (time.perf_counter around each frame's steps)."""
    penetrated = [False] * n

    def sample():
        pos = ring_positions()
        for i, p in enumerate(pos):
            if p[2] < PENETRATION_Z:
                penetrated[i] = True
        return pos

    for k in range(SETTLE_STEPS):
        settle_step()
        if (k + 1) % STEPS_PER_FRAME == 0:
            sample()
    start = sample()
    wall = 0.0
    k = 0
    while k < VIBRATE_STEPS:
        t0 = time.perf_counter()
        for _ in range(STEPS_PER_FRAME):
            vibrate_step(k)
            k += 1
        wall += time.perf_counter() - t0
        end = sample()
    half_w = spec.PLATE_WIDTH / 2 + spec.SIDE_LENGTH * math.sin(spec.SIDE_ANGLE)
    on_plate = sum(1 for p in end
                   if p[2] > PENETRATION_Z and 0.0 <= p[0] <= spec.PLATE_LENGTH
                   and abs(p[1]) <= half_w)
    fwd = sum(e[0] - s[0] for s, e in zip(start, end)) / n / spec.VIBRATE_TIME if n else 0.0
    row = {"engine": engine, "variant": variant, "n": n, "physics_dt": spec.PHYSICS_DT,
           "steps": VIBRATE_STEPS, "wall_s": round(wall, 6),
           "ms_per_step": round(wall / VIBRATE_STEPS * 1000, 6),
           "real_time_factor": round(spec.VIBRATE_TIME / wall, 6),
           "forward_speed": round(fwd, 6),
           "penetrated_fraction": round(sum(penetrated) / n, 6) if n else 0.0,
           "on_plate_end": on_plate}
    assert tuple(row) == spec.RESULT_FIELDS
    # Sanity, not in the CSV: rings before the first barrier, between them, after the second
    # (x of the barriers in both variants), at the start and the end of vibration.
    row["_zones_start"] = zones(start)
    row["_zones_end"] = zones(end)
    if extra:
        row = dict(row, **{"_" + k: v for k, v in extra.items()})
    return row


def zones(positions):
    edges = list(spec.BARRIER_X)
    out = [0] * (len(edges) + 1)
    for p in positions:
        out[sum(1 for e in edges if p[0] > e)] += 1
    return out


def main(run, description):
    """Command line of an engine module: prints run()'s dict as JSON."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--variant", choices=VARIANTS, default="free")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sleep", action="store_true", help="let resting rings sleep (where the engine can)")
    a = ap.parse_args()
    print(json.dumps(run(a.n, a.variant, seed=a.seed, sleep=a.sleep)))
