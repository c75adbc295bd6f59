#!/usr/bin/python3
"""The paper's third experiment (section 6.2, robots): N emulated arms in one emulator, all
driven at 125 Hz from one motion-control process through pick-and-place cycles of straight
tool moves (approach, descend, lift, carry, descend, lift). The paper drove them from a remote
PC over a switched 100 Mb/s network, and that PC managed 10 robots before the motion became
jagged; `--remote netns` puts the controller on a second host on this machine (a network
namespace behind a veth link, `--link-rate 100mbit` to shape it like the paper's network).

For each N it measures, the least disturbed of `--runs` runs:
- control cycles of the motion-control loop that started late (more than one period after
  their time) or were skipped altogether, and the cycles' rate (125 Hz when every frame of
  the robots got its command);
- command-to-motion latency: wall time from sending a command to receiving the state of the
  frame that applied it (the emulator answers each command at the end of that frame), p50/p99/max;
- commands that waited a whole frame: applied later than the frame after the newest one their
  cycle had heard of (the states name their frame's sim time);
- arms stopped by their watchdog (no command for 50 ms: a controller starved of CPU);
- the emulator's frame time (p50, p99, max) and overruns, from its perf.csv;
- the motion controller's own time per cycle;
- the CPU of each side, as a share of one core (the paper's second measure).

  test/bench/bench_robots.py [--counts 1,10,25,50,100] [--seconds 10] [--runs 3]
                             [--remote none|netns|auto] [--link-rate 100mbit] [--out DIR]
                             [--clocks stream|timer|stream,timer] [--stream-offset F]
                             [--links compiled|python|compiled,python] [--compute ahead|inline|ahead,inline]

The cycles are paced as the node paces them on the wall clock, locked to the robots' state
stream (motion_control.stream_clock); `--clocks stream,timer` also runs them on a timer of
their own, as before, to compare. The controller's links to the robots are the compiled ones
(one socket for all, motion_control._link_core) unless `--links python` (the reference, one
socket per robot: a socket, two system calls and an exception per robot per cycle).

Writes robots.csv and robots.png; every run's stderr (both sides) in DIR/robots_logs/.
Measures; asserts nothing. The emulator runs without ROS (realtime, 125 Hz frames); the
controller is motion_control's JointDataController, as the motion_controller node runs it.
"""
import argparse
import csv
import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

from benchlib import ROOT, free_ports, percentile, write_csv
from netns import RemoteHost

sys.path.insert(0, os.path.join(ROOT, "catkin_ws", "src", "motion_control", "src"))
from motion_control.controller import Arm, Busy, JointDataController, Motion  # noqa: E402
from motion_control.kinematics import Chain  # noqa: E402
from motion_control.planning import linear_move  # noqa: E402
from motion_control.robot_links import make_links  # noqa: E402
from motion_control.stream_clock import run_on_stream  # noqa: E402

EMULATOR = os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator", "emulator")
URDF = os.path.join(ROOT, "models", "robots", "arm5_finger_gripper.urdf")
HOME = [0.0, -1.3, 1.6, -1.87, -1.57, 0.0]
PERIOD = 1 / 125.0
# One pick-and-place cycle as tool offsets from the start, in the base frame (m).
CYCLE = [(0, 0, -0.10), (0, 0, 0), (0, 0.20, 0), (0, 0.20, -0.10), (0, 0.20, 0), (0, 0, 0)]


def run_on_timer(controller, period, on_cycle, keep_going, now):
    """The cycles on a timer of their own (how the node ran before stream_clock), for comparison:
    states are read as they arrive between cycles."""
    fds = controller.fds()
    t0, k = now(), 0
    while keep_going():
        late = now() - (t0 + k * period)
        skipped = int(late / period) if late > period else 0
        k += skipped
        on_cycle(now(), skipped > 0, skipped)
        k += 1
        while True:
            wait = t0 + k * period - now()
            if wait <= 0:
                break
            for fd in select.select(fds, [], [], wait)[0]:
                controller.receive(fd)


