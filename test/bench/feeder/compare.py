#!/usr/bin/env python3
"""The feeder of the paper's section 6.4 in the emulator, plain ODE, Bullet and MuJoCo, one command:

    bench_out/venv/bin/python test/bench/feeder/compare.py [--counts 10,25,...]
        [--variants free,barrier] [--engines emulator,ode,bullet,mujoco] [--out bench_out/feeder]

(emulator and ode need no venv: `--engines emulator,ode` runs with /usr/bin/python3.) Plain ODE
is the emulator's scene written straight against the same ODE (ode_feeder.cpp): the table's
"emulator/ode cost" columns are what the emulator's core costs on top of its physics library.

Every (engine, variant, N) runs in its own subprocess (no memory or threads carried between
runs); each engine module's run(n, variant, seed) builds spec.py's scene, settles it, vibrates
it for VIBRATE_TIME and times the vibration. Writes feeder_compare.csv (spec.RESULT_FIELDS and
steps_ms_per_step, the physics steps alone in every engine),
feeder_compare.png (ms per physics step and real-time factor against N, free and barrier) and
prints a table with the reference engine's (the emulator's, when it ran) speed ratio against
every other engine and the forward-speed ratio. It measures; it never passes or fails.
"""
import argparse
import csv
import importlib.util
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import spec  # noqa: E402

ENGINES = ("emulator", "ode", "bullet", "mujoco")
MODULES = {"emulator": "emulator_feeder", "ode": "ode_feeder", "bullet": "bullet_feeder", "mujoco": "mujoco_feeder"}
STYLE = {"emulator": "o-", "ode": "d-.", "bullet": "s--", "mujoco": "^:"}
# Two timing windows. ms_per_step: as each engine's module times it (the emulator and plain
# ODE: the vibration's frames whole, the plate's motion and the reads of ring poses included;
# Bullet and MuJoCo: their steps only). steps_ms_per_step: the physics steps alone, in every
# engine (the emulator's from perf.csv's physics_ms: its world's step, collision and ODE).
CSV_FIELDS = spec.RESULT_FIELDS + ("steps_ms_per_step",)


def steps_ms(row):
    return row.get("_steps_ms_per_step", row["ms_per_step"])


def available(engine):
    """None if the engine can run here, else why not."""
    mod = MODULES.get(engine)
    if mod is None:
        return "unknown engine (known: %s)" % ", ".join(ENGINES)
    if not os.path.exists(os.path.join(HERE, mod + ".py")):
        return "%s.py does not exist yet" % mod
    if engine == "ode":
        import ode_feeder
        if not os.path.exists(ode_feeder.BINARY):
            return "%s is not built (scripts/build)" % ode_feeder.BINARY
    dep = {"bullet": "pybullet", "mujoco": "mujoco"}.get(engine)
    if dep and importlib.util.find_spec(dep) is None:
        return ("python package %s is not installed for %s (run test/bench/feeder/setup_venv.sh "
                "and use bench_out/venv/bin/python)" % (dep, sys.executable))
    return None


def run_one(engine, n, variant, seed, timeout, sleep=False):
    """One run in a fresh interpreter; returns (row or None, seconds, error text)."""
    cmd = [sys.executable, os.path.abspath(__file__), "--_one", engine, str(n), variant, str(seed), str(int(sleep))]
    t0 = time.monotonic()
    try:
        pr = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=HERE)
    except subprocess.TimeoutExpired:
        return None, time.monotonic() - t0, "timed out after %d s" % timeout
    secs = time.monotonic() - t0
    for line in reversed(pr.stdout.splitlines()):
        if line.startswith("{"):
            try:
                return json.loads(line), secs, ""
            except ValueError:
                break
    tail = (pr.stderr or pr.stdout).strip().splitlines()[-5:]
    return None, secs, "exit %d: %s" % (pr.returncode, " | ".join(tail))


