#!/usr/bin/python3
"""Plot the evaluator's figure CSVs (written by `unirelo_eval` / `unirelo eval` into --out).

    python3 scripts/plot_eval.py EVAL_OUT_DIR [--out PNG_DIR]

Reads whichever of these exist and writes the matching PNGs:
  fig3_gates.csv      -> fig3_gates.png          gate weights g_i(alpha), Eq. (2), and hard gates, Eq. (14)
  fig5_heightmap.csv  -> fig5_heightmaps.png     mean-centred foot-contact-region elevation per terrain
  fig6_series.csv     -> fig6_<policy>.png       alpha_t, ||g_b,xy||, sigma_h over time per terrain (mean, +-std)
  fig7_profile.csv    -> fig7_profiles.png       longitudinal ROI profile (lateral mean) per terrain
  fig9_trace.csv      -> fig9_gate_comparison.png forward velocity, pelvis pitch, alpha for two policies
"""
import argparse
import csv
import os
import sys
from collections import OrderedDict, defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

TERRAIN_TITLE = {"flat": "Flat", "gravel": "Gravel", "slope10": "Slope 10°", "slope15": "Slope 15°"}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return float("nan")


def grouped(rows, key):
    out = OrderedDict()
    for r in rows:
        out.setdefault(r[key], []).append(r)
    return out


def plot_gates(path, out):
    rows = read_csv(path)
    a = np.array([num(r["alpha"]) for r in rows])
    fig, ax = plt.subplots(figsize=(5, 3.2))
    for name, col, c in (("frame", "g_frame", "C0"), ("seq", "g_seq", "C1"), ("gait", "g_gait", "C2")):
        ax.plot(a, [num(r[col]) for r in rows], color=c, label=f"$g_{{\\mathrm{{{name}}}}}$")
        ax.plot(a, [num(r["hard_" + name]) for r in rows], color=c, ls="--", lw=0.8, alpha=0.7)
    ax.set_xlabel(r"recovery progress $\alpha$")
    ax.set_ylabel("gate weight")
    ax.set_title("Continuous gates (solid) and hard-gated routing (dashed)")
    ax.legend(loc="center right")
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.02, 1.02)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig3_gates.png"), dpi=150)
    plt.close(fig)


def plot_heightmaps(path, out):
    rows = read_csv(path)
    by_t = grouped(rows, "terrain")
    n = len(by_t)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.4), squeeze=False)
    for ax, (t, rs) in zip(axes[0], by_t.items()):
        xs = sorted({num(r["x"]) for r in rs})
        ys = sorted({num(r["y"]) for r in rs})
        z = np.full((len(ys), len(xs)), np.nan)
        xi = {x: i for i, x in enumerate(xs)}
        yi = {y: i for i, y in enumerate(ys)}
        for r in rs:
            z[yi[num(r["y"])], xi[num(r["x"])]] = num(r["dz_cm"])
        # Per-terrain colour scale: gravel's ±2 cm would vanish on the slopes' scale.
        vmax = float(np.nanmax(np.abs(z))) or 0.1
        im = ax.imshow(z, origin="lower", extent=(xs[0], xs[-1], ys[0], ys[-1]), cmap="RdBu_r",
                       vmin=-vmax, vmax=vmax, aspect="equal")
        fig.colorbar(im, ax=ax, orientation="horizontal", pad=0.28, label="elevation [cm]")
        ax.set_title(TERRAIN_TITLE.get(t, t))
        ax.set_xlabel("forward x [m]")
    axes[0][0].set_ylabel("lateral y [m]")
    fig.suptitle("Foot-contact region elevation (mean-centred)")
    fig.savefig(os.path.join(out, "fig5_heightmaps.png"), dpi=150, bbox_inches="tight")
    plt.close(fig)


def plot_profiles(path, out):
    rows = read_csv(path)
    fig, ax = plt.subplots(figsize=(5, 3.2))
    for t, rs in grouped(rows, "terrain").items():
        ax.plot([num(r["x"]) for r in rs], [num(r["roi_mean_cm"]) for r in rs], label=TERRAIN_TITLE.get(t, t))
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("forward position in the foot-contact region [m]")
    ax.set_ylabel("ROI mean [cm]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig7_profiles.png"), dpi=150)
    plt.close(fig)


def safe(label):
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in label)


