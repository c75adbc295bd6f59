#!/usr/bin/python3
"""Pictures of one emulator run, for the demonstrator's output folder.

Reads DIR/pictures/*.ppm (written by plant_camera devices), DIR/events.jsonl and DIR/perf.csv;
writes
  DIR/pictures/*.png         every picture as PNG (the PPMs stay unless --delete-ppm)
  DIR/<camera>_last.png      the last picture of each camera
  DIR/<camera>.gif           each camera's pictures in order, ~4 per second, at most 640 px wide
  DIR/frame_time.png         wall time per frame over sim time, with p50 and p99
  DIR/utilization.png        a row per device, a bar while it is busy (see BUSY below)
  DIR/throughput.png         cumulative count of --count events per device

usage: scripts/make_pictures.py DIR [--count EVENT ...] [--delete-ppm] [--gif-fps N]
Needs Debian's python3 (PIL, matplotlib): run it as /usr/bin/python3 or directly.
"""
import argparse
import collections
import csv
import glob
import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
from PIL import Image  # noqa: E402


def when(name, **fields):
    """An event test: the event's name, and fields equal to the given values. A field given as
    a function is a test of its value (e.g. region=bool: any non-empty region)."""
    def test(event):
        if event.get("event") != name:
            return False
        for key, want in fields.items():
            have = event.get(key)
            if callable(want):
                if not want(have):
                    return False
            elif have != want:
                return False
        return True
    return test


# When a device is busy: (what the bar is called, the event that starts it, the event that ends
# it). Any device whose events match a row gets bars: the table names events, not device types,
# so a new device that reuses these event names is drawn with no edit here. To add a device,
# add a row. A start while already busy ends the previous bar and starts a new one; a bar still
# open at the end of the log runs to the end of the run.
BUSY = [
    ("machining", when("order_accepted"), when("dropped")),           # cnc_machine
    ("turning", when("rotate_start"), when("rotate_done")),           # turntable
    ("holding", when("grasp"), when("release")),                      # robot gripper
    ("inserting", when("inserting"), when("inserted")),               # feeder barrier
    ("retracting", when("retracting"), when("retracted")),            # feeder barrier
    ("stopped", when("protective_stop"), when("reset")),              # robot
    ("docked", when("docked", region=bool), when("docked", region=lambda r: not r)),  # agv
    ("bumper", when("bumper", value=True), when("bumper", value=False)),              # agv
]

DEFAULT_COUNTED = ["consumed", "produced"]


def read_events(path):
    if not os.path.exists(path):
        return []
    events = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line:
                try:
                    events.append(json.loads(line))
                except ValueError:
                    pass  # a line cut short when the run was killed
    return events


def read_perf(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


# --- camera pictures -------------------------------------------------------------------------

PICTURE_NAME = re.compile(r"^(?P<camera>.+)_(?P<frame>\d+)\.ppm$")


def pictures_by_camera(folder):
    """{camera: [ppm paths in frame order]}, from the names <camera>_<frame>.ppm."""
    cameras = collections.defaultdict(list)
    for path in glob.glob(os.path.join(folder, "*.ppm")):
        m = PICTURE_NAME.match(os.path.basename(path))
        if m:
            cameras[m.group("camera")].append((int(m.group("frame")), path))
    return {cam: [p for _, p in sorted(frames)] for cam, frames in sorted(cameras.items())}


def convert_pictures(out, delete_ppm, gif_fps):
    made = []
    for camera, paths in pictures_by_camera(os.path.join(out, "pictures")).items():
        frames = []
        for path in paths:
            img = Image.open(path).convert("RGB")
            img.save(os.path.splitext(path)[0] + ".png")
            frames.append(img)
        frames[-1].save(os.path.join(out, camera + "_last.png"))
        made.append(camera + "_last.png")
        gif = [downscaled(f, 640) for f in frames]
        # An adaptive palette per frame: PIL's default web palette bands the sky badly.
        gif = [f.quantize(colors=255, method=Image.MEDIANCUT) for f in gif]
        # PIL merges identical neighbours (a plant at rest) into one frame of their summed
        # duration: the GIF is smaller and plays as long.
        gif[0].save(os.path.join(out, camera + ".gif"), save_all=True, append_images=gif[1:],
                    duration=int(round(1000.0 / gif_fps)), loop=0)
        made.append(camera + ".gif")
        if delete_ppm:
            for path in paths:
                os.remove(path)
    return made


def downscaled(img, max_width):
    if img.width <= max_width:
        return img
    return img.resize((max_width, int(round(img.height * max_width / img.width))), Image.LANCZOS)


# --- plots -----------------------------------------------------------------------------------

def percentile(values, q):
    """Nearest-rank percentile of a list (0 for none)."""
    if not values:
        return 0.0
    s = sorted(values)
    return s[min(len(s) - 1, max(0, int(round(q / 100.0 * (len(s) - 1)))))]


def plot_frame_time(out, rows):
    t = [float(r["sim_time"]) for r in rows]
    ms = [float(r["frame_wall_ms"]) for r in rows]
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(t, ms, lw=0.6, color="tab:blue", label="frame")
    for q, style in ((50, "--"), (99, ":")):
        v = percentile(ms, q)
        ax.axhline(v, color="tab:red", ls=style, lw=1, label="p%d %.3f ms" % (q, v))
    ax.set_yscale("log")  # picture frames are 100x the others: a linear axis hides the rest
    ax.set_xlabel("sim time (s)")
    ax.set_ylabel("frame wall time (ms)")
    ax.set_title("frame time")
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "frame_time.png"), dpi=100)
    plt.close(fig)


