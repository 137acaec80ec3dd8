"""Independent evaluation of a glTF animation's joint matrices (pygltflib + numpy), compared with
what signcom-render-check --dump-joints prints for the same file, animation and time.

usage: gltf_oracle.py RENDER_CHECK FILE.glb ANIMATION TIME SKIN
Exit status 0 when every joint matrix agrees within 1e-4 (relative to the matrix scale)."""
import subprocess
import sys

import numpy as np
import pygltflib

COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
SIZE = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def accessor(g, blob, index):
    a = g.accessors[index]
    v = g.bufferViews[a.bufferView]
    n = SIZE[a.type]
    dt = np.dtype(COMPONENT[a.componentType])
    stride = v.byteStride or n * dt.itemsize
    start = (v.byteOffset or 0) + (a.byteOffset or 0)
    out = np.empty((a.count, n), dtype=np.float64)
    for i in range(a.count):
        out[i] = np.frombuffer(blob, dtype=dt, count=n, offset=start + i * stride)
    return out


def quat_to_mat(q):
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def slerp(a, b, u):
    d = np.dot(a, b)
    if d < 0:
        b, d = -b, -d
    if d > 0.9995:
        r = a + u * (b - a)
        return r / np.linalg.norm(r)
    th = np.arccos(d)
    return (np.sin((1 - u) * th) * a + np.sin(u * th) * b) / np.sin(th)


def sample(times, values, path, interp, t):
    t = min(max(t, times[0]), times[-1])
    k = max(0, min(np.searchsorted(times, t, side="right") - 1, len(times) - 2))
    if len(times) == 1:
        return values[0]
    u = (t - times[k]) / (times[k + 1] - times[k]) if times[k + 1] > times[k] else 0.0
    if interp == "STEP":
        return values[k + 1] if u >= 1 else values[k]
    if path == "rotation":
        return slerp(values[k], values[k + 1], u)
    return values[k] * (1 - u) + values[k + 1] * u


def main():
    tool, path, anim_name, t, skin_index = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), int(sys.argv[5])
    g = pygltflib.GLTF2().load(path)
    blob = g.binary_blob()
    trs = {}
    for i, n in enumerate(g.nodes):
        trs[i] = [np.array(n.translation or [0, 0, 0], float), np.array(n.rotation or [0, 0, 0, 1], float),
                  np.array(n.scale or [1, 1, 1], float)]
    anim = next(a for a in g.animations if a.name == anim_name)
    duration = max(accessor(g, blob, s.input).max() for s in anim.samplers)
    t = min(t, duration)
    for ch in anim.channels:
        s = anim.samplers[ch.sampler]
        times = accessor(g, blob, s.input)[:, 0]
        values = accessor(g, blob, s.output)
        slot = {"translation": 0, "rotation": 1, "scale": 2}.get(ch.target.path)
        if slot is None:
            continue
        trs[ch.target.node][slot] = sample(times, values, ch.target.path, s.interpolation, t)
    parent = {}
    for i, n in enumerate(g.nodes):
        for c in n.children or []:
            parent[c] = i
    cache = {}

    def world(i):
        if i in cache:
            return cache[i]
        tt, r, sc = trs[i]
        m = np.eye(4)
        m[:3, :3] = quat_to_mat(r) * sc
        m[:3, 3] = tt
        w = world(parent[i]) @ m if i in parent else m
        cache[i] = w
        return w

    skin = g.skins[skin_index]
    ibm = accessor(g, blob, skin.inverseBindMatrices).reshape(-1, 4, 4).transpose(0, 2, 1)
    expected = [world(j) @ ibm[k] for k, j in enumerate(skin.joints)]
    out = subprocess.run([tool, path, "--animation", anim_name, "--time", str(t), "--dump-joints", str(skin_index)],
                         check=True, capture_output=True, text=True).stdout.split("\n")
    rows = [line.split() for line in out if line.strip()]
    if len(rows) != len(expected):
        print(f"joint count: tool {len(rows)}, oracle {len(expected)}")
        return 1
    worst = 0.0
    for k, row in enumerate(rows):
        got = np.array([float(v) for v in row[1:]]).reshape(4, 4).T  # column-major print
        scale = max(1.0, np.abs(expected[k]).max())
        err = np.abs(got - expected[k]).max() / scale
        worst = max(worst, err)
        if err > 1e-4:
            print(f"joint {k} '{row[0]}': error {err:.3g}\nours\n{got}\noracle\n{expected[k]}")
            return 1
    print(f"{len(rows)} joint matrices of skin {skin_index} at t={t}: max relative error {worst:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
