#!/usr/bin/env python3
"""Tests of scripts/rollout_gait.py on synthetic rollout files written here from docs/viewer.md."""
import json
import os
import struct
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import rollout_gait  # noqa: E402


def write_rollout(path, contacts, px, ttf=None):
    """A flat-ground rollout with channels t, base.px/py, cmd.vx/vy and the given contact bits."""
    frames = len(contacts)
    channels = ["t", "base.px", "base.py", "cmd.vx", "cmd.vy"]
    header = {"format": "unirelo-rollout", "version": 1,
              "model": {"bodies": ["pelvis", "left_ankle_roll_link", "right_ankle_roll_link"], "control_dt": 0.02},
              "trial": {"terrain": "flat", "posture": "standing", "trial": 0},
              "outcome": {"stood": True, "tts": 0.5, "fell": ttf is not None, "ttf": ttf},
              "body": {"frames": frames, "channels": channels, "heightfield": {"nx": 0, "ny": 0}}}
    text = json.dumps(header).encode("utf-8")
    text += b" " * ((-len(text)) % 4)
    cols = [np.arange(frames) * 0.02, px, np.zeros(frames), np.full(frames, 0.25), np.zeros(frames)]
    with open(path, "wb") as f:
        f.write(rollout_gait.MAGIC + struct.pack("<II", 1, len(text)) + text)
        f.write(np.asarray(cols, dtype="<f4").tobytes())
        f.write(np.asarray(contacts, dtype="<u4").tobytes())


class FootStats(unittest.TestCase):
    def test_counts_swings_by_hand(self):
        # on, on, off x3, on, off x5, on, on: two swings of 3 and 5 frames (0.06 s, 0.10 s)
        g = np.array([1, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 1], dtype=bool)
        n, air, share = rollout_gait.foot_stats(g, 0.02)
        self.assertEqual(n, 2)
        self.assertAlmostEqual(air, 0.08)
        self.assertAlmostEqual(share, 8 / 13)

    def test_a_swing_still_open_at_the_end_is_not_averaged(self):
        n, air, _ = rollout_gait.foot_stats(np.array([1, 0, 0, 1, 0, 0, 0], dtype=bool), 0.02)
        self.assertEqual((n, round(air, 6)), (1, 0.04))

    def test_never_lifting(self):
        self.assertEqual(rollout_gait.foot_stats(np.ones(10, dtype=bool), 0.02), (0, 0.0, 0.0))


class ReadAndReport(unittest.TestCase):
    def test_reads_back_what_the_format_says_and_cuts_at_the_fall(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "t.rollout")
            left, right = 1 << 1, 1 << 2
            contacts = [left | right] * 4 + [right] * 10 + [left | right] * 6  # one 0.2 s left swing
            write_rollout(path, contacts, np.linspace(0.0, 0.38, 20), ttf=0.3)
            header, ch, bits = rollout_gait.read_rollout(path)
            self.assertEqual(header["body"]["frames"], 20)
            np.testing.assert_allclose(ch["base.px"], np.linspace(0.0, 0.38, 20).astype(np.float32))
            self.assertEqual(list(bits), contacts)
            # up to the fall at 0.3 s (frame 15) the left swing (frames 4-13) has ended
            end = int(round(0.3 / 0.02)) + 1
            on = ((bits[:end] >> 1) & 1) == 1
            self.assertEqual(rollout_gait.foot_stats(on, 0.02)[:2], (1, 0.2))

    def test_rejects_a_truncated_file_and_a_foreign_one(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "t.rollout")
            write_rollout(path, [6] * 5, np.zeros(5))
            with open(path, "rb") as f:
                data = f.read()
            with open(path, "wb") as f:
                f.write(data[:-4])
            with self.assertRaises(SystemExit) as e:
                rollout_gait.read_rollout(path)
            self.assertIn("bytes, the header describes", str(e.exception))
            with open(path, "wb") as f:
                f.write(b"not a rollout at all, really")
            with self.assertRaises(SystemExit) as e:
                rollout_gait.read_rollout(path)
            self.assertIn("not a unirelo rollout file", str(e.exception))


if __name__ == "__main__":
    unittest.main()