def busy_intervals(events, end_time):
    """{device: [(label, start, end, still_open)]} from the BUSY table."""
    open_bars = {}  # (device, label) -> start time
    bars = collections.defaultdict(list)
    for e in events:
        device, t = e.get("device"), float(e.get("t", 0))
        for label, starts, ends in BUSY:
            key = (device, label)
            if ends(e) and key in open_bars:
                bars[device].append((label, open_bars.pop(key), t, False))
            elif starts(e):
                if key in open_bars:  # started again before it ended: a bar each
                    bars[device].append((label, open_bars.pop(key), t, False))
                open_bars[key] = t
    for (device, label), start in open_bars.items():
        bars[device].append((label, start, end_time, True))
    return bars


def covered(bars):
    """Total time inside at least one of the bars."""
    total, reach = 0.0, None
    for _, start, end, _ in sorted(bars, key=lambda b: b[1]):
        if reach is None or start > reach:
            total += end - start
            reach = end
        elif end > reach:
            total += end - reach
            reach = end
    return total


def plot_utilization(out, events, end_time):
    bars = busy_intervals(events, end_time)
    devices = sorted(bars)
    labels = sorted({b[0] for d in devices for b in bars[d]})
    colours = {l: plt.cm.tab10(i % 10) for i, l in enumerate(labels)}
    fig, ax = plt.subplots(figsize=(10, 1.2 + 0.45 * max(1, len(devices))))
    for row, device in enumerate(devices):
        # A lane of the row per kind of busy, so that overlapping kinds (an AGV docked and
        # bumping) do not hide each other.
        lanes = sorted({b[0] for b in bars[device]})
        lane_h = 0.7 / len(lanes)
        for label, start, end, still_open in bars[device]:
            y = row - 0.35 + lane_h * (lanes.index(label) + 0.5)
            ax.barh(y, max(end - start, end_time * 2e-3), left=start, height=lane_h * 0.9, color=colours[label],
                    hatch="//" if still_open else None, edgecolor="black", linewidth=0.3)
        # Busy share: the time covered by any of its bars, overlaps counted once.
        share = 100.0 * covered(bars[device]) / end_time if end_time > 0 else 0
        ax.text(end_time * 1.01, row, "%.0f%%" % share, va="center", fontsize=8)
    ax.set_yticks(range(len(devices)))
    ax.set_yticklabels(devices)
    ax.invert_yaxis()  # first device on top, as read
    ax.set_xlim(0, end_time * 1.08 if end_time > 0 else 1)
    ax.set_xlabel("sim time (s)")
    ax.set_title("busy devices" if devices else "busy devices (no busy intervals in this run)")
    if labels:
        ax.legend(handles=[plt.Rectangle((0, 0), 1, 1, color=colours[label]) for label in labels], labels=labels,
                  loc="upper center", bbox_to_anchor=(0.5, -0.25 if devices else -0.1), ncol=min(6, len(labels)),
                  fontsize=8, frameon=False)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "utilization.png"), dpi=100)
    plt.close(fig)


def plot_throughput(out, events, counted, end_time):
    series = collections.defaultdict(list)  # (device, event) -> times
    for e in events:
        if e.get("event") in counted:
            series[(e.get("device"), e.get("event"))].append(float(e.get("t", 0)))
    fig, ax = plt.subplots(figsize=(9, 4))
    for (device, what), times in sorted(series.items()):
        # a step up at each event, held to the end of the run
        xs = [0.0] + times + [end_time]
        ys = [0] + list(range(1, len(times) + 1)) + [len(times)]
        ax.step(xs, ys, where="post", label="%s %s (%d)" % (device, what, len(times)))
    ax.set_xlim(0, end_time if end_time > 0 else 1)
    ax.set_xlabel("sim time (s)")
    ax.set_ylabel("count")
    ax.set_title("throughput: " + ", ".join(counted) + ("" if series else " (none in this run)"))
    if series:
        ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "throughput.png"), dpi=100)
    plt.close(fig)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", help="an emulator --out folder")
    ap.add_argument("--count", action="append", help="event to count in throughput.png (repeatable; default: %s)"
                    % ", ".join(DEFAULT_COUNTED))
    ap.add_argument("--delete-ppm", action="store_true", help="remove each PPM once it is a PNG")
    ap.add_argument("--gif-fps", type=float, default=4.0, help="pictures per second in the GIFs")
    a = ap.parse_args(argv)
    out = a.dir
    if not os.path.isdir(out):
        sys.exit("make_pictures: %s: no such folder" % out)
    events = read_events(os.path.join(out, "events.jsonl"))
    rows = read_perf(os.path.join(out, "perf.csv"))
    end_time = max([float(r["sim_time"]) for r in rows[-1:]] + [float(e.get("t", 0)) for e in events[-1:]] + [0.0])
    made = convert_pictures(out, a.delete_ppm, a.gif_fps)
    if rows:
        plot_frame_time(out, rows)
        made.append("frame_time.png")
    plot_utilization(out, events, end_time)
    plot_throughput(out, events, a.count or DEFAULT_COUNTED, end_time)
    made += ["utilization.png", "throughput.png"]
    print("make_pictures: wrote " + " ".join(made) + " in " + out)


if __name__ == "__main__":
    main(sys.argv[1:])
