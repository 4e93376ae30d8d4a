#!/usr/bin/env python3
"""Stepping statistics of recorded trials (`unirelo rollout` / `unirelo eval --record` files).

Usage: python3 scripts/rollout_gait.py TRIAL.rollout [TRIAL.rollout ...]

For each file: the outcome, then per foot the touchdowns, the mean air time of completed swings and
the share of frames off the ground, counted while the robot is upright (up to the fall or the end),
and the base displacement in the heading of the command. A foot is on the ground in a frame when its
ankle-roll link's terrain-contact bit is set (docs/viewer.md, "The rollout file"). Needs numpy.
"""
import json
import struct
import sys

import numpy as np

MAGIC = b"unirelo-rollout\n"


def read_rollout(path):
    """Returns (header dict, {channel: float32 array}, uint32 contact bits per frame)."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 24 or data[:16] != MAGIC:
        raise SystemExit(f"{path}: not a unirelo rollout file")
    version, hlen = struct.unpack_from("<II", data, 16)
    if version != 1:
        raise SystemExit(f"{path}: rollout format version {version}, this script reads 1")
    header = json.loads(data[24:24 + hlen].decode("utf-8"))
    body = header["body"]
    frames, channels = int(body["frames"]), body["channels"]
    hf = body.get("heightfield", {"nx": 0, "ny": 0})
    expect = 24 + hlen + 4 * (len(channels) * frames + frames + int(hf["nx"]) * int(hf["ny"]))
    if len(data) != expect:
        raise SystemExit(f"{path}: {len(data)} bytes, the header describes {expect}")
    start = 24 + hlen
    values = np.frombuffer(data, dtype="<f4", count=len(channels) * frames, offset=start)
    values = values.reshape(len(channels), frames)
    contacts = np.frombuffer(data, dtype="<u4", count=frames, offset=start + 4 * len(channels) * frames)
    return header, {name: values[i] for i, name in enumerate(channels)}, contacts


def foot_stats(on_ground, dt):
    """(touchdowns, mean air time of swings that ended [s], share of frames in the air)."""
    g = on_ground.astype(int)
    lifts = np.flatnonzero((g[:-1] == 1) & (g[1:] == 0))
    downs = np.flatnonzero((g[:-1] == 0) & (g[1:] == 1))
    air = [(downs[downs > a][0] - a) * dt for a in lifts if np.any(downs > a)]
    return len(downs), (float(np.mean(air)) if air else 0.0), float(1.0 - g.mean()) if len(g) else 0.0


def main(paths):
    for path in paths:
        header, ch, contacts = read_rollout(path)
        bodies = header["model"]["bodies"]
        dt = float(header["model"]["control_dt"])
        trial, outcome = header["trial"], header["outcome"]
        end = len(ch["t"]) if outcome.get("ttf") is None else int(round(float(outcome["ttf"]) / dt)) + 1
        print(f"{path}: {trial['terrain']} {trial['posture']} trial {trial['trial']}, stood {outcome['stood']} "
              f"(TTS {outcome['tts']}), fell {outcome['fell']} (TTF {outcome['ttf']}), upright frames {end}")
        for side in ("left", "right"):
            link = [i for i, n in enumerate(bodies) if n == f"{side}_ankle_roll_link"]
            if not link:
                raise SystemExit(f"{path}: no body named {side}_ankle_roll_link in model.bodies")
            on = ((contacts[:end] >> link[0]) & 1) == 1
            n, air, share = foot_stats(on, dt)
            print(f"  {side:5s} foot: {n} touchdowns, mean air time {air:.2f} s, {100 * share:.0f} % of frames in the air")
        cmd = np.array([ch["cmd.vx"][0], ch["cmd.vy"][0]])
        d = np.array([ch["base.px"][end - 1] - ch["base.px"][0], ch["base.py"][end - 1] - ch["base.py"][0]])
        secs = max((end - 1) * dt, dt)
        print(f"  base moved {np.linalg.norm(d):.2f} m in {secs:.1f} s ({np.linalg.norm(d) / secs:.2f} m/s); "
              f"command ({cmd[0]:.2f}, {cmd[1]:.2f}) m/s in the heading frame")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    main(sys.argv[1:])
