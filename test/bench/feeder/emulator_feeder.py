"""The feeder comparison's emulator engine: the scene of spec.py as an emulator scene (the
`feeder` device for the vibrating plate, the fixed boxes of feeder_common as static entities,
the O-ring of models/workpieces/types.yaml), run by the emulator binary in free mode without
ROS; the ring_probe device (devices/) places the rings and measures the vibration phase.

    python emulator_feeder.py --n 100 --variant barrier
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import feeder_common as fc  # noqa: E402
import spec  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
EMULATOR = os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator", "emulator")
TYPES = os.path.join(ROOT, "models", "workpieces", "types.yaml")


def scene(n, variant, seed, out, sleep=False):
    substeps = int(round(spec.FRAME_DT / spec.PHYSICS_DT))
    lines = [
        "scene: {name: feeder_compare, frame_rate: %g, substeps: %d, max_contacts: 4, solver_iterations: 20, "
        "gravity: [0, 0, %g], auto_disable: %s}"
        % (1 / spec.FRAME_DT, substeps, spec.GRAVITY, "true" if sleep else "false"),
        "include: [%s]" % TYPES,
        "entities:",
    ]
    for b in fc.static_boxes(variant):
        c, h = b["centre"], b["half"]
        lines.append("  - {name: %s, pose: {xyz: [%r, %r, %r], rpy: [%r, 0, 0]}, friction: %r, "
                     "shapes: [{box: [%r, %r, %r]}]}"
                     % (b["name"], c[0], c[1], c[2], b["roll"], b["friction"], 2 * h[0], 2 * h[1], 2 * h[2]))
    d = spec.DIRECTION
    lines += [
        "devices:",
        "  - {type: feeder, name: plate, params: {length: %r, width: %r, thickness: %r, friction: %r, walls: false,"
        " direction: [%r, %r, %r], amplitude: %r, frequency: 0, pattern: triangle, start_after: %r}}"
        % (spec.PLATE_LENGTH, spec.PLATE_WIDTH, spec.PLATE_THICKNESS, spec.FRICTION_RING_PLATE, d[0], d[1], d[2],
           spec.AMPLITUDE, spec.SETTLE_TIME),
        "  - {type: ring_probe, name: probe, params: {n: %d, seed: %d, variant: %s, out: %s}}"
        % (n, seed, variant, out),
    ]
    return "\n".join(lines) + "\n"


def run(n, variant, seed=1, sleep=False):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "result.json")
        path = os.path.join(tmp, "feeder.yaml")
        with open(path, "w") as f:
            f.write(scene(n, variant, seed, out, sleep))
        duration = spec.SETTLE_TIME + spec.VIBRATE_TIME + 2 * spec.FRAME_DT
        r = subprocess.run([EMULATOR, path, "--no-ros", "--mode", "free", "--duration", str(duration),
                            "--python-path", os.path.join(HERE, "devices"), "--out", os.path.join(tmp, "out")],
                           capture_output=True, text=True)
        if r.returncode != 0 or not os.path.exists(out):
            raise RuntimeError("emulator failed (%d): %s" % (r.returncode, (r.stderr or r.stdout)[-2000:]))
        with open(out) as f:
            row = json.load(f)
        # the other timing window: the world's step alone (collision and ODE) of the vibration's
        # frames, as the other engines time their steps (perf.csv's physics_ms)
        settle = int(round(spec.SETTLE_TIME / spec.FRAME_DT))
        frames = int(round(spec.VIBRATE_TIME / spec.FRAME_DT))
        with open(os.path.join(tmp, "out", "perf.csv")) as f:
            perf = [p for p in csv.DictReader(f) if settle < int(p["frame"]) <= settle + frames]
        physics_s = sum(float(p["physics_ms"]) for p in perf) / 1000
        row["_steps_wall_s"] = round(physics_s, 6)
        row["_steps_ms_per_step"] = round(1000 * physics_s / row["steps"], 6)
        row["_sleep"] = sleep
        return row


if __name__ == "__main__":
    fc.main(run, __doc__)
