#!/usr/bin/env python3
"""The pictures of docs/pose-import.md: a real signer's keypoints beside the avatar the pose solver
drives, frame by frame.

For each example, the top row draws the source keypoints of the .pose file (pose-format's own reader,
not the project's) and the bottom row is the frame `signcom-player` rendered at the same instant of
the sign (its plan JSON gives where the sign starts and how much of it was trimmed). Usage (from
scripts/pose-pictures.sh, which renders the clips first):

  pose_pictures.py OUT.png --pose FILE.pose --video CLIP.y4m --plan CLIP.json --gloss G [--columns N]
  pose_pictures.py OUT.png --letters DIR ...   (several signs, one column each at the sign's middle)
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw
from pose_format import Pose

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests/eval"))
from signcom_eval.video import read_y4m  # noqa: E402  (the evaluation kit's reader of the player's y4m)

CELL = 240
BG = (250, 250, 250)
BODY = (40, 90, 200)
LEFT = (220, 120, 20)
RIGHT = (20, 150, 60)
FACE = (150, 150, 150)


def components(pose):
    """name -> (first point index, point names, limbs) of the pose's header."""
    out, first = {}, 0
    for c in pose.header.components:
        out[c.name] = (first, list(c.points), list(c.limbs))
        first += len(c.points)
    return out


# The body points drawn and framed: the arms and the trunk (the legs and the face's few points add
# nothing; the face has its own landmarks).
UPPER_BODY = {f"{side}_{part}" for side in ("LEFT", "RIGHT") for part in ("SHOULDER", "ELBOW", "WRIST", "HIP")}


def crop_box(pose, comps):
    """A square around the signer's upper body over the whole clip, in source pixels."""
    pts = []
    data = np.asarray(pose.body.data[:, 0, :, :2])
    conf = np.asarray(pose.body.confidence[:, 0, :])
    for name in ("POSE_LANDMARKS", "FACE_LANDMARKS", "LEFT_HAND_LANDMARKS", "RIGHT_HAND_LANDMARKS"):
        if name not in comps:
            continue
        first, names, _ = comps[name]
        sel = [first + i for i, n in enumerate(names) if name != "POSE_LANDMARKS" or n in UPPER_BODY]
        p = data[:, sel, :].reshape(-1, 2)
        c = conf[:, sel].reshape(-1)
        pts.append(p[c > 0.3])
    p = np.concatenate(pts)
    lo, hi = np.percentile(p, 1, 0), np.percentile(p, 99, 0)
    c, half = (lo + hi) / 2, max(hi - lo) * 0.6
    return c[0] - half, c[1] - half, 2 * half


def draw_keypoints(pose, comps, frame, box):
    img = Image.new("RGB", (CELL, CELL), BG)
    d = ImageDraw.Draw(img)
    x0, y0, side = box
    pts = np.asarray(pose.body.data[frame, 0, :, :2])
    conf = np.asarray(pose.body.confidence[frame, 0, :])

    def at(i):
        return ((pts[i, 0] - x0) / side * CELL, (pts[i, 1] - y0) / side * CELL)

    for name, colour, width in (("FACE_LANDMARKS", FACE, 1), ("POSE_LANDMARKS", BODY, 3),
                                ("LEFT_HAND_LANDMARKS", LEFT, 2), ("RIGHT_HAND_LANDMARKS", RIGHT, 2)):
        if name not in comps:
            continue
        first, names, limbs = comps[name]
        if name == "FACE_LANDMARKS":
            for i in range(len(names)):
                if conf[first + i] > 0:
                    x, y = at(first + i)
                    d.point((x, y), fill=colour)
            continue
        for a, b in limbs:
            if name == "POSE_LANDMARKS" and not (names[a] in UPPER_BODY and names[b] in UPPER_BODY):
                continue
            if conf[first + a] > 0 and conf[first + b] > 0:
                d.line([at(first + a), at(first + b)], fill=colour, width=width)
    return img


def render_cell(frames, index):
    index = max(0, min(len(frames) - 1, index))
    img = Image.fromarray(frames[index])
    return img.resize((CELL, CELL), Image.BILINEAR)


def sign_times(plan, gloss, rate=100.0):
    """(start_s, source seconds at start_s, played seconds) of the first sign `gloss` in the plan; the
    sign's frames are at the pack's rate from the start of its .pose file."""
    for s in plan["signs"]:
        if s["gloss"] == gloss:
            return s["start_s"], s["frame_in"] / rate + s["trim_in_s"], s["end_s"] - s["start_s"]
    sys.exit(f"pose_pictures: {gloss} is not in the plan")


def label(img, text):
    ImageDraw.Draw(img).text((6, 4), text, fill=(0, 0, 0))
    return img


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--pose", action="append", required=True)
    ap.add_argument("--gloss", action="append", required=True)
    ap.add_argument("--video", required=True)
    ap.add_argument("--plan", required=True)
    ap.add_argument("--fps", type=float, default=25.0)
    ap.add_argument("--columns", type=int, default=6)
    a = ap.parse_args()
    if len(a.pose) != len(a.gloss):
        sys.exit("pose_pictures: one --gloss per --pose")
    frames, _ = read_y4m(a.video)
    plan = json.load(open(a.plan))
    cells = []  # (keypoints, rendered, caption)
    for path, gloss in zip(a.pose, a.gloss):
        pose = Pose.read(open(path, "rb").read())
        comps = components(pose)
        box = crop_box(pose, comps)
        fps = float(pose.body.fps)
        start, src_at_start, played = sign_times(plan, gloss)
        # One sign: columns spread over what was played; several: each sign's middle.
        ts = [src_at_start + played * (i + 0.5) / a.columns for i in range(a.columns)] if len(a.pose) == 1 \
            else [src_at_start + played / 2]
        for t in ts:
            src = min(int(round(t * fps)), pose.body.data.shape[0] - 1)
            out = int(round((start + t - src_at_start) * a.fps))
            cells.append((draw_keypoints(pose, comps, src, box), render_cell(frames, out),
                          f"{gloss} {t:.2f} s" if len(a.pose) == 1 else gloss))
    sheet = Image.new("RGB", (CELL * len(cells), CELL * 2), BG)
    for i, (k, r, caption) in enumerate(cells):
        sheet.paste(label(k, caption), (i * CELL, 0))
        sheet.paste(r, (i * CELL, CELL))
    sheet.convert("P", palette=Image.ADAPTIVE, colors=256).save(a.out, optimize=True)
    print(f"wrote {a.out} ({len(cells)} columns)")


if __name__ == "__main__":
    main()
