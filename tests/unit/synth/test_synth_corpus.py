#!/usr/bin/env python3
"""The committed sample corpus (assets/corpus) read by independent readers from PyPI: c3d for the
C3D, pympi-ling for the EAF, bvh for the BVH hierarchy (frames parsed with numpy). Checks shape
(joints, markers, rates, frame counts, tiers), coverage (every gloss twice, in two takes), capture
artefacts (dropouts), the face markers riding on the BVH's head, and the size budget.

Usage: test_synth_corpus.py BUILD_DIR SOURCE_DIR
"""
import collections
import os
import sys
import tomllib
import warnings

import c3d
import numpy as np
import pympi
from bvh import Bvh

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def rot(axis, deg):
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    if axis == "X":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "Y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def main():
    src = sys.argv[2] if len(sys.argv) > 2 else "."
    corpus = os.path.join(src, "assets", "corpus")
    manifest = tomllib.load(open(os.path.join(corpus, "corpus.toml"), "rb"))
    check(manifest["corpus"]["rate"] == 100.0, "manifest rate 100")
    takes = manifest["take"]
    check(len(takes) >= 4, "three signing takes and the face-training take")

    total = sum(os.path.getsize(os.path.join(corpus, f)) for f in os.listdir(corpus))
    print(f"assets/corpus: {total} bytes")
    check(total <= 30 * 1000 * 1000, "assets/corpus at most 30 MB")

    gloss_takes = collections.defaultdict(set)
    gloss_count = collections.Counter()
    weight_max = {}  # take name -> per-blendshape maximum weight
    weight_names = []
    for t in takes:
        name = t["name"]
        # BVH: hierarchy with the bvh package, frames with numpy.
        text = open(os.path.join(corpus, t["bvh"])).read()
        mocap = Bvh(text)
        joints = mocap.get_joints_names()
        check(len(joints) >= 60, f"{name}: >= 60 joints (found {len(joints)})")
        check(abs(mocap.frame_time - 0.01) < 1e-9, f"{name}: 100 Hz")
        for j in joints:
            check(mocap.joint_channels(j)[-3:] == ["Zrotation", "Xrotation", "Yrotation"], f"{name}: {j} channels ZXY")
        frames = np.loadtxt(text[text.index("Frame Time:"):].split("\n", 1)[1].splitlines())
        check(frames.shape[0] == mocap.nframes, f"{name}: frame lines == Frames")
        channel_count = sum(len(mocap.joint_channels(j)) for j in joints)
        check(frames.shape[1] == channel_count, f"{name}: values per frame == channels")
        for n in ("LeftEye", "RightEye", "RightHandThumb3", "LeftHandPinky3", "Spine2", "Neck"):
            check(n in joints, f"{name}: joint {n}")

        # C3D with the c3d package.
        with open(os.path.join(corpus, t["c3d"]), "rb") as h, warnings.catch_warnings():
            warnings.simplefilter("ignore")
            reader = c3d.Reader(h)
            labels = [s.strip() for s in reader.point_labels]
            check(reader.point_used == 43, f"{name}: 43 markers")
            check(labels[0] == "UpperNose", f"{name}: UpperNose first")
            check(reader.point_rate == 100.0, f"{name}: C3D 100 Hz")
            check(reader.frame_count == mocap.nframes, f"{name}: C3D frames == BVH frames")
            pts = np.array([p[:, :4] for _, p, _ in reader.read_frames()])
        invalid = pts[:, :, 3] < 0
        check(invalid.sum() > 0, f"{name}: marker dropouts present")
        check(not invalid[:, 0].any(), f"{name}: the reference marker never drops out")

        # The face rides on the head: UpperNose stays 8-16 cm from the BVH's Head joint.
        chain = []
        j = "Head"
        while True:
            chain.insert(0, j)
            if mocap.joint_parent_index(j) < 0:
                break
            j = mocap.joint_parent(j).name
        starts = {}
        col = 0
        for jn in joints:
            starts[jn] = col
            col += len(mocap.joint_channels(jn))
        dists = []
        for f in range(0, frames.shape[0], 25):
            r = np.eye(3)
            p = np.zeros(3)
            for jn in chain:
                off = np.array(mocap.joint_offset(jn), dtype=float)
                chans = mocap.joint_channels(jn)
                vals = frames[f, starts[jn]:starts[jn] + len(chans)]
                lr = np.eye(3)
                for ch, v in zip(chans, vals):
                    if ch.endswith("position"):
                        off["XYZ".index(ch[0])] = v
                    else:
                        lr = lr @ rot(ch[0], v)
                p = p + r @ off if jn != chain[0] else off
                r = r @ lr
            dists.append(np.linalg.norm(pts[f, 0, :3] / 10.0 - p))
        check(8.0 < min(dists) and max(dists) < 16.0, f"{name}: UpperNose-Head distance {min(dists):.2f}..{max(dists):.2f} cm")

        # EAF with pympi.
        eaf = pympi.Elan.Eaf(os.path.join(corpus, t["eaf"]))
        tiers = eaf.get_tier_names()
        for tier in ("RH-gloss", "LH-gloss", "Face", "Gaze", "Phonetic", "GramClass"):
            check(tier in tiers, f"{name}: tier {tier}")
        rh = eaf.get_annotation_data_for_tier("RH-gloss")
        gc = eaf.get_ref_annotation_data_for_tier("GramClass")
        check(len(gc) == len(rh), f"{name}: one GramClass per RH-gloss")
        cv = eaf.get_cv_entries("GramClassCV") if "GramClassCV" in eaf.controlled_vocabularies else {}
        values = {v[0][0][0] for v in cv.values()} if cv else set()
        check(all(a[2] in values for a in gc), f"{name}: GramClass values in the controlled vocabulary")
        check(eaf.linguistic_types["gramclass"]["CONSTRAINTS"] == "Symbolic_Association", f"{name}: gramclass type")
        for s, e, v in rh:
            gloss_takes[v].add(name)
            gloss_count[v] += 1

        # Weights CSV: one row per frame, frame,time + 52 ARKit names.
        rows = open(os.path.join(corpus, t["face_weights"])).read().splitlines()
        check(len(rows) == mocap.nframes + 1, f"{name}: weights rows")
        check(len(rows[0].split(",")) == 54 and "jawOpen" in rows[0], f"{name}: weights header")
        weight_names = rows[0].split(",")[2:]
        weight_max[name] = np.loadtxt(rows[1:], delimiter=",", ndmin=2)[:, 2:].max(axis=0)

    # Face-training coverage: every blendshape that a signing take uses (above 0.2) reaches 0.5 in
    # the face-training take, so a face model trained on it has seen that blendshape's deformation.
    training = weight_max.get("face_training")
    check(training is not None, "face_training weights")
    if training is not None:
        for take, wmax in weight_max.items():
            if take == "face_training":
                continue
            for i, n in enumerate(weight_names):
                if wmax[i] > 0.2:
                    check(training[i] >= 0.5, f"face_training reaches {n} >= 0.5 (max {training[i]:.3f}; {take} uses {wmax[i]:.3f})")
        print(f"face_training: {int((training >= 0.5).sum())} of {len(training)} blendshapes reach 0.5")

    check(len(gloss_takes) >= 40 + 26, f"vocabulary of 66+ glosses (found {len(gloss_takes)})")
    for g, ts in gloss_takes.items():
        check(len(ts) >= 2 and gloss_count[g] >= 2, f"gloss {g} twice in two takes ({gloss_count[g]}, {sorted(ts)})")
    print(f"{len(takes)} takes, {len(gloss_takes)} glosses, {sum(gloss_count.values())} gloss annotations")
    if failures:
        print(f"{len(failures)} failures")
        sys.exit(1)
    print("ok")


if __name__ == "__main__":
    main()
