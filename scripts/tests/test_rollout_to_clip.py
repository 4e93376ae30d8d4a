#!/usr/bin/env python3
"""Tests of scripts/rollout_to_clip.py on synthetic rollout files written here from docs/viewer.md."""
import json
import os
import struct
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import rollout_gait  # noqa: E402
import rollout_to_clip  # noqa: E402

JOINTS = [f"q.j{k:02d}" for k in range(29)]


def write_rollout(path, frames, vx=0.5, ttf=None, h=0.78, joints=JOINTS, tts=0.5, o=1.0):
    """A walk along x at vx m/s, yawed 0.3 rad, joint k at 0.01 k + 0.001 frame."""
    t = np.arange(frames) * 0.02
    yaw = 0.3
    cols = {"t": t, "base.px": vx * t, "base.py": 0.1 + 0 * t, "base.pz": 0.78 + 0 * t,
            "base.qw": np.full(frames, np.cos(yaw / 2)), "base.qx": 0 * t, "base.qy": 0 * t,
            "base.qz": np.full(frames, np.sin(yaw / 2)), "h": np.broadcast_to(np.asarray(h, dtype=float), (frames,)).copy(),
            "o": np.broadcast_to(np.asarray(o, dtype=float), (frames,)).copy()}
    for k, j in enumerate(joints):
        cols[j] = 0.01 * k + 0.001 * np.arange(frames)
    channels = list(cols)
    header = {"format": "unirelo-rollout", "version": 1,
              "model": {"bodies": ["pelvis"], "control_dt": 0.02},
              "trial": {"terrain": "flat", "posture": "standing", "trial": 0},
              "outcome": {"stood": tts is not None, "tts": tts, "fell": ttf is not None, "ttf": ttf},
              "body": {"frames": frames, "channels": channels, "heightfield": {"nx": 0, "ny": 0}}}
    text = json.dumps(header).encode("utf-8")
    text += b" " * ((-len(text)) % 4)
    with open(path, "wb") as f:
        f.write(rollout_gait.MAGIC + struct.pack("<II", 1, len(text)) + text)
        f.write(np.asarray([cols[c] for c in channels], dtype="<f4").tobytes())
        f.write(np.full(frames, 6, dtype="<u4").tobytes())


def rows(path):
    with open(path) as f:
        return np.array([[float(v) for v in line.split(",")] for line in f if not line.startswith("#")])


