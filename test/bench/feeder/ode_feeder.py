"""The feeder comparison's plain-ODE engine: spec.py's scene written straight against ODE by
bench_feeder_ode (ode_feeder.cpp), with the emulator's physics choices and none of its
bookkeeping: the comparison's measure of what the emulator's core costs on top of ODE. This
module writes the scene (the same fixed boxes, plate, O-ring and start poses as the emulator's
module, the plate's motion per step) and runs the binary.

    python ode_feeder.py --n 100 --variant barrier [--sleep]
"""
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import feeder_common as fc  # noqa: E402
import spec  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
BINARY = os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator", "bench_feeder_ode")


def capsule_quat(axis):
    """The rotation taking ODE's capsule axis (z) onto `axis` (a unit vector in the x-y plane)."""
    # about the horizontal axis z x axis, by 90 degrees
    ax, ay = -axis[1], axis[0]
    norm = math.hypot(ax, ay)
    s = math.sin(math.pi / 4)
    return [s * ax / norm, s * ay / norm, 0.0, math.cos(math.pi / 4)]


def scene(n, variant, seed, sleep):
    plate = fc.plate_box()
    motion = []
    for k in range(fc.VIBRATE_STEPS):
        motion.append([list(fc.plate_offset_at_step(k + 1)), list(fc.plate_velocity_over_step(k))])
    return {
        "variant": variant,
        "settings": {"physics_dt": spec.PHYSICS_DT, "steps_per_frame": fc.STEPS_PER_FRAME,
                     "settle_steps": fc.SETTLE_STEPS, "vibrate_steps": fc.VIBRATE_STEPS,
                     "gravity": [0, 0, spec.GRAVITY], "erp": 0.2, "cfm": 1e-5, "solver_iterations": 20,
                     "max_contacts": 4, "auto_disable": sleep},
        "statics": [{"centre": list(b["centre"]), "half": list(b["half"]), "quat": list(b["quat"]),
                     "friction": b["friction"]} for b in fc.static_boxes(variant)],
        "plate": {"centre": list(plate["centre"]), "half": list(plate["half"]), "friction": plate["friction"]},
        "ring": {"mass": spec.RING_MASS, "friction": spec.FRICTION_RING_RING,
                 "capsules": [{"radius": spec.RING_CAPSULE_RADIUS, "length": spec.RING_CAPSULE_LENGTH,
                               "centre": list(c), "quat": capsule_quat(a)} for c, a in spec.ring_capsules()]},
        "rings": [{"xyz": list(xyz), "quat": list(q)} for xyz, q in spec.initial_poses(n, seed)],
        "plate_motion": motion,
        "plate_length": spec.PLATE_LENGTH,
        "on_plate_half_width": spec.PLATE_WIDTH / 2 + spec.SIDE_LENGTH * math.sin(spec.SIDE_ANGLE),
    }


def run(n, variant, seed=1, sleep=False):
    if not os.path.exists(BINARY):
        raise RuntimeError("%s is not built (scripts/build tests)" % BINARY)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "feeder_ode.yaml")
        with open(path, "w") as f:
            json.dump(scene(n, variant, seed, sleep), f)  # JSON is YAML
        r = subprocess.run([BINARY, path], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError("bench_feeder_ode failed (%d): %s" % (r.returncode, r.stderr[-2000:]))
        return json.loads(r.stdout.strip().splitlines()[-1])


if __name__ == "__main__":
    fc.main(run, __doc__)
