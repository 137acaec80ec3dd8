#!/usr/bin/env python3
"""Compares `signcom-dbtool inspect FILE.pose --json --frame N` with the independent reader
`pose-format` (PyPI, the format's own Python package) on every committed .pose file.

Usage: pose_compare.py SIGNCOM_DBTOOL SOURCE_DIR

For each file: version, dimensions, fps, frame and people counts, the components (name, point
format, point names, limbs, colour count), the mean confidence and mean x/y/z of each component
over all frames, and every point of the first, a middle and the last frame. pose-format's
NumpyPoseBody masks the points of confidence 0; the comparison uses the stored values under the
mask (`data.data`), as our reader keeps them. Points are compared exactly (both read float32);
means within a relative 1e-9 (float64 sums in another order). Exits 1 on any difference.
"""

import glob
import json
import math
import os
import subprocess
import sys

import numpy as np
from pose_format import Pose

MEAN_RELATIVE = 1e-9


def files(source_dir):
    out = sorted(glob.glob(os.path.join(source_dir, "assets/lexicon/sgg/*.pose")))
    out += sorted(glob.glob(os.path.join(source_dir, "assets/lexicon/fingerspelling/ase/*.pose")))
    out.append(os.path.join(source_dir, "tests/data/pose/mediapipe.pose"))
    return out


def inspect(dbtool, path, frame):
    run = subprocess.run([dbtool, "inspect", path, "--json", "--frame", str(frame)], capture_output=True,
                         text=True, check=False)
    if run.returncode != 0:
        raise RuntimeError(f"{path}: signcom-dbtool exited {run.returncode}: {run.stderr.strip()}")
    return json.loads(run.stdout)


def close(a, b):
    return math.isclose(a, b, rel_tol=MEAN_RELATIVE, abs_tol=MEAN_RELATIVE)


def compare(dbtool, path):
    """Returns a list of differences (empty when the two readers agree)."""
    with open(path, "rb") as f:
        pose = Pose.read(f.read())
    header, body = pose.header, pose.body
    data = np.asarray(body.data.data, dtype=np.float32)  # (frames, people, points, dims), unmasked
    conf = np.asarray(body.confidence, dtype=np.float32)  # (frames, people, points)
    frames = data.shape[0]
    diffs = []

    def expect(what, ours, theirs):
        if ours != theirs:
            diffs.append(f"{what}: ours {ours!r}, pose-format {theirs!r}")

    for frame in sorted({0, frames // 2, frames - 1}):
        j = inspect(dbtool, path, frame)
        expect("version", j["version"], round(header.version, 3))
        expect("width", j["width"], header.dimensions.width)
        expect("height", j["height"], header.dimensions.height)
        expect("depth", j["depth"], header.dimensions.depth)
        expect("fps", float(j["fps"]), float(body.fps))
        expect("frames", j["frames"], frames)
        expect("people", j["people"], data.shape[1])
        expect("points", j["points"], data.shape[2])
        expect("dims", j["dims"], data.shape[3])
        expect("component count", len(j["components"]), len(header.components))
        first = 0
        for ours, theirs in zip(j["components"], header.components):
            name = theirs.name
            n = len(theirs.points)
            expect(f"{name}: name", ours["name"], name)
            expect(f"{name}: format", ours["format"], theirs.format)
            expect(f"{name}: points", ours["points"], n)
            expect(f"{name}: point names", ours["point_names"], list(theirs.points))
            expect(f"{name}: limbs", [tuple(limb) for limb in ours["limbs"]],
                   [tuple(int(v) for v in limb) for limb in theirs.limbs])
            expect(f"{name}: colours", ours["colors"], len(theirs.colors))
            part = data[:, :, first:first + n, :].astype(np.float64)
            part_conf = conf[:, :, first:first + n].astype(np.float64)
            mean_conf = float(part_conf.mean())
            if not close(ours["mean_confidence"], mean_conf):
                diffs.append(f"{name}: mean confidence ours {ours['mean_confidence']!r}, "
                             f"pose-format {mean_conf!r}")
            mean = [float(v) for v in part.reshape(-1, part.shape[-1]).mean(axis=0)]
            if len(ours["mean"]) != len(mean) or not all(close(a, b) for a, b in zip(ours["mean"], mean)):
                diffs.append(f"{name}: mean ours {ours['mean']!r}, pose-format {mean!r}")
            theirs_frame = np.concatenate([data[frame, :, first:first + n, :],
                                           conf[frame, :, first:first + n, None]], axis=-1)
            ours_frame = np.asarray(ours["frame_points"], dtype=np.float64)
            if ours_frame.shape != theirs_frame.shape:
                diffs.append(f"{name}: frame {frame} shape ours {ours_frame.shape}, "
                             f"pose-format {theirs_frame.shape}")
            elif not np.array_equal(ours_frame, theirs_frame.astype(np.float64)):
                p, k, c = np.argwhere(ours_frame != theirs_frame)[0]
                diffs.append(f"{name}: frame {frame} person {p} point {theirs.points[k]} value {c}: "
                             f"ours {ours_frame[p, k, c]!r}, pose-format {float(theirs_frame[p, k, c])!r}")
            first += n
        if diffs:
            break
    return diffs


def main():
    dbtool, source_dir = sys.argv[1], sys.argv[2]
    paths = files(source_dir)
    if len(paths) < 31:
        print(f"pose_compare.py: expected 31 committed .pose files, found {len(paths)}", file=sys.stderr)
        return 1
    failed = 0
    for path in paths:
        diffs = compare(dbtool, path)
        rel = os.path.relpath(path, source_dir)
        if diffs:
            failed += 1
            print(f"{rel}: {len(diffs)} differences", file=sys.stderr)
            for d in diffs[:10]:
                print("  " + d, file=sys.stderr)
        else:
            print(f"{rel}: agrees")
    print(f"{len(paths) - failed} of {len(paths)} files agree with pose-format")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
