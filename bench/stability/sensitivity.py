#!/usr/bin/python3
"""How the stability experiment's comparison of TSEASL alpha 0.95 with the KEASL baseline depends
on the forest, the sensor and the search: the same 46 worlds' seeds at other tree covers, sensor ranges,
terrain noise and an expansion cap that cuts the search short, through tseasl_stability (which starts its own server), one summary table.

Usage: sensitivity.py [--stability build/bin/tseasl_stability] [--out DIR] [--worlds 46]
Writes DIR/<setting>/ (each run's table, CSV) and DIR/sensitivity.md."""
import argparse
import json
import os
import subprocess
import sys

# (label, extra tseasl_stability arguments); the first is the experiment's own setting.
SETTINGS = [
    ("cover 5 %, range 20 m", []),
    ("cover 3 %, range 20 m", ["--tree-cover", "0.03"]),
    ("cover 8 %, range 20 m", ["--tree-cover", "0.08"]),
    ("cover 5 %, range 10 m", ["--range", "10"]),
    ("cover 5 %, range 30 m", ["--range", "30"]),
    # A terrain classifier's costs flicker from scan to scan: does the baseline then flip more?
    ("cover 5 %, range 20 m, terrain noise 20", ["--terrain-noise", "20"]),
    ("cover 5 %, range 20 m, terrain noise 40", ["--terrain-noise", "40"]),
    # The paper's robot planned under a time budget: ARA* cut short (half the cycles here) returns
    # its best solution so far, which may differ from cycle to cycle more than the optimum does.
    ("cover 5 %, range 20 m, search cut at 2,000 expansions", ["--max-expansions", "2000"]),
]
BASELINE, TSEASL = "keasl_baseline", "tseasl_0.95"


def row(label, base, ts):
    """One table row: each figure as TSEASL / KEASL, the MHD counts and sizes with their ratio."""

    def total(p):  # the MHDs above 0.2 m, summed
        return p["mhd_above_0_2"] * p["mhd_above_0_2_mean_m"]

    def compared(a, b, fmt):
        return f"{a:{fmt}} / {b:{fmt}} ({a / b:.2f} x)" if b else f"{a:{fmt}} / {b:{fmt}}"

    cells = [
        label,
        f"{ts['cycles']} / {base['cycles']}",
        f"{ts['mhd_zero'] / ts['mhd_defined']:.0%}",
        compared(ts["mhd_above_0_2"], base["mhd_above_0_2"], "d"),
        compared(ts["mhd_above_0_2_mean_m"], base["mhd_above_0_2_mean_m"], ".3f"),
        compared(total(ts), total(base), ".0f"),
        f"{ts['mhd_above_1m']} / {base['mhd_above_1m']}",
        f"{ts['mhd_above_0_2_prev_free']} / {base['mhd_above_0_2_prev_free']}",
        compared(ts["mhd_above_0_2_prev_blocked_mean_m"], base["mhd_above_0_2_prev_blocked_mean_m"], ".3f"),
        f"{ts['side_changes']} ({ts['side_changes_prev_free']}) / {base['side_changes']} ({base['side_changes_prev_free']})",
        f"{ts['interventions']} / {base['interventions']}",
        f"{ts['mean_time_to_goal_s']:.1f} / {base['mean_time_to_goal_s']:.1f}",
        f"{ts['reached']} / {base['reached']} of {ts['runs']}",
    ]
    return "| " + " | ".join(cells) + " |"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stability", default=os.path.join(root, "build", "bin", "tseasl_stability"))
    ap.add_argument("--out", default=os.path.join(root, "out", "sensitivity"))
    ap.add_argument("--worlds", default="46")
    args = ap.parse_args()
    if not os.access(args.stability, os.X_OK):
        sys.exit(f"sensitivity.py: {args.stability} is not an executable (build the project first)")
    lines = [
        "# Stability experiment: TSEASL alpha 0.95 against KEASL in other forests, with a noisy sensor and a cut-short search",
        "",
        f"Each row: {args.worlds} worlds (seeds from 1), both profiles, written by bench/stability/sensitivity.py.",
        "Each cell is TSEASL 0.95 / KEASL. \"sum\" is the total of the MHDs above 0.2 m (count x mean).",
        "The sim splits them by whether the guidance the robot had was still free (\"t_prev free\") or",
        "collided with newly seen trees (\"blocked\", a forced change); side changes pass a known tree",
        "on the other side than the guidance before (in brackets: with t_prev free).",
        "",
        "| setting | cycles | MHD = 0 | MHDs > 0.2 m | their mean (m) | their sum (m) | MHDs > 1 m "
        "| MHDs > 0.2 m, t_prev free | their mean, t_prev blocked (m) | side changes (t_prev free) "
        "| interventions | time to goal (s) | reached |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for k, (label, extra) in enumerate(SETTINGS):
        out = os.path.join(args.out, f"setting{k}")
        cmd = [args.stability, "--profiles", BASELINE, TSEASL, "--worlds", args.worlds, "--min-cycles", "0",
               "--out", out] + extra
        print(f"== {label}: {' '.join(cmd)}", flush=True)
        subprocess.run(cmd, check=True)
        with open(os.path.join(out, "table.json")) as f:
            profiles = {p["profile"]: p for p in json.load(f)["profiles"]}
        lines.append(row(label, profiles[BASELINE], profiles[TSEASL]))
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "sensitivity.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
