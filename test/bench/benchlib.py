"""What the benchmark scripts share: CSV writing, percentiles, free loopback ports, and the
amortized-cost plot the paper draws for its experiments."""
import csv
import os
import socket

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEVEL_BIN = os.path.join(ROOT, "catkin_ws", "devel", "lib")


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def free_ports(n, udp=False):
    """n loopback ports free at the time of asking (TCP, or UDP), all held until all are known."""
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM if udp else socket.SOCK_STREAM) for _ in range(n)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


def free_port():
    return free_ports(1)[0]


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
