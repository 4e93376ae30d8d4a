#!/usr/bin/env python3
"""Turns recorded trials into reference clips (docs/motions.md, "Clips from our own rollouts").

Usage: python3 scripts/rollout_to_clip.py TRIAL.rollout OUT.csv [--from S] [--to S] [--min-speed V] [--no-fall]
       python3 scripts/rollout_to_clip.py TRIAL.rollout OUT.csv --getup [--hold S] [--overlap S]

Writes the stretch [from, to] seconds of the trial (default: from 1 s to the fall or the end) as a
LAFAN1-G1 clip CSV: root position, root quaternion (x, y, z, w), the 29 joint angles in motor order,
one row per control step. Prints the manifest line to add (`clip OUT.csv locomotion <rate>`). Refuses
a stretch in which the robot was not upright or moved slower than --min-speed (m/s, default 0), so
a fall or a robot standing still does not become a "walk". --no-fall also refuses a trial that fell
at any time (without it, the stretch ends at the frame before the fall): a stumble forward before a
fall is not a walk either.

--getup writes a recorded rise instead: the frames from the start of the trial to --hold seconds
(default 1) after it stood (the outcome's TTS), and prints two manifest lines, `recovery` for the
frames while the robot counts as fallen (the fall rule: h < 0.4 m or o < 0.5) and `transition` from
--overlap seconds (default 0.4) before the first upright frame to the end. Refuses a trial that did
not stand or fell again at any time. Needs numpy.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rollout_gait import read_rollout  # noqa: E402


def _write(path, source, rows, note):
    if not np.all(np.isfinite(rows)):
        raise SystemExit(f"{source}: non-finite values in the stretch")
    with open(path, "w") as f:
        f.write(f"# from {os.path.basename(source)}, {note} (scripts/rollout_to_clip.py)\n")
        for r in rows:
            f.write(",".join(f"{v:.6f}" for v in r) + "\n")


def _rows(ch, joints, sl):
    p = np.stack([ch["base.px"][sl], ch["base.py"][sl], ch["base.pz"][sl]], axis=1)
    quat = np.stack([ch["base.qx"][sl], ch["base.qy"][sl], ch["base.qz"][sl], ch["base.qw"][sl]], axis=1)
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    q = np.stack([ch[j][sl] for j in joints], axis=1)
    return np.concatenate([p, quat, q], axis=1).astype(np.float64)


def _header(path):
    header, ch, _ = read_rollout(path)
    joints = [c for c in header["body"]["channels"] if c.startswith("q.")]
    if len(joints) != 29:
        raise SystemExit(f"{path}: {len(joints)} joint channels, a G1 clip needs 29")
    return header, ch, joints, float(header["model"]["control_dt"])


def _fall_time(header):
    """Seconds from the start of the trial to the secondary fall, or None. The outcome's TTF counts
    from TTS (docs/evaluation.md), so the fall is at TTS + TTF."""
    out = header["outcome"]
    if out.get("ttf") is None:
        return None
    return float(out.get("tts") or 0.0) + float(out["ttf"])


def getup(a):
    header, ch, joints, dt = _header(a.rollout)
    tts, fall = header["outcome"].get("tts"), _fall_time(header)
    if tts is None:
        raise SystemExit(f"{a.rollout}: the robot never stood (no TTS), not a get-up")
    n = len(ch["t"])
    end = int(round((float(tts) + a.hold) / dt))
    if end > n - 1:
        raise SystemExit(f"{a.rollout}: the trial ends {(n - 1) * dt:g} s, before TTS + --hold = {float(tts) + a.hold:g} s")
    if fall is not None:  # a rise that falls again is what the method is against, not a reference
        raise SystemExit(f"{a.rollout}: the robot fell again at {fall:g} s (stretch 0-{end * dt:g} s)")
    fallen = (ch["h"][: end + 1] < 0.4) | (ch["o"][: end + 1] < 0.5)
    if not fallen[0]:
        raise SystemExit(f"{a.rollout}: the trial starts upright, not a get-up")
    if fallen[-1]:
        raise SystemExit(f"{a.rollout}: the robot counts as fallen at the end of the stretch ({end * dt:g} s)")
    up = int(np.argmax(~fallen))  # first upright frame
    if np.any(fallen[up:]):
        raise SystemExit(f"{a.rollout}: the robot fell back after its first upright frame ({up * dt:g} s)")
    first_tr = max(0, up - int(round(a.overlap / dt)))
    _write(a.out, a.rollout, _rows(ch, joints, slice(0, end + 1)),
           f"get-up 0-{end * dt:g} s, upright from {up * dt:g} s, TTS {float(tts):g} s")
    rate = f"{1.0 / dt:g}"
    name = os.path.basename(a.out)
    print(f"clip {name} recovery {rate} 0 {up - 1}")
    print(f"clip {name} transition {rate} {first_tr} {end}")
    return 0


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rollout")
    ap.add_argument("out")
    ap.add_argument("--from", dest="t0", type=float, default=1.0)
    ap.add_argument("--to", dest="t1", type=float, default=None)
    ap.add_argument("--min-speed", type=float, default=0.0)
    ap.add_argument("--no-fall", action="store_true")
    ap.add_argument("--getup", action="store_true")
    ap.add_argument("--hold", type=float, default=1.0)
    ap.add_argument("--overlap", type=float, default=0.4)
    a = ap.parse_args(argv)
    if a.getup:
        return getup(a)
    header, ch, _ = read_rollout(a.rollout)
    dt = float(header["model"]["control_dt"])
    joints = [c for c in header["body"]["channels"] if c.startswith("q.")]
    if len(joints) != 29:
        raise SystemExit(f"{a.rollout}: {len(joints)} joint channels, a G1 clip needs 29")
    n = len(ch["t"])
    fall = _fall_time(header)
    if a.no_fall and (fall is not None or header["outcome"].get("fell")):
        raise SystemExit(f"{a.rollout}: the robot fell at {fall:.2f} s (--no-fall)" if fall is not None
                         else f"{a.rollout}: the robot fell (--no-fall)")
    end = n - 1 if fall is None else min(n - 1, int(round(fall / dt)) - 1)
    if a.t1 is not None:
        end = min(end, int(round(a.t1 / dt)))
    start = int(round(a.t0 / dt))
    if not 0 <= start < end:
        raise SystemExit(f"{a.rollout}: the stretch [{a.t0}, {a.t1}] s holds no upright frames (fall at {fall} s, "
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
