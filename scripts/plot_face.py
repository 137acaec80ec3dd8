#!/usr/bin/env python3
"""Plots of the face model (docs/face.md) from `signcom-dbtool face-eval`:

    signcom-dbtool face-eval PACK --manifest assets/corpus/corpus.toml --json \
        --sweep 25,50,100,200,400,800 --trace /tmp/face_trace.csv > /tmp/face_eval.json
    build/pyenv/bin/python scripts/plot_face.py /tmp/face_eval.json /tmp/face_trace.csv docs/img

writes face_trace.png (predicted against true weights over time for a few blendshapes of the
held-out take) and face_rmse_vs_m.png (held-out RMSE of the sparse GP against M, with the exact GP
and RBF interpolation of the same run).
"""
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SHAPES = ["jawOpen", "eyeBlinkLeft", "browInnerUp", "mouthSmileLeft"]


def main() -> int:
    ev = json.loads(Path(sys.argv[1]).read_text())
    out = Path(sys.argv[3])
    out.mkdir(parents=True, exist_ok=True)

    lines = Path(sys.argv[2]).read_text().splitlines()
    take = lines[0].removeprefix("# take ").strip()
    rows = list(csv.DictReader(lines[1:]))
    t = [int(r["frame"]) / 100.0 for r in rows]
    fig, axes = plt.subplots(len(SHAPES), 1, figsize=(10, 7), sharex=True)
    for ax, name in zip(axes, SHAPES):
        ax.plot(t, [float(r["true_" + name]) for r in rows], color="black", lw=1.2, label="true")
        ax.plot(t, [float(r["pred_" + name]) for r in rows], color="tab:red", lw=0.9, label="sparse GP")
        ax.set_ylabel(name, fontsize=8)
        ax.set_ylim(-0.05, 1.05)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel(f"time in held-out take '{take}' (s)")
    fig.suptitle("Face markers to blendshape weights: sparse online GP on a take it never saw")
    fig.tight_layout()
    fig.savefig(out / "face_trace.png", dpi=90)

    sweep = ev["sweep"]
    ms = [r["basis"] for r in sweep]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(ms, [r["rmse"] for r in sweep], "o-", color="tab:red", label="sparse GP, held-out frames")
    ax.plot(ms, [r["take_rmse"] for r in sweep], "s-", color="tab:orange", label="sparse GP, held-out takes")
    ax.plot(ms, [r["rbf_rmse"] for r in sweep], "o--", color="tab:blue", label="RBF (M centres), held-out frames")
    ax.plot(ms, [r["rbf_take_rmse"] for r in sweep], "s--", color="tab:cyan", label="RBF (M centres), held-out takes")
    ax.axhline(ev["exact_gp"]["rmse"], color="gray", ls=":", label="exact GP, held-out frames")
    ax.axhline(ev["exact_gp"]["held_out_take"]["rmse"], color="black", ls=":", label="exact GP, held-out takes")
    ax.set_xscale("log")
    ax.set_xlabel("basis vectors M")
    ax.set_ylabel("blendshape weight RMSE")
    ax.legend(fontsize=7)
    ax.set_title("RMSE against M (sample corpus)")
    fig.tight_layout()
    fig.savefig(out / "face_rmse_vs_m.png", dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
