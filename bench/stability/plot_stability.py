#!/usr/bin/python3
"""The paper's two box plots from the stability experiment's per-cycle CSV (matplotlib):
all MHDs on a log axis, and the MHDs above 0.2 m.  Usage: plot_stability.py cycles.csv outdir"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, outdir):
    mhds = {}
    order = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row["mhd_defined"] != "1":
                continue
            profile = row["profile"]
            if profile not in mhds:
                mhds[profile] = []
                order.append(profile)
            mhds[profile].append(float(row["mhd"]))
    # MHD 0 cannot be drawn on a log axis; it is drawn at 1e-3 m and the axis says so.
    floor = 1e-3
    panels = [
        ("mhd_all_log.png", "MHD of every cycle (0 drawn at 1 mm)", lambda v: [max(x, floor) for x in v], True),
        ("mhd_above_0.2.png", "MHDs above 0.2 m", lambda v: [x for x in v if x > 0.2], False),
    ]
    for name, title, select, log in panels:
        fig, ax = plt.subplots(figsize=(1.1 * len(order) + 2, 4.5))
        data = [select(mhds[p]) or [float("nan")] for p in order]
        ax.boxplot(data, labels=order, showfliers=True)
        if log:
            ax.set_yscale("log")
        ax.set_ylabel("MHD (m)")
        ax.set_title(title)
        ax.tick_params(axis="x", rotation=35)
        ax.grid(axis="y", alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(outdir, name), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