def plot_series(path, out):
    rows = read_csv(path)
    written = []
    for policy, prs in grouped(rows, "policy").items():
        by_t = grouped(prs, "terrain")
        fig, axes = plt.subplots(3, 1, figsize=(6, 6.5), sharex=True)
        specs = (("alpha", r"$\alpha_t$"), ("tilt", r"$\|\mathbf{g}^b_{t,xy}\|_2$"),
                 ("sigma_h_cm", r"$\sigma_{h,t}$ [cm]"))
        for ax, (key, ylabel) in zip(axes, specs):
            for i, (t, rs) in enumerate(by_t.items()):
                tt = np.array([num(r["t"]) for r in rs])
                m = np.array([num(r[key + "_mean"]) for r in rs])
                s = np.array([num(r[key + "_std"]) for r in rs])
                ax.plot(tt, m, color=f"C{i}", label=TERRAIN_TITLE.get(t, t))
                ax.fill_between(tt, m - s, m + s, color=f"C{i}", alpha=0.2, lw=0)
            ax.set_ylabel(ylabel)
        axes[0].legend(ncol=4, fontsize=8, loc="lower right")
        axes[-1].set_xlabel("time since policy activation [s]")
        axes[0].set_title(f"{policy}: recovery progress, base tilt, local height variation")
        fig.tight_layout()
        name = f"fig6_{safe(policy)}.png"
        fig.savefig(os.path.join(out, name), dpi=150)
        plt.close(fig)
        written.append(name)
    return written


def plot_fig9(path, out):
    rows = read_csv(path)
    fig, axes = plt.subplots(4, 1, figsize=(6, 7.5), sharex=True)
    styles = ("-", "--", ":", "-.")
    for i, (policy, rs) in enumerate(grouped(rows, "policy").items()):
        t = np.array([num(r["t"]) for r in rs])
        axes[0].plot(t, [num(r["v_x"]) for r in rs], color=f"C{i}", label=policy)
        axes[1].plot(t, [num(r["pitch_deg"]) for r in rs], color=f"C{i}")
        axes[2].plot(t, [num(r["alpha"]) for r in rs], color=f"C{i}")
        # A hard-gated variant routes by argmax (Eq. 14): show its one-hot weights.
        hard = "hard" in policy.lower() and "dominant" in rs[0]
        for b, (col, name) in enumerate((("g_frame", "frame"), ("g_seq", "seq"), ("g_gait", "gait"))):
            w = [float(int(num(r["dominant"])) == b) if hard else num(r[col]) for r in rs]
            axes[3].plot(t, w, color=f"C{b + 3}", ls=styles[i % len(styles)], label=f"{policy}: {name}")
        stood = [k for k, r in enumerate(rs) if r["stood"] == "1"]
        fell = [k for k, r in enumerate(rs) if r["fell"] == "1"]
        for ax in axes:
            if stood:
                ax.axvline(t[stood[0]], color=f"C{i}", ls=":", lw=0.8)
            if fell:
                ax.axvline(t[fell[0]], color=f"C{i}", ls="--", lw=0.8)
    axes[0].set_ylabel(r"$v_x$ [m/s]")
    axes[1].set_ylabel("pelvis pitch [deg]")
    axes[2].set_ylabel(r"$\alpha_t$")
    axes[3].set_ylabel(r"gates $g_i(\alpha_t)$")
    axes[3].legend(fontsize=6, ncol=2)
    axes[3].set_xlabel("time [s] (dotted: stable upright, dashed: secondary fall)")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig9_gate_comparison.png"), dpi=150)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("eval_dir", help="directory the evaluator wrote (its --out)")
    ap.add_argument("--out", help="where to write the PNGs (default: eval_dir)")
    args = ap.parse_args(argv)
    out = args.out or args.eval_dir
    os.makedirs(out, exist_ok=True)
    jobs = (("fig3_gates.csv", plot_gates), ("fig5_heightmap.csv", plot_heightmaps),
            ("fig6_series.csv", plot_series), ("fig7_profile.csv", plot_profiles),
            ("fig9_trace.csv", plot_fig9))
    done = 0
    for name, fn in jobs:
        p = os.path.join(args.eval_dir, name)
        if not os.path.exists(p):
            print(f"plot_eval: {name} not found, skipped", file=sys.stderr)
            continue
        fn(p, out)
        done += 1
        print(f"plot_eval: {name} plotted")
    if done == 0:
        print("plot_eval: no figure CSVs found in " + args.eval_dir, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
