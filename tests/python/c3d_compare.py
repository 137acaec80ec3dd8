"""Compares a C3D file read by the independent Python reader `c3d` (PyPI) with a text dump of ours.

Usage: c3d_compare.py FILE.c3d DUMP.txt
DUMP.txt: a line "frames markers", then one line per (frame, marker), frame-major:
"valid x y z residual". Exits 0 when every sample agrees (validity exactly; x, y, z and residual
within 1e-3 mm), 1 otherwise, printing the first few differences.
"""

import sys

import c3d
import numpy as np

TOLERANCE_MM = 1e-3


def main() -> int:
    c3d_path, dump_path = sys.argv[1], sys.argv[2]
    with open(dump_path) as f:
        frames, markers = (int(v) for v in f.readline().split())
        ours = np.loadtxt(f, ndmin=2).reshape(frames, markers, 5)
    with open(c3d_path, "rb") as f:
        reader = c3d.Reader(f)
        theirs = np.stack([points[:, :4] for _, points, _ in reader.read_frames()])
    if theirs.shape[:2] != (frames, markers):
        print(f"shape: ours {(frames, markers)}, c3d {theirs.shape[:2]}")
        return 1
    valid_theirs = theirs[:, :, 3] >= 0
    valid_ours = ours[:, :, 0] != 0
    bad = 0
    for f_i, m_i in zip(*np.nonzero(valid_theirs != valid_ours)):
        bad += 1
        if bad <= 5:
            print(f"frame {f_i} marker {m_i}: valid ours {valid_ours[f_i, m_i]}, "
                  f"c3d {valid_theirs[f_i, m_i]}")
    diff = np.abs(ours[:, :, 1:5] - theirs[:, :, 0:4])
    diff[~valid_theirs] = 0.0
    worst = float(diff.max()) if diff.size else 0.0
    version = getattr(c3d, "__version__", "?")
    print(f"{c3d_path}: {frames} frames x {markers} markers, c3d {version}, "
          f"{int((~valid_theirs).sum())} invalid, worst difference {worst:.3g} mm")
    if worst > TOLERANCE_MM:
        f_i, m_i, k = np.unravel_index(int(diff.argmax()), diff.shape)
        print(f"worst at frame {f_i} marker {m_i} component {k}")
        bad += 1
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