class RolloutToClip(unittest.TestCase):
    def test_writes_the_stretch_in_the_clip_layout(self):
        with tempfile.TemporaryDirectory() as d:
            src, out = os.path.join(d, "t.rollout"), os.path.join(d, "walk.csv")
            write_rollout(src, 200)
            rollout_to_clip.main([src, out, "--from", "1", "--to", "3"])
            r = rows(out)
            self.assertEqual(r.shape, (101, 36))  # frames 50..150, 3 + 4 + 29 columns
            np.testing.assert_allclose(r[:, 0], 0.5 * np.arange(50, 151) * 0.02, atol=1e-5)
            # the quaternion is written x, y, z, w (the clip layout), unit
            np.testing.assert_allclose(r[0, 3:7], [0, 0, np.sin(0.15), np.cos(0.15)], atol=1e-6)
            np.testing.assert_allclose(r[0, 7:], 0.01 * np.arange(29) + 0.001 * 50, atol=1e-5)

    def test_stops_before_the_fall(self):
        with tempfile.TemporaryDirectory() as d:
            src, out = os.path.join(d, "t.rollout"), os.path.join(d, "walk.csv")
            write_rollout(src, 200, ttf=2.0)  # TTF counts from TTS (0.5 s): the fall is at 2.5 s
            rollout_to_clip.main([src, out])
            self.assertEqual(len(rows(out)), 75)  # 1 s up to the frame before the fall at 2.5 s

    def test_no_fall_refuses_a_trial_that_fell_and_keeps_one_that_did_not(self):
        with tempfile.TemporaryDirectory() as d:
            src, out = os.path.join(d, "t.rollout"), os.path.join(d, "walk.csv")
            write_rollout(src, 200, ttf=2.0)  # fell at 2.5 s: without the flag, 1-2.48 s is written
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out, "--no-fall"])
            self.assertIn("fell at 2.50 s (--no-fall)", str(e.exception))
            self.assertFalse(os.path.exists(out))
            write_rollout(src, 200)
            rollout_to_clip.main([src, out, "--no-fall"])
            self.assertEqual(len(rows(out)), 150)  # 1 s to the last frame (199)

    def test_refuses_a_slow_stretch_a_fallen_one_and_a_short_model(self):
        with tempfile.TemporaryDirectory() as d:
            src, out = os.path.join(d, "t.rollout"), os.path.join(d, "walk.csv")
            write_rollout(src, 200, vx=0.05)
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out, "--min-speed", "0.2"])
            self.assertIn("below --min-speed 0.2", str(e.exception))
            write_rollout(src, 200, h=0.3)
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out])
            self.assertIn("not upright", str(e.exception))
            write_rollout(src, 200, joints=JOINTS[:12])
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out])
            self.assertIn("12 joint channels", str(e.exception))
            write_rollout(src, 40, ttf=0.5)  # the fall at 1.0 s
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out])
            self.assertIn("holds no upright frames", str(e.exception))
            self.assertFalse(os.path.exists(out))  # nothing written by a refused stretch

    def test_getup_splits_at_the_first_upright_frame_and_ends_a_hold_after_tts(self):
        with tempfile.TemporaryDirectory() as d:
            src, out = os.path.join(d, "t.rollout"), os.path.join(d, "rise.csv")
            h = np.where(np.arange(300) < 100, 0.2, 0.75)  # lying for 2 s, upright from frame 100
            write_rollout(src, 300, vx=0.0, h=h, tts=2.5)
            import contextlib
            import io
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf):
                rollout_to_clip.main([src, out, "--getup", "--hold", "1", "--overlap", "0.4"])
            lines = buf.getvalue().split("\n")
            # by hand: TTS 2.5 s + 1 s = frame 175; upright from frame 100; overlap 0.4 s = 20 frames
            self.assertEqual(lines[0], "clip rise.csv recovery 50 0 99")
            self.assertEqual(lines[1], "clip rise.csv transition 50 80 175")
            self.assertEqual(rows(out).shape, (176, 36))

    def test_getup_refuses_a_trial_that_never_stood_fell_again_or_started_upright(self):
        with tempfile.TemporaryDirectory() as d:
            src, out = os.path.join(d, "t.rollout"), os.path.join(d, "rise.csv")
            h = np.where(np.arange(300) < 100, 0.2, 0.75)
            write_rollout(src, 300, h=h, tts=None)
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out, "--getup"])
            self.assertIn("never stood", str(e.exception))
            write_rollout(src, 300, h=h, tts=2.5, ttf=0.5)  # the fall at TTS + TTF = 3 s, inside 0-3.5 s
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out, "--getup"])
            self.assertIn("fell again at 3 s", str(e.exception))
            write_rollout(src, 300, h=h, tts=2.5, ttf=3.0)  # at 5.5 s, after the stretch: refused as well
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out, "--getup"])
            self.assertIn("fell again at 5.5 s", str(e.exception))
            write_rollout(src, 300, h=0.75, tts=0.5)
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out, "--getup"])
            self.assertIn("starts upright", str(e.exception))
            dip = h.copy()
            dip[130:140] = 0.3  # back down after the first upright frame
            write_rollout(src, 300, h=dip, tts=2.5)
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out, "--getup"])
            self.assertIn("fell back", str(e.exception))
            write_rollout(src, 150, h=h[:150], tts=2.5)
            with self.assertRaises(SystemExit) as e:
                rollout_to_clip.main([src, out, "--getup"])
            self.assertIn("before TTS + --hold", str(e.exception))
            self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
