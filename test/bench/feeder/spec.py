"""The vibrating feeder of the paper's section 6.4, as one definition that every physics engine
in the comparison builds from: same geometry, masses, frictions, time step, vibration and
initial placement. Lengths in m, masses in kg, times in s.

Frames: the feeder frame has x along the feed (O-rings enter near x = 0 and travel to +x), z up,
and its origin on the top surface of the plate, at the feed end, mid-width. The plate is level.
"""
import math
import random

PHYSICS_DT = 0.002        # one physics step, in every engine
FRAME_DT = 0.01           # one emulator frame: the plate toggles pose once per frame
SETTLE_TIME = 0.5         # pre-placed O-rings fall and settle, plate still
VIBRATE_TIME = 2.0        # then the plate vibrates; this part is timed
GRAVITY = -9.81

PLATE_LENGTH = 1.2
PLATE_WIDTH = 0.2
PLATE_THICKNESS = 0.01

# Side plates: low friction, inclined outwards, along both long edges, so O-rings slide back in.
SIDE_ANGLE = math.radians(45)   # from the vertical, leaning outwards
SIDE_LENGTH = 0.06              # along the slope
SIDE_THICKNESS = 0.005

# Walls across the feed at both ends keep N fixed in the comparison (the free-flow experiment
# of the emulator leaves the far end open over the consumer box).
END_WALL_HEIGHT = 0.06
END_WALL_THICKNESS = 0.01

# Effective Coulomb friction of each pair, whatever an engine's rule for combining them.
FRICTION_RING_PLATE = 0.8
FRICTION_RING_RING = 0.8
FRICTION_RING_SIDE = 0.1
FRICTION_RING_BARRIER = 0.1
RESTITUTION = 0.0

# Vibration: the plate moves along DIRECTION (feeder frame) by AMPLITUDE over one frame, back
# over the next: a triangle wave of period 2 * FRAME_DT, so its speed is AMPLITUDE / FRAME_DT,
# the sign flipping every frame. It starts moving forward-up at the start of vibration.
VIBRATION_ANGLE = math.radians(25)  # above the feed direction
DIRECTION = (math.cos(VIBRATION_ANGLE), 0.0, math.sin(VIBRATION_ANGLE))
AMPLITUDE = 0.001

# Barriers: thin plates across the feed that slide down into the flow. Inserted, their lower
# edge is BARRIER_GAP above the plate (less than an O-ring's 4 mm thickness: nothing passes).
BARRIER_X = (0.45, 0.85)
BARRIER_THICKNESS = 0.004
BARRIER_HEIGHT = 0.05
BARRIER_GAP = 0.0005

# The O-ring: 30 mm outer diameter, 4 mm cross-section, as eight capsules round the ring
# (models/workpieces/types.yaml holds the same body).
RING_MASS = 0.002
RING_CAPSULES = 8
RING_CAPSULE_RADIUS = 0.002
RING_CAPSULE_LENGTH = 0.00995      # of the cylindrical part, between the hemispheres' centres
RING_CENTRE_RADIUS = 0.01201       # from the ring's centre to each capsule's centre

# Pre-placed counts of the comparison.
COUNTS = (10, 25, 50, 100, 200, 400, 800)

# Initial placement: a grid over the plate between the end walls, in layers.
GRID_PITCH = 0.034
LAYER_PITCH = 0.008
FIRST_LAYER_Z = 0.006


def ring_capsules():
    """The capsules of one O-ring in the ring's frame: (centre xyz, axis unit vector).
    The ring lies in its x-y plane; each capsule's axis is tangent to the ring."""
    out = []
    for i in range(RING_CAPSULES):
        a = (i + 0.5) * 2 * math.pi / RING_CAPSULES
        centre = (RING_CENTRE_RADIUS * math.cos(a), RING_CENTRE_RADIUS * math.sin(a), 0.0)
        axis = (-math.sin(a), math.cos(a), 0.0)
        out.append((centre, axis))
    return out


def initial_poses(n, seed=1):
    """n O-ring poses in the feeder frame: (xyz, quaternion xyzw). Deterministic for a seed;
    each ring slightly tilted so that a stack is not perfectly symmetric."""
    rng = random.Random(seed)
    margin = 0.03
    xs = []
    x = END_WALL_THICKNESS + margin
    while x < PLATE_LENGTH - END_WALL_THICKNESS - margin:
        # no column where a barrier comes down: every engine starts with nothing inside one
        if all(abs(x - b) > RING_CENTRE_RADIUS + RING_CAPSULE_RADIUS + BARRIER_THICKNESS for b in BARRIER_X):
            xs.append(x)
        x += GRID_PITCH
    cols = int((PLATE_WIDTH - 2 * margin) // GRID_PITCH) + 1
    ys = [-(cols - 1) * GRID_PITCH / 2 + i * GRID_PITCH for i in range(cols)]
    per_layer = len(xs) * len(ys)
    poses = []
    for k in range(n):
        layer, cell = divmod(k, per_layer)
        xi, yi = divmod(cell, len(ys))
        z = FIRST_LAYER_Z + layer * LAYER_PITCH
        tilt = rng.uniform(-0.15, 0.15)
        yaw = rng.uniform(-math.pi, math.pi)
        jitter = rng.uniform(-0.002, 0.002)
        poses.append(((xs[xi] + jitter, ys[yi] - jitter, z), quat_from_rpy(tilt, 0.0, yaw)))
    return poses


def quat_from_rpy(roll, pitch, yaw):
    """Quaternion (x, y, z, w) of fixed-axis roll about x, then pitch about y, then yaw about z."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def plate_offset(t):
    """The plate's displacement (feeder frame) t seconds after vibration starts: a triangle wave."""
    frames = t / FRAME_DT
    k = int(math.floor(frames))
    phase = frames - k
    s = phase if k % 2 == 0 else 1.0 - phase
    return tuple(AMPLITUDE * s * d for d in DIRECTION)


def plate_velocity(t):
    """The plate's velocity (feeder frame) t seconds after vibration starts."""
    k = int(math.floor(t / FRAME_DT))
    sign = 1.0 if k % 2 == 0 else -1.0
    return tuple(sign * AMPLITUDE / FRAME_DT * d for d in DIRECTION)


# What every engine reports per run (one CSV row).
RESULT_FIELDS = ("engine", "variant", "n", "physics_dt", "steps", "wall_s", "ms_per_step",
                 "real_time_factor", "forward_speed", "penetrated_fraction", "on_plate_end")
