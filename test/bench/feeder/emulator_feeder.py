"""The feeder comparison's emulator engine: the scene of spec.py as an emulator scene (the
`feeder` device for the vibrating plate, the fixed boxes of feeder_common as static entities,
the O-ring of models/workpieces/types.yaml), run by the emulator binary in free mode without
ROS; the ring_probe device (devices/) places the rings and measures the vibration phase.

    python emulator_feeder.py --n 100 --variant barrier
"""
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


def scene(n, variant, seed, out):
    substeps = int(round(spec.FRAME_DT / spec.PHYSICS_DT))
    lines = [
        "scene: {name: feeder_compare, frame_rate: %g, substeps: %d, max_contacts: 4, solver_iterations: 20, "
        "gravity: [0, 0, %g]}"
        % (1 / spec.FRAME_DT, substeps, spec.GRAVITY),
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


def run(n, variant, seed=1):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "result.json")
        path = os.path.join(tmp, "feeder.yaml")
        with open(path, "w") as f:
            f.write(scene(n, variant, seed, out))
        duration = spec.SETTLE_TIME + spec.VIBRATE_TIME + 2 * spec.FRAME_DT
        r = subprocess.run([EMULATOR, path, "--no-ros", "--mode", "free", "--duration", str(duration),
                            "--python-path", os.path.join(HERE, "devices"), "--out", os.path.join(tmp, "out")],
                           capture_output=True, text=True)
        if r.returncode != 0 or not os.path.exists(out):
            raise RuntimeError("emulator failed (%d): %s" % (r.returncode, (r.stderr or r.stdout)[-2000:]))
        with open(out) as f:
            return json.load(f)


if __name__ == "__main__":
    fc.main(run, __doc__)
