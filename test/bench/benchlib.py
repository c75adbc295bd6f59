"""What the benchmark scripts share: CSV writing, percentiles, free loopback ports, and the
amortized-cost plot the paper draws for its experiments."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEVEL_BIN = os.path.join(ROOT, "catkin_ws", "devel", "lib")

sys.path.insert(0, os.path.join(ROOT, "test"))
from procs import free_port, free_ports, stop_group  # noqa: E402,F401 (shared with the tests)


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def best_of(runs, ways, run):
    """Each way run `runs` times, the ways taking turns (a, b, c, a, b, c, ...: a machine busier
    for a minute then slows every way alike, not the one that ran in that minute). `run(way, k)`
    returns a tuple whose first value is the run's frame times; per way the run with the least
    mean of them, as (mean, *its values)."""
    best = {}
    for k in range(runs):
        for way in ways:
            values = run(way, k)
            mean = sum(values[0]) / len(values[0])
            if way not in best or mean < best[way][0]:
                best[way] = (mean, *values)
    return best


def percentile(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(q * (len(v) - 1)))] if v else 0.0


def plot_amortized(path, series, xlabel, total_label, per_label, title, hline=None):
    """Two panels: total cost (log-log) and cost per object (log x) against the object count.
    `series`: [(label, xs, totals, per_object)]."""
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for (label, xs, totals, per), style in zip(series, ("o-", "s--", "^:", "d-.")):
        ax[0].loglog(xs, totals, style, label=label)
        ax[1].semilogx(xs, per, style, label=label)
    ax[0].set_ylabel(total_label)
    ax[1].set_ylabel(per_label)
    if hline is not None:
        ax[hline[0]].axhline(hline[1], color="grey", lw=0.8, ls=":")
    for x in ax:
        x.set_xlabel(xlabel)
        x.grid(True, which="both", alpha=0.3)
        x.legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
