#!/usr/bin/env python3
"""Skeleton plots of a few signs of the sample corpus (docs/img/corpus_signs.png).

Reads a take's BVH with the PyPI `bvh` package (hierarchy) and numpy (frames), its EAF with pympi,
computes joint positions by forward kinematics (channels Zrotation Xrotation Yrotation: R = Rz Rx Ry)
and draws, for each chosen sign, the front view of the signer at the middle of the sign with the
right wrist's path over the whole sign. Run with the test venv:
    build/pyenv/bin/python scripts/plot_corpus.py [CORPUS_DIR] [OUT.png]
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pympi  # noqa: E402
from bvh import Bvh  # noqa: E402


def rot(axis, deg):
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    if axis == "X":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "Y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


class Take:
    def __init__(self, path):
        text = open(path).read()
        mocap = Bvh(text)
        self.names = mocap.get_joints_names()
        self.parent = [self.names.index(mocap.joint_parent(n).name) if mocap.joint_parent_index(n) >= 0 else -1
                       for n in self.names]
        self.offsets = np.array([mocap.joint_offset(n) for n in self.names], dtype=float)
        self.channels = [mocap.joint_channels(n) for n in self.names]
        body = text[text.index("Frame Time:"):].split("\n", 1)[1]
        self.frames = np.loadtxt(body.splitlines())
        self.frame_time = mocap.frame_time

    def positions(self, f):
        row = self.frames[f]
        col = 0
        pos = np.zeros((len(self.names), 3))
        glob = [None] * len(self.names)
        for j, n in enumerate(self.names):
            r = np.eye(3)
            t = self.offsets[j].copy()
            for ch in self.channels[j]:
                v = row[col]
                col += 1
                if ch.endswith("position"):
                    t["XYZ".index(ch[0])] = v
                else:
                    r = r @ rot(ch[0], v)
            p = self.parent[j]
            if p < 0:
                glob[j] = r
                pos[j] = t
            else:
                glob[j] = glob[p] @ r
                pos[j] = pos[p] + glob[p] @ t
        return pos


def main():
    corpus = sys.argv[1] if len(sys.argv) > 1 else "assets/corpus"
    out = sys.argv[2] if len(sys.argv) > 2 else "docs/img/corpus_signs.png"
    wanted = [("take02", "DEMANDER"), ("take02", "QUOI"), ("take01", "COCKTAIL"), ("take02", "GRAND"),
              ("take02", "AIMER"), ("take01", "F")]
    takes = {}
    fig, axes = plt.subplots(1, len(wanted), figsize=(2.4 * len(wanted), 3.6))
    for ax, (take, gloss) in zip(axes, wanted):
        if take not in takes:
            takes[take] = (Take(os.path.join(corpus, take + ".bvh")),
                           pympi.Elan.Eaf(os.path.join(corpus, take + ".eaf")))
        bvh, eaf = takes[take]
        spans = [(s, e) for s, e, v in eaf.get_annotation_data_for_tier("RH-gloss") if v == gloss]
        s, e = spans[0]
        f0, f1 = int(round(s / 10)), int(round(e / 10))
        mid = bvh.positions((f0 + f1) // 2)
        for j, p in enumerate(bvh.parent):
            if p >= 0 and "Leg" not in bvh.names[j] and "Foot" not in bvh.names[j] and "Toe" not in bvh.names[j]:
                ax.plot([mid[p, 0], mid[j, 0]], [mid[p, 1], mid[j, 1]], "-", color="#334", lw=1.2)
        rh = bvh.names.index("RightHand")
        lh = bvh.names.index("LeftHand")
        path_r = np.array([bvh.positions(f)[rh] for f in range(f0, f1, 2)])
        path_l = np.array([bvh.positions(f)[lh] for f in range(f0, f1, 2)])
        ax.plot(path_r[:, 0], path_r[:, 1], "-", color="#d33", lw=1.5, label="right wrist")
        ax.plot(path_l[:, 0], path_l[:, 1], "-", color="#36c", lw=1.0, label="left wrist")
        ax.set_title(f"{gloss}\n{take} {s}-{e} ms", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(-55, 55)
        ax.set_ylim(85, 175)
        ax.axis("off")
    axes[0].legend(loc="lower left", fontsize=7)
    fig.suptitle("Synthetic sample corpus: signer seen from the front (viewer's left = signer's right)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print("wrote", out)


if __name__ == "__main__":
    main()
