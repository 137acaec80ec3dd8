#!/usr/bin/env python3
"""Pictures of the sample avatar for docs/avatar.md, drawn from assets/avatar/signer.glb with
pygltflib + numpy + matplotlib (the test-only venv: build/pyenv/bin/python scripts/plot_avatar.py).

Writes docs/img/avatar_morphs.png (the face under single morph targets at weight 1, front view,
plus jawOpen from the side) and docs/img/avatar_body.png (bind pose, front and side).
It is a flat-shaded painter's-algorithm projection, not the renderer.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from pygltflib import GLTF2  # noqa: E402

DTYPE = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
NCOMP = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}
LIGHT = np.array([0.35, 0.45, 0.82]) / np.linalg.norm([0.35, 0.45, 0.82])


class Model:
    def __init__(self, path):
        self.gltf = GLTF2().load(str(path))
        self.blob = self.gltf.binary_blob()

    def read(self, index):
        acc = self.gltf.accessors[index]
        n = NCOMP[acc.type]
        dt = DTYPE[acc.componentType]
        if acc.bufferView is not None:
            bv = self.gltf.bufferViews[acc.bufferView]
            out = np.frombuffer(self.blob, dt, acc.count * n, (bv.byteOffset or 0) + (acc.byteOffset or 0))
            out = out.reshape(acc.count, n).astype(np.float64)
        else:
            out = np.zeros((acc.count, n))
        if acc.sparse is not None:
            sp = acc.sparse
            ib = self.gltf.bufferViews[sp.indices.bufferView]
            vb = self.gltf.bufferViews[sp.values.bufferView]
            idx = np.frombuffer(self.blob, DTYPE[sp.indices.componentType], sp.count, ib.byteOffset or 0)
            val = np.frombuffer(self.blob, dt, sp.count * n, vb.byteOffset or 0).reshape(sp.count, n)
            out = out.copy()
            out[idx] = val
        return out

    def triangles(self, meshes, target=None):
        """Triangles (N, 3, 3) in metres and their sRGB colours, morph `target` at weight 1."""
        tris, colours = [], []
        for mesh in self.gltf.meshes:
            if mesh.name not in meshes:
                continue
            for prim in mesh.primitives:
                pos = self.read(prim.attributes.POSITION)
                if target is not None and prim.targets:
                    pos = pos + self.read(prim.targets[target]["POSITION"])
                idx = self.read(prim.indices).astype(np.int64).reshape(-1, 3)
                base = self.gltf.materials[prim.material].pbrMetallicRoughness.baseColorFactor
                tris.append(pos[idx])
                colours.append(np.tile(np.array(base[:3]) ** (1 / 2.2), (len(idx), 1)))
        return np.concatenate(tris), np.concatenate(colours)


def draw(ax, tris, colours, view):
    """Flat-shaded projection: view 'front' looks along -Z, 'side' looks along -X (face to the right)."""
    if view == "front":
        axes, depth, sign = (0, 1), 2, 1.0
    elif view == "top":  # looking down -Y, +Z (the signer's front) up in the picture
        axes, depth, sign = (0, 2), 1, 1.0
    else:
        axes, depth, sign = (2, 1), 0, -1.0
    normal = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    normal /= np.linalg.norm(normal, axis=1)[:, None] + 1e-15
    facing = sign * normal[:, depth] > 0.0
    light = {"front": LIGHT, "top": LIGHT[[0, 2, 1]], "side": LIGHT[[2, 1, 0]] * np.array([-1, 1, 1])}[view]
    shade = np.clip(0.3 + 0.7 * np.clip(normal @ light, 0.0, 1.0), 0.0, 1.0)
    order = np.argsort(sign * tris[:, :, depth].mean(axis=1))
    order = order[facing[order]]
    polys = tris[order][:, :, list(axes)]
    ax.add_collection(PolyCollection(polys, facecolors=np.clip(colours[order] * shade[order][:, None], 0, 1),
                                     edgecolors="none"))
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xticks([])
    ax.set_yticks([])


def main():
    root = Path(__file__).resolve().parent.parent
    model = Model(root / "assets" / "avatar" / "signer.glb")
    head = model.gltf.meshes[[m.name for m in model.gltf.meshes].index("SignerHead")]
    names = head.extras["targetNames"]
    face = {"SignerHead", "SignerEyes", "SignerHair"}
    shown = [None, "jawOpen", "mouthSmileLeft", "eyeBlinkLeft", "browInnerUp", "mouthPucker", "cheekPuff",
             "mouthFunnel", "mouthRollLower", "browDownRight", "noseSneerLeft", "jawLeft", "tongueOut",
             "mouthFrownRight", "eyeWideLeft"]
    fig, axes = plt.subplots(2, 8, figsize=(20, 6.2))
    cells = list(axes.flat)
    for ax, name in zip(cells, shown):
        target = None if name is None else names.index(name)
        tris, colours = model.triangles(face, target)
        draw(ax, tris, colours, "front")
        ax.set_xlim(-0.11, 0.11)
        ax.set_ylim(1.485, 1.71)
        ax.set_title(name or "neutral", fontsize=11)
    tris, colours = model.triangles(face, names.index("jawOpen"))
    draw(cells[-1], tris, colours, "side")
    cells[-1].set_xlim(-0.12, 0.13)
    cells[-1].set_ylim(1.47, 1.73)
    cells[-1].set_title("jawOpen (side)", fontsize=11)
    fig.suptitle("Sample signer: ARKit morph targets at weight 1 (targets = face rig at weight 1 - neutral)")
    fig.tight_layout()
    out = root / "docs" / "img"
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "avatar_morphs.png", dpi=60)

    fig, axes = plt.subplots(1, 3, figsize=(15, 7), gridspec_kw={"width_ratios": [2.2, 1, 1.3]})
    every = {m.name for m in model.gltf.meshes}
    tris, colours = model.triangles(every)
    draw(axes[0], tris, colours, "front")
    axes[0].set_title("bind pose (T-pose), front")
    draw(axes[1], tris, colours, "side")
    axes[1].set_title("side")
    draw(axes[2], tris, colours, "top")
    axes[2].set_xlim(0.64, 0.92)
    axes[2].set_ylim(-0.07, 0.09)
    axes[2].set_title("left hand from above: one capsule per phalanx")
    fig.tight_layout()
    fig.savefig(out / "avatar_body.png", dpi=60)
    print("wrote", out / "avatar_morphs.png", "and", out / "avatar_body.png")


if __name__ == "__main__":
    sys.exit(main())
