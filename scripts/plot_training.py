#!/usr/bin/python3
"""Plot a unirelo training run: returns, alpha, every reward term, discriminator scores, gate weights.

Usage: plot_training.py RUN_DIR   (reads RUN_DIR/train_log.csv, writes RUN_DIR/plots/*.png)
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{path}: no rows")
    cols = {k: [] for k in rows[0].keys()}
    for r in rows:
        for k, v in r.items():
            try:
                cols[k].append(float(v) if v not in ("", None) else math.nan)
            except ValueError:
                cols[k].append(math.nan)
    return cols


def panel(ax, x, cols, names, title, ylabel=None):
    for n in names:
        if n in cols and any(not math.isnan(v) for v in cols[n]):
            ax.plot(x, cols[n], label=n, linewidth=1.2)
    ax.set_title(title)
    ax.set_xlabel("env steps")
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    run = sys.argv[1]
    cols = load(os.path.join(run, "train_log.csv"))
    out = os.path.join(run, "plots")
    os.makedirs(out, exist_ok=True)
    x = cols["env_steps"]
    terms = [k for k in cols if k.startswith("r_")]
    figs = {
        "returns.png": [("mean_return",), "mean episode return (last 100 training episodes)"],
        "step_reward.png": [("mean_step_reward",), "mean per-step reward"],
        "alpha.png": [("mean_alpha",), "mean recovery progress alpha"],
        "standing.png": [("standing_upright_s",), "standing starts: seconds upright before the first fall (last 100)"],
        "gates.png": [("gate_frame", "gate_seq", "gate_gait"), "mean gate weights"],
        "discriminators.png": [tuple(f"d_{b}_{s}" for b in ("frame", "seq", "gait") for s in ("ref", "pol")),
                               "discriminator mean score (reference vs policy)"],
        "disc_losses.png": [tuple(f"d_{b}_{s}" for b in ("frame", "seq", "gait") for s in ("loss", "gp")),
                            "discriminator loss and gradient penalty"],
        "ppo.png": [("loss_policy", "loss_value", "entropy", "kl", "action_std"), "PPO diagnostics"],
        "tpp.png": [("tpp_success_rate", "tpp_max_prob", "tpp_mean_plasticity"), "TPP sampler"],
    }
    for name, (names, title) in figs.items():
        fig, ax = plt.subplots(figsize=(7, 4))
        panel(ax, x, cols, names, title)
        fig.tight_layout()
        fig.savefig(os.path.join(out, name), dpi=110)
        plt.close(fig)
    n = len(terms)
    ncol = 4
    nrow = max(1, math.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4 * ncol, 2.6 * nrow), squeeze=False)
    for i, t in enumerate(terms):
        panel(axes[i // ncol][i % ncol], x, cols, (t,), t[2:])
    for j in range(n, nrow * ncol):
        axes[j // ncol][j % ncol].axis("off")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "reward_terms.png"), dpi=100)
    plt.close(fig)
    print(f"wrote {len(figs) + 1} plots to {out}")


if __name__ == "__main__":
    main()