def child(engine, n, variant, seed, sleep):
    """Runs in the subprocess: imports the engine's module, prints its dict as one JSON line."""
    mod = importlib.import_module(MODULES[engine])
    row = mod.run(int(n), variant, seed=int(seed), sleep=bool(int(sleep)))
    print(json.dumps(row), flush=True)


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float):
        return "%.*g" % (digits, x)
    return str(x)


def table(rows, engines, variants, counts):
    """Text table: per variant and N, every engine's ms/step, RTF and forward speed, and the
    reference engine's speed ratio (other's ms/step over its own) and forward-speed ratio
    (its own over the other's)."""
    by = {(r["engine"], r["variant"], int(r["n"])): r for r in rows}
    ref = "emulator" if "emulator" in engines and any(r["engine"] == "emulator" for r in rows) \
        else engines[0]
    others = [e for e in engines if e != ref]
    head = ["variant", "N"]
    for e in engines:
        head += ["%s ms/step" % e, "%s RTF" % e, "%s fwd m/s" % e]
    for e in others:
        head += ["%s/%s speed" % (ref, e), "%s/%s fwd" % (ref, e)]
    plain = "ode" in others and ref == "emulator"
    if plain:  # what the emulator's core costs on top of the ODE it runs on, in both windows
        head += ["emulator/ode cost, frames", "emulator/ode cost, steps"]
    lines = [head]
    for v in variants:
        for n in counts:
            line = [v, str(n)]
            for e in engines:
                r = by.get((e, v, n))
                line += [fmt(r["ms_per_step"]), fmt(r["real_time_factor"]),
                         fmt(r["forward_speed"])] if r else ["-", "-", "-"]
            a = by.get((ref, v, n))
            for e in others:
                b = by.get((e, v, n))
                if a and b:
                    line += ["%.2fx" % (b["ms_per_step"] / a["ms_per_step"]),
                             fmt(a["forward_speed"] / b["forward_speed"])
                             if b["forward_speed"] else "-"]
                else:
                    line += ["-", "-"]
            if plain:
                b = by.get(("ode", v, n))
                line += ["%.3fx" % (a["ms_per_step"] / b["ms_per_step"]),
                         "%.3fx" % (steps_ms(a) / steps_ms(b))] if a and b else ["-", "-"]
            lines.append(line)
    w = [max(len(row[i]) for row in lines) for i in range(len(head))]
    out = ["  ".join(c.rjust(w[i]) for i, c in enumerate(row)) for row in lines]
    out.insert(1, "  ".join("-" * x for x in w))
    return "reference engine: %s\n" % ref + "\n".join(out)


