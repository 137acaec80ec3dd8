#!/usr/bin/env python3
"""Writes the fuzz seeds of fuzz_pose (tests/fuzz/seeds/pose/) from the committed real files.

Usage (from the repository root, with the test venv): build/pyenv/bin/python tests/fuzz/seeds/make_pose_seeds.py

- letter-a-hands-v02.pose: the fingerspelling letter A (assets/lexicon/fingerspelling), its body
  and hand components and first 2 frames, written by pose-format itself (version 0.2).
- essen-2frames-v01.pose: assets/lexicon/sgg/essen.pose (version 0.1) cut to its first 2 frames
  by hand: the header bytes as they are, the frame count set to 2, then those frames' coordinates
  and confidences.
- tiny-xyc-2people-v02.pose: hand-made, one 2D (XYC) component of 2 points and a limb, 2 people,
  2 frames.
"""

import os
import struct

import numpy as np
from pose_format import Pose

OUT = "tests/fuzz/seeds/pose"


def letter_a():
    with open("assets/lexicon/fingerspelling/ase/fs-stse28e9ac023b0e29ca0a3acc12dc46540.pose", "rb") as f:
        pose = Pose.read(f.read())
    pose = pose.get_components(["POSE_LANDMARKS", "LEFT_HAND_LANDMARKS", "RIGHT_HAND_LANDMARKS"])
    pose.body = pose.body[0:2]
    with open(os.path.join(OUT, "letter-a-hands-v02.pose"), "wb") as f:
        pose.write(f)


def essen_two_frames():
    with open("assets/lexicon/sgg/essen.pose", "rb") as f:
        raw = f.read()
    pose = Pose.read(raw)
    frames, people, points, dims = pose.body.data.shape
    per_frame = people * points * (dims + 1) * 4
    header_end = len(raw) - frames * per_frame - 6  # before u16 fps, u16 frames, u16 people
    fps, _, people_stored = struct.unpack_from("<HHH", raw, header_end)
    data = np.asarray(pose.body.data.data, dtype="<f4")[:2]
    conf = np.asarray(pose.body.confidence, dtype="<f4")[:2]
    with open(os.path.join(OUT, "essen-2frames-v01.pose"), "wb") as f:
        f.write(raw[:header_end])
        f.write(struct.pack("<HHH", fps, 2, people_stored))
        f.write(data.tobytes())
        f.write(conf.tobytes())


def tiny():
    def s(text):
        return struct.pack("<H", len(text)) + text.encode()

    out = struct.pack("<f", 0.2) + struct.pack("<HHH", 256, 256, 0) + struct.pack("<H", 1)
    out += s("BODY") + s("XYC") + struct.pack("<HHH", 2, 1, 1) + s("NOSE") + s("NECK")
    out += struct.pack("<HH", 0, 1) + struct.pack("<HHH", 255, 0, 0)
    out += struct.pack("<f", 30.0) + struct.pack("<I", 2) + struct.pack("<H", 2)
    data = np.arange(2 * 2 * 2 * 2, dtype="<f4")
    conf = np.array([1, 0.5, 0, 1, 1, 1, 0.25, 0], dtype="<f4")
    with open(os.path.join(OUT, "tiny-xyc-2people-v02.pose"), "wb") as f:
        f.write(out + data.tobytes() + conf.tobytes())


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    letter_a()
    essen_two_frames()
    tiny()
