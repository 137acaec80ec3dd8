"""Independent check of the committed sample avatar (assets/avatar/signer.glb) with pygltflib and
numpy: GLB container, skin joints and fingers, ARKit target names, skin weights summing to 1,
POSITION bounds, sparse morph targets inside their buffers.

Usage: python test_synth_avatar.py BUILD_DIR SOURCE_DIR
"""

import struct
import sys
from pathlib import Path

import numpy as np
from pygltflib import GLTF2

ARKIT = """eyeBlinkLeft eyeLookDownLeft eyeLookInLeft eyeLookOutLeft eyeLookUpLeft eyeSquintLeft eyeWideLeft
eyeBlinkRight eyeLookDownRight eyeLookInRight eyeLookOutRight eyeLookUpRight eyeSquintRight eyeWideRight
jawForward jawLeft jawRight jawOpen mouthClose mouthFunnel mouthPucker mouthLeft mouthRight mouthSmileLeft
mouthSmileRight mouthFrownLeft mouthFrownRight mouthDimpleLeft mouthDimpleRight mouthStretchLeft
mouthStretchRight mouthRollLower mouthRollUpper mouthShrugLower mouthShrugUpper mouthPressLeft
mouthPressRight mouthLowerDownLeft mouthLowerDownRight mouthUpperUpLeft mouthUpperUpRight browDownLeft
browDownRight browInnerUp browOuterUpLeft browOuterUpRight cheekPuff cheekSquintLeft cheekSquintRight
noseSneerLeft noseSneerRight tongueOut""".split()

DTYPE = {5121: np.uint8, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def main():
    glb_path = Path(sys.argv[2]) / "assets" / "avatar" / "signer.glb"
    raw = glb_path.read_bytes()
    magic, version, length = struct.unpack_from("<4sII", raw, 0)
    check(magic == b"glTF" and version == 2 and length == len(raw), "GLB header")

    gltf = GLTF2().load(str(glb_path))
    blob = gltf.binary_blob()
    check(gltf.asset.version == "2.0", "asset version")

    def view_bytes(index, offset, nbytes):
        bv = gltf.bufferViews[index]
        start = (bv.byteOffset or 0) + offset
        check(offset + nbytes <= bv.byteLength, f"bufferView {index} too short")
        check(start + nbytes <= len(blob), f"bufferView {index} outside the buffer")
        return blob[start:start + nbytes]

    def read(index):
        acc = gltf.accessors[index]
        n = NCOMP[acc.type]
        dt = DTYPE[acc.componentType]
        if acc.bufferView is not None:
            data = np.frombuffer(view_bytes(acc.bufferView, acc.byteOffset or 0, acc.count * n * np.dtype(dt).itemsize), dt)
            out = data.reshape(acc.count, n).astype(np.float64)
        else:
            out = np.zeros((acc.count, n))
        if acc.sparse is not None:
            sp = acc.sparse
            idt = DTYPE[sp.indices.componentType]
            idx = np.frombuffer(view_bytes(sp.indices.bufferView, sp.indices.byteOffset or 0,
                                           sp.count * np.dtype(idt).itemsize), idt)
            val = np.frombuffer(view_bytes(sp.values.bufferView, sp.values.byteOffset or 0,
                                           sp.count * n * np.dtype(dt).itemsize), dt).reshape(sp.count, n)
            check(np.all(idx < acc.count) and np.all(np.diff(idx.astype(np.int64)) > 0), "sparse indices")
            out[idx] = val
        return out

    # Skin: one skin, all joints named, fingers of both hands, eyes.
    check(len(gltf.skins) == 1, "one skin")
    skin = gltf.skins[0]
    names = [gltf.nodes[j].name for j in skin.joints]
    check(len(names) >= 60 and len(set(names)) == len(names), f"{len(names)} unique joints")
    for side in ("Left", "Right"):
        for finger in ("Thumb", "Index", "Middle", "Ring", "Pinky"):
            for k in (1, 2, 3):
                check(f"{side}Hand{finger}{k}" in names, f"{side}Hand{finger}{k}")
        check(f"{side}Eye" in names, f"{side}Eye")
    ibm = read(skin.inverseBindMatrices).reshape(-1, 4, 4)  # column-major: rows are columns
    check(ibm.shape[0] == len(names), "one inverse bind matrix per joint")
    # World bind positions from node translations; IBM translation must be their negation.
    parent = {}
    for i, node in enumerate(gltf.nodes):
        for c in node.children or []:
            parent[c] = i
    def world(j):
        p = np.zeros(3)
        while j is not None:
            p += np.array(gltf.nodes[j].translation or [0, 0, 0])
            j = parent.get(j)
        return p
    for k, j in enumerate(skin.joints):
        check(np.allclose(ibm[k][3][:3], -world(j), atol=1e-6), f"inverse bind matrix of {names[k]}")
    head_height = world(skin.joints[names.index("Head")])[1]
    check(1.2 < head_height < 2.0, f"Head at {head_height} m: the file must be in metres")

    triangles = 0
    head = None
    for mesh in gltf.meshes:
        if mesh.name == "SignerHead":
            head = mesh
        for prim in mesh.primitives:
            pos_acc = gltf.accessors[prim.attributes.POSITION]
            check(pos_acc.min is not None and pos_acc.max is not None, f"{mesh.name} POSITION min/max")
            pos = read(prim.attributes.POSITION)
            check(np.all(pos >= np.array(pos_acc.min) - 1e-6) and np.all(pos <= np.array(pos_acc.max) + 1e-6),
                  f"{mesh.name} POSITION inside min/max")
            weights = read(prim.attributes.WEIGHTS_0)
            joints = read(prim.attributes.JOINTS_0)
            check(np.all(np.abs(weights.sum(axis=1) - 1.0) < 1e-3), f"{mesh.name} weights sum to 1")
            check(np.all(weights >= 0.0), f"{mesh.name} weights non-negative")
            check(np.all(joints < len(names)), f"{mesh.name} joint indices")
            idx = read(prim.indices)
            check(np.all(idx < len(pos)), f"{mesh.name} indices")
            triangles += len(idx) // 3
    check(triangles <= 60000, f"{triangles} triangles")

    check(head is not None, "SignerHead mesh")
    target_names = head.extras.get("targetNames")
    check(target_names == ARKIT, "targetNames are the ARKit 52 in order")
    check(len(head.weights) == len(ARKIT), "default weights")
    skin_prim = head.primitives[0]
    check(len(skin_prim.targets) >= 50, "at least 50 morph targets")
    pos = read(skin_prim.attributes.POSITION)
    jaw = read(skin_prim.targets[ARKIT.index("jawOpen")]["POSITION"])
    chin = np.argmax(np.linalg.norm(jaw, axis=1))
    check(jaw[chin][1] < -0.02, "jawOpen lowers the chin by centimetres")
    check(pos[chin][2] > world(skin.joints[names.index("Head")])[2], "the largest jawOpen motion is on the face")
    for k, name in enumerate(ARKIT):
        acc = gltf.accessors[skin_prim.targets[k]["POSITION"]]
        check(acc.min is not None and acc.max is not None, f"{name} target POSITION min/max")
    print(f"ok: {len(names)} joints, {triangles} triangles, {len(skin_prim.targets)} morph targets")


if __name__ == "__main__":
    main()