def plot(path, rows, engines, variants):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, len(variants), figsize=(6 * len(variants), 8), squeeze=False)
    for j, v in enumerate(variants):
        for e in engines:
            pts = sorted((int(r["n"]), r["ms_per_step"], r["real_time_factor"])
                         for r in rows if r["engine"] == e and r["variant"] == v)
            if not pts:
                continue
            ns = [p[0] for p in pts]
            ax[0][j].loglog(ns, [p[1] for p in pts], STYLE.get(e, ".-"), label=e)
            ax[1][j].loglog(ns, [p[2] for p in pts], STYLE.get(e, ".-"), label=e)
        ax[0][j].set_title("%s: ms per physics step (dt = %g s)" % (v, spec.PHYSICS_DT))
        ax[0][j].set_ylabel("ms per step")
        ax[1][j].set_title("%s: real-time factor" % v)
        ax[1][j].set_ylabel("sim time / wall time")
        ax[1][j].axhline(1.0, color="grey", lw=0.8, ls=":")
        for a in (ax[0][j], ax[1][j]):
            a.set_xlabel("O-rings N")
            a.grid(True, which="both", alpha=0.3)
            a.legend()
    fig.suptitle("Vibrating feeder (paper 6.4): %g s vibration after %g s settling, one core"
                 % (spec.VIBRATE_TIME, spec.SETTLE_TIME))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--_one":
        child(*sys.argv[2:7])
        return
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--counts", default=",".join(str(c) for c in spec.COUNTS))
    ap.add_argument("--variants", default="free,barrier")
    ap.add_argument("--engines", default=",".join(ENGINES))
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.dirname(
        os.path.dirname(HERE))), "bench_out", "feeder"))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sleep", action="store_true",
                    help="let resting rings sleep in every engine that can (the emulator, ODE, Bullet; MuJoCo "
                         "cannot); by default none sleeps, the same policy for all")
    ap.add_argument("--runs", type=int, default=3, help="runs per engine and point, the engines taking turns; "
                    "the fastest is reported")
    ap.add_argument("--timeout", type=int, default=900,
                    help="seconds one run may take before it is killed")
    ap.add_argument("--cap", type=float, default=180.0,
                    help="after a run of an engine and variant takes longer than this many "
                         "seconds, larger N are skipped for it")
    a = ap.parse_args()
    counts = sorted(int(c) for c in a.counts.split(",") if c)
    variants = [v for v in a.variants.split(",") if v]
    engines = []
    for e in (x for x in a.engines.split(",") if x):
        why = available(e)
        if why:
            print("skipping engine %s: %s" % (e, why), flush=True)
        else:
            engines.append(e)
    if not engines:
        sys.exit("no engine can run")
    os.makedirs(a.out, exist_ok=True)
    rows, notes = [], []
    t_all = time.monotonic()
    # per (variant, N) the engines take turns, `--runs` times (a machine busier for a while slows
    # every engine alike, not the one that ran then); each point is an engine's fastest run
    capped = set()
    for v in variants:
        for n in counts:
            best = {}
            for k in range(a.runs):
                for e in engines:
                    if (e, v) in capped:
                        continue
                    row, secs, err = run_one(e, n, v, a.seed, a.timeout, a.sleep)
                    if row is None:
                        print("%-8s %-7s N=%-4d FAILED after %.0f s: %s" % (e, v, n, secs, err), flush=True)
                        notes.append("%s %s N=%d failed: %s" % (e, v, n, err))
                        capped.add((e, v))
                        continue
                    print("%-8s %-7s N=%-4d %9.3f ms/step (steps alone %.3f)  RTF %7.3f  fwd %.4f m/s  "
                          "penetrated %.2f  on plate %d/%d  (run %d, %.0f s)"
                          % (e, v, n, row["ms_per_step"], steps_ms(row), row["real_time_factor"],
                             row["forward_speed"], row["penetrated_fraction"], row["on_plate_end"], n, k + 1, secs),
                          flush=True)
                    if e not in best or row["ms_per_step"] < best[e]["ms_per_step"]:
                        best[e] = dict(row, runs=k + 1)
                    if secs > a.cap and n != counts[-1]:
                        capped.add((e, v))
                        notes.append("%s %s: N=%d took %.0f s (> cap %.0f s); larger N skipped"
                                     % (e, v, n, secs, a.cap))
            for e in engines:
                if e in best:
                    rows.append(best[e])
    total = time.monotonic() - t_all
    if not rows:
        sys.exit("no run succeeded")
    csv_path = os.path.join(a.out, "feeder_compare.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(CSV_FIELDS), extrasaction="ignore")
        w.writeheader()
        w.writerows([dict(r, steps_ms_per_step=steps_ms(r)) for r in rows])
    png_path = os.path.join(a.out, "feeder_compare.png")
    plot(png_path, rows, engines, variants)
    txt = table(rows, engines, variants, counts)
    txt += "\n\ntotal %.0f s for %d runs" % (total, len(rows))
    if notes:
        txt += "\n" + "\n".join("note: " + x for x in notes)
    with open(os.path.join(a.out, "feeder_compare.txt"), "w") as f:
        f.write(txt + "\n")
    print("\n" + txt)
    print("\nwrote %s, %s" % (csv_path, png_path))


if __name__ == "__main__":
    main()