def start_emulator(n, seconds, workdir, logs, address="127.0.0.1", run=0):
    """The emulator with n arms listening on `address`, once every arm is configured (its socket
    bound). The free ports were free when asked for, and another process may take one before the
    emulator binds it: then the emulator says so and exits, and it is started again on other
    ports."""
    for attempt in range(4):
        ports = free_ports(n, udp=True)
        cols = int(np.ceil(np.sqrt(n)))
        devices = "".join("  - {type: robot, name: robot_%d, pose: {xyz: [%.1f, %.1f, 0.5]}, "
                          "params: {urdf: %s, initial: %s, udp_port: %d, udp_address: '%s'}}\n"
                          % (k, 2.0 * (k % cols), 2.0 * (k // cols), URDF, HOME, ports[k], address)
                          for k in range(n))
        scene = os.path.join(workdir, "robots_%d.yaml" % n)
        with open(scene, "w") as f:
            f.write("scene: {frame_rate: 125, substeps: 1}\ndevices:\n" + devices)
        out = os.path.join(workdir, "out_%d_%d" % (n, run))
        # a run before this one (the other clock) left its events there: "configured" in them
        # would pass for this emulator's before it has bound its ports
        shutil.rmtree(out, ignore_errors=True)
        log_path = os.path.join(logs, "robots_%d.stderr" % n)
        with open(log_path, "a") as log:  # every run's and attempt's stderr is kept
            log.write("--- run %d, attempt %d, ports %d..%d\n" % (run + 1, attempt + 1, min(ports), max(ports)))
            emu = subprocess.Popen([EMULATOR, scene, "--no-ros", "--mode", "realtime", "--duration",
                                    str(seconds + 6), "--out", out], stdout=subprocess.DEVNULL, stderr=log)
        events = os.path.join(out, "events.jsonl")
        deadline = time.time() + 30 + 0.2 * n
        while time.time() < deadline and emu.poll() is None:
            try:
                with open(events) as f:
                    if sum('"event":"configured"' in line for line in f) >= n:
                        return emu, ports, out
            except OSError:
                pass
            time.sleep(0.1)
        if emu.poll() is None:
            emu.kill()
            emu.wait()
            sys.exit("the emulator did not configure %d arms in time: see %s" % (n, log_path))
        if "udp_port" not in open(log_path).read().split("--- run")[-1]:
            sys.exit("the emulator failed with %d arms (exit %d): see %s" % (n, emu.returncode, log_path))
    sys.exit("the emulator could not bind %d UDP ports in 4 tries: see %s" % (n, log_path))


WARM = 1.0  # s before measuring: the first states come back


def drive(host, ports, seconds, clock="stream", stream_offset=0.0, compiled=True, ahead=True):
    """The motion-control side: one JointDataController for all the arms at `host`:`ports`, at
    125 Hz for `seconds` after a second of warm-up, each cycle sending what the one before computed
    (ahead, as the node does) or computing then sending (inline). What it saw, and its CPU time."""
    n = len(ports)
    with open(URDF) as f:
        chain = Chain.from_urdf(f.read())
    arms = [Arm("robot_%d" % k, chain, (host, ports[k])) for k in range(n)]
    # timed: the wall time from every command to the state of the frame that applied it
    links = make_links([(host, p, 6) for p in ports], compiled, timed=True)
    ctl = JointDataController(arms, PERIOD, links=links)  # the kinematics compiled either way
    for a in arms:
        ctl.seed(a.name, np.array(HOME))
    # Every arm starts at HOME and does the same cycle, so it is planned once, before the loop
    # (planning is the action server's job, off the control loop's critical path).
    start_pose = chain.fk(np.array(HOME))[0]
    plan, q = [], np.array(HOME)
    for offset in CYCLE:
        target = start_pose.copy()
        target[:3, 3] += offset
        move, q_end = linear_move(chain, q, target, 0.25, 1.0, 1.0, 2.0)
        plan.append((move, target))
        q = q_end
    step = [0] * n
    motions = [None] * n

    def next_move(k):
        try:
            q = ctl.commanded(arms[k].name)
        except Busy:  # its watchdog tripped (a cycle came too late): it stays stopped, and is counted
            stopped.add(k)
            return
        move, target = plan[step[k] % len(plan)]
        step[k] += 1
        motions[k] = Motion(move, target)
        ctl.start(arms[k].name, motions[k], q)

    counts = {"late": 0, "missed": 0, "cycles": 0, "failed": 0}
    stopped = set()
    cycle_ms = []
    t0 = time.perf_counter()
    cpu0, wall0 = time.process_time(), t0  # until the warm-up is over (a run shorter than it keeps these)
    warm = {"done": False}

    def on_cycle(now, late, skipped):
        # as the node runs it: locked to the robots' state stream (motion_control.stream_clock)
        measuring = now - t0 > WARM
        if measuring and not warm["done"]:
            nonlocal cpu0, wall0
            cpu0, wall0, warm["done"] = time.process_time(), time.perf_counter(), True
            links.take_timings()
        if measuring:
            counts["late"] += late
            counts["missed"] += skipped - 1 if skipped > 1 else 0
        c0 = time.perf_counter()
        ctl.cycle(now - t0, PERIOD if ahead else None)
        if measuring:
            cycle_ms.append((time.perf_counter() - c0) * 1000)
            counts["cycles"] += 1
        for i in range(n):
            m = motions[i]
            if i not in stopped and (m is None or m.done.is_set()):
                if m is not None and not m.success:
                    counts["failed"] += 1
                next_move(i)

    keep_going = lambda: time.perf_counter() - t0 <= seconds + WARM  # noqa: E731
    if clock == "stream":
        run_on_stream(ctl, PERIOD, on_cycle, keep_going, now=time.perf_counter, offset=stream_offset, sends_first=ahead)
    else:
        run_on_timer(ctl, PERIOD, on_cycle, keep_going, now=time.perf_counter)
    late, missed, cycles, failed = counts["late"], counts["missed"], counts["cycles"], counts["failed"]
    measured = time.perf_counter() - wall0
    cpu_share = (time.process_time() - cpu0) / measured
    timings = links.take_timings()
    ctl.close()
    lat = [seconds * 1000 for _, seconds, _ in timings]
    # 0: the frame right after the one the cycle had heard of applied it (NaN: it had heard of none)
    waited = [max(0, int(round(advance / PERIOD)) - 1) for _, _, advance in timings if advance == advance]
    return {
        "clock": clock if clock != "stream" else "stream+%g" % stream_offset,
        "links": "compiled" if compiled else "python",
        "compute": "ahead" if ahead else "inline",
        # cycles per second of the measured time: 125 when every robot frame got its command (a
        # cycle waiting for answers that come a frame late runs slower without being late)
        "cycles": cycles, "cycle_rate_hz": round(cycles / measured, 2),
        "late_cycles": late, "missed_cycles": missed, "failed_moves": failed,
        "moves_done": sum(step) - n, "arms_stopped": len(stopped),
        "latency_p50_ms": round(percentile(lat, 0.5), 3), "latency_p99_ms": round(percentile(lat, 0.99), 3),
        "latency_max_ms": round(max(lat), 3) if lat else 0.0, "latency_samples": len(lat),
        # commands the arm applied a frame (or more) later than the frame after the one their
        # cycle had heard of: a command that waited a whole frame
        "commands_waited_frame": sum(1 for w in waited if w > 0), "commands_measured": len(waited),
        "controller_cycle_p50_ms": round(percentile(cycle_ms, 0.5), 3),
        "controller_cycle_p99_ms": round(percentile(cycle_ms, 0.99), 3),
        "controller_cpu_share": round(cpu_share, 4),
    }


def run(n, seconds, workdir, logs, remote=None, k=0, clock="stream", offset=0.0, compiled=True, ahead=True):
    """One run with n arms: the controller in this process, or on `remote` (a RemoteHost)."""
    emu, ports, out = start_emulator(n, seconds, workdir, logs, remote.local_address if remote else "127.0.0.1", k)
    if remote:
        p = subprocess.run(remote.command(["/usr/bin/python3", os.path.abspath(__file__), "--drive",
                                           remote.local_address, "--ports", ",".join(map(str, ports)),
                                           "--seconds", str(seconds), "--clocks", clock,
                                           "--stream-offset", str(offset),
                                           "--links", "compiled" if compiled else "python",
                                           "--compute", "ahead" if ahead else "inline"]), capture_output=True,
                           text=True)
        with open(os.path.join(logs, "robots_%d.controller.stderr" % n), "a") as log:
            log.write("--- run %d\n%s" % (k + 1, p.stderr))
        if p.returncode != 0:
            emu.kill()
            emu.wait()
            sys.exit("the remote controller failed with %d arms (exit %d): see %s" % (n, p.returncode, log.name))
        seen = json.loads(p.stdout.strip().splitlines()[-1])
    else:
        seen = drive("127.0.0.1", ports, seconds, clock, offset, compiled, ahead)
    emu.terminate()
    emu.wait(20)
    perf = list(csv.DictReader(open(os.path.join(out, "perf.csv"))))
    # the frames of the controller's measured seconds: the last ones before it ended, since the
    # emulator was stopped right after (counted from the emulator's start, they would take in the
    # idle frames before the controller came up, more of them on a remote host)
    timed = perf[-int(125 * seconds):]
    frames = [float(r["frame_wall_ms"]) for r in timed]
    # the process's CPU between the ends of frames: all of it, the sleeps' wakeups included
    emu_cpu = sum(float(r["frame_cpu_ms"]) for r in timed) / max(1e-9, 1000 * len(timed) / 125.0)
    return dict({"robots": n}, **seen, **{
        "frame_p50_ms": round(percentile(frames, 0.5), 4), "frame_p99_ms": round(percentile(frames, 0.99), 4),
        "frame_max_ms": round(max(frames), 4) if frames else 0.0,
        "overruns": int(perf[-1]["overruns"]) if perf else 0,
        "emulator_cpu_share": round(emu_cpu, 4),
    })


def best_run(n, seconds, workdir, logs, runs, remote=None, clock="stream", offset=0.0, compiled=True, ahead=True):
    """The least disturbed of `runs` runs: fewest arms stopped by their watchdog, then fewest
    late and missed cycles, then the lowest p99."""
    rows = [run(n, seconds, workdir, logs, remote, k, clock, offset, compiled, ahead) for k in range(runs)]
    return dict(min(rows, key=lambda r: (r["arms_stopped"], r["late_cycles"] + r["missed_cycles"],
                                         r["latency_p99_ms"])), runs=runs)


def plot(path, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 4, figsize=(18, 4))

    def variant(r):
        return "%s, %s links, computed %s" % (r.get("clock", "stream"), r.get("links", "compiled"),
                                              r.get("compute", "inline"))
    variants = sorted({variant(r) for r in rows})
    for v in variants:
        rs = [r for r in rows if variant(r) == v]
        n = [r["robots"] for r in rs]
        tag = "" if len(variants) == 1 else " (%s)" % v
        ax[0].plot(n, [r["latency_p50_ms"] for r in rs], "o-", label="p50" + tag)
        ax[0].plot(n, [r["latency_p99_ms"] for r in rs], "s--", label="p99" + tag)
        ax[1].plot(n, [r["late_cycles"] for r in rs], "o-", label="late cycles" + tag)
        ax[1].plot(n, [r["missed_cycles"] for r in rs], "s--", label="skipped cycles" + tag)
        ax[1].plot(n, [r["commands_waited_frame"] for r in rs], "^:", label="commands that waited a frame" + tag)
        ax[2].plot(n, [r["frame_p99_ms"] for r in rs], "o-", label="emulator frame p99" + tag)
        ax[2].plot(n, [r["frame_max_ms"] for r in rs], "^:", label="emulator frame max" + tag)
        ax[2].plot(n, [r["controller_cycle_p99_ms"] for r in rs], "s--", label="motion-control cycle p99" + tag)
        # the paper's measure: CPU amortized over the problem size
        ax[3].plot(n, [100 * r["controller_cpu_share"] / r["robots"] for r in rs], "o-", label="motion control" + tag)
        ax[3].plot(n, [100 * r["emulator_cpu_share"] / r["robots"] for r in rs], "s--", label="emulator" + tag)
    ax[0].axhline(PERIOD * 1000, color="grey", ls=":", lw=0.8, label="one frame (8 ms)")
    ax[0].set_ylabel("command-to-motion latency (ms)")
    ax[1].set_ylabel("of %d s at 125 Hz" % int(rows[0]["cycles"] / 125 + 0.5))
    ax[1].set_yscale("symlog")
    ax[2].set_ylabel("ms")
    ax[3].set_ylabel("CPU per robot (% of a core)")
    ax[3].set_yscale("log")
    for a in ax:
        a.set_xlabel("robots")
        a.grid(True, alpha=0.3)
        a.legend()
    fig.suptitle("N robots at 125 Hz from one motion-control process (%s)" % rows[0]["link"])
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--counts", default="1,10,25,50,100")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--runs", type=int, default=3, help="runs per count; the least disturbed is reported")
    ap.add_argument("--remote", choices=("none", "netns", "auto"), default="none",
                    help="where the motion controller runs: this process; another network namespace, over a "
                         "veth link, as the paper's remote PC (needs root); auto: netns if it can be made here")
    ap.add_argument("--link-rate", default=None, help="shape the remote link, e.g. 100mbit (the paper's network)")
    ap.add_argument("--clocks", default="stream",
                    help="what paces the control cycles: stream (locked to the robots' states, as the node "
                         "runs them), timer (a timer of their own, as before), or both: stream,timer")
    ap.add_argument("--stream-offset", type=float, default=0.0,
                    help="with the stream clock: of a period after the robots' answers, when commands go out")
    ap.add_argument("--links", default="compiled",
                    help="the controller's links to the robots: compiled (one socket for all), python (the "
                         "reference, one socket per robot), or both: compiled,python")
    ap.add_argument("--compute", default="ahead",
                    help="ahead: each cycle sends at once what the one before computed (as the node runs on the "
                         "wall clock); inline: it computes, then sends; or both: ahead,inline")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_out"))
    ap.add_argument("--drive", metavar="HOST", help=argparse.SUPPRESS)  # the remote side, started by the bench
    ap.add_argument("--ports", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.drive:
        seen = drive(a.drive, [int(p) for p in a.ports.split(",")], a.seconds, a.clocks, a.stream_offset,
                     a.links == "compiled", a.compute == "ahead")
        print(json.dumps(seen), flush=True)
        return
    logs = os.path.join(a.out, "robots_logs")  # the emulator's stderr of every run
    os.makedirs(logs, exist_ok=True)
    remote = None
    link = "loopback, one process"
    if a.remote != "none":
        ok, why = RemoteHost.available()
        if not ok and a.remote == "netns":
            sys.exit("--remote netns: " + why)
        if ok:
            remote = RemoteHost(a.link_rate).__enter__()
            link = remote.describe()
        else:
            link = "loopback, one process (no network namespace here: %s)" % why
    print("the motion controller:", link, flush=True)
    rows = []
    # a SIGTERM ends the run through the finally below: the namespace and its link go with it
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("bench_robots: terminated"))
    try:
        with tempfile.TemporaryDirectory() as work:
            for n in [int(x) for x in a.counts.split(",")]:
                for clock in a.clocks.split(","):
                    for links in a.links.split(","):
                        if links not in ("compiled", "python"):
                            sys.exit("--links: compiled or python, got %r" % links)
                        for compute in a.compute.split(","):
                            if compute not in ("ahead", "inline"):
                                sys.exit("--compute: ahead or inline, got %r" % compute)
                            r = dict(best_run(n, a.seconds, work, logs, a.runs, remote, clock, a.stream_offset,
                                              links == "compiled", compute == "ahead"), link=link)
                            print(r, flush=True)
                            rows.append(r)
    finally:
        if remote:
            remote.__exit__(None, None, None)
    write_csv(os.path.join(a.out, "robots.csv"), rows)
    plot(os.path.join(a.out, "robots.png"), rows)
    print("wrote", os.path.join(a.out, "robots.csv"), "and robots.png")


if __name__ == "__main__":
    main()
