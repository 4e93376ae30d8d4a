#!/usr/bin/env python3
"""Curves of a get-up run (docs/getup.md): success per start label, seconds upright from standing
starts, mean alpha and the two curricula (clip-phase floor, assist scale) against env steps.

Usage: plot_getup.py RUN_DIR [OUT_PNG [TITLE]]   (reads RUN_DIR/train_log.csv; TITLE defaults to RUN_DIR)
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    run = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else run + "/getup_curves.png"
    title = sys.argv[3] if len(sys.argv) > 3 else run
    path = run + "/train_log.csv"
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        print(f"plot_getup: {path}: {e.strerror}", file=sys.stderr)
        return 1
    if not rows:
        print(f"plot_getup: {path}: no rows", file=sys.stderr)
        return 1

    def col(name):
        vals = []
        for r in rows:
            v = r.get(name, "")
            vals.append(float(v) if v not in ("", None) else math.nan)
        return vals

    steps = [s / 1e6 for s in col("env_steps")]
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for name in rows[0].keys():
        if name.startswith("success_"):
            ax[0].plot(steps, col(name), label=name[len("success_"):])
    ax[0].set_ylabel("stood up and stayed up\n(last 100 episodes)")
    ax[0].set_ylim(-0.02, 1.02)
    ax[0].legend(loc="upper left", fontsize=8)
    ax[1].plot(steps, col("standing_upright_s"), label="seconds upright (standing starts)")
    ax[1].plot(steps, col("mean_alpha"), label="mean alpha")
    ax[1].legend(loc="upper left", fontsize=8)
    ax[2].plot(steps, col("start_phase_min"), label="clip-phase floor")
    ax[2].plot(steps, col("assist_scale"), label="assist scale")
    ax[2].set_ylim(-0.02, 1.02)
    ax[2].legend(loc="lower left", fontsize=8)
    ax[2].set_xlabel("env steps [M]")
    fig.suptitle("G1 get-up run: " + title)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
