#!/usr/bin/env python3
"""Turns recorded trials into reference clips (docs/motions.md, "Clips from our own rollouts").

Usage: python3 scripts/rollout_to_clip.py TRIAL.rollout OUT.csv [--from S] [--to S] [--min-speed V]

Writes the stretch [from, to] seconds of the trial (default: from 1 s to the fall or the end) as a
LAFAN1-G1 clip CSV: root position, root quaternion (x, y, z, w), the 29 joint angles in motor order,
one row per control step. Prints the manifest line to add (`clip OUT.csv locomotion <rate>`). Refuses
a stretch in which the robot was not upright or moved slower than --min-speed (m/s, default 0), so
a fall or a robot standing still does not become a "walk". Needs numpy.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rollout_gait import read_rollout  # noqa: E402


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rollout")
    ap.add_argument("out")
    ap.add_argument("--from", dest="t0", type=float, default=1.0)
    ap.add_argument("--to", dest="t1", type=float, default=None)
    ap.add_argument("--min-speed", type=float, default=0.0)
    a = ap.parse_args(argv)
    header, ch, _ = read_rollout(a.rollout)
    dt = float(header["model"]["control_dt"])
    joints = [c for c in header["body"]["channels"] if c.startswith("q.")]
    if len(joints) != 29:
        raise SystemExit(f"{a.rollout}: {len(joints)} joint channels, a G1 clip needs 29")
    ttf = header["outcome"].get("ttf")
    n = len(ch["t"])
    end = n - 1 if ttf is None else int(round(float(ttf) / dt)) - 1
    if a.t1 is not None:
        end = min(end, int(round(a.t1 / dt)))
    start = int(round(a.t0 / dt))
    if not 0 <= start < end:
        raise SystemExit(f"{a.rollout}: the stretch [{a.t0}, {a.t1}] s holds no upright frames (fall at {ttf} s, "
                         f"{n} frames)")
    sl = slice(start, end + 1)
    if np.any(ch["h"][sl] < 0.4) or np.any(ch["o"][sl] < 0.5):
        raise SystemExit(f"{a.rollout}: the robot is not upright over the whole stretch (h < 0.4 m or o < 0.5)")
    p = np.stack([ch["base.px"][sl], ch["base.py"][sl], ch["base.pz"][sl]], axis=1)
    speed = float(np.linalg.norm(p[-1, :2] - p[0, :2]) / ((end - start) * dt))
    if speed < a.min_speed:
        raise SystemExit(f"{a.rollout}: the base moved {speed:.3f} m/s over the stretch, below --min-speed {a.min_speed}")
    quat = np.stack([ch["base.qx"][sl], ch["base.qy"][sl], ch["base.qz"][sl], ch["base.qw"][sl]], axis=1)
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    q = np.stack([ch[j][sl] for j in joints], axis=1)
    rows = np.concatenate([p, quat, q], axis=1).astype(np.float64)
    if not np.all(np.isfinite(rows)):
        raise SystemExit(f"{a.rollout}: non-finite values in the stretch")
    with open(a.out, "w") as f:
        f.write(f"# from {os.path.basename(a.rollout)}, {a.t0:g}-{(end * dt):g} s, {speed:.3f} m/s "
                f"(scripts/rollout_to_clip.py)\n")
        for r in rows:
            f.write(",".join(f"{v:.6f}" for v in r) + "\n")
    print(f"clip {os.path.basename(a.out)} locomotion {1.0 / dt:g}    # {end - start + 1} frames, {speed:.3f} m/s")


if __name__ == "__main__":
    main(sys.argv[1:])
