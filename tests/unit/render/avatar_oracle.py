"""Independent reading of glTF avatars (own GLB and accessor reader, the `meshopt` package's
decoder for EXT_meshopt_compression, numpy, Pillow for the images), compared with what
signcom::render::load_avatar made of the same files (render_avatar_dump's output).

usage: avatar_oracle.py RENDER_AVATAR_DUMP FILE.glb...
Checked per file: mesh and primitive counts, vertex, index and morph-target counts; every
position, normal, uv, index and morph delta (dequantised as KHR_mesh_quantization says, in the
mesh's own space); materials' base-colour and normal images (through EXT_texture_webp), normal
scale and KHR_texture_transform; which images are sRGB; every image's pixels; every animation
channel's times and values. Exit status 0 when all agree."""
import io
import json
import os
import struct
import subprocess
import sys
import tempfile

import meshopt
import numpy as np
from PIL import Image

COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
SIZE = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
EXT = "EXT_meshopt_compression"


class Gltf:
    def __init__(self, path):
        data = open(path, "rb").read()
        magic, _, _ = struct.unpack_from("<4sII", data, 0)
        assert magic == b"glTF", f"{path} is not a GLB"
        json_len, _ = struct.unpack_from("<II", data, 12)
        self.doc = json.loads(data[20:20 + json_len])
        at = 20 + json_len
        self.bin = b""
        if at + 8 <= len(data):
            bin_len, _ = struct.unpack_from("<II", data, at)
            self.bin = data[at + 8:at + 8 + bin_len]
        self.views = {}

    def view(self, i):
        """The bytes of bufferView i, decoded when it is compressed; and the decoder's last-place
        unit for filtered views (their results are specified within one unit), else 0."""
        if i not in self.views:
            bv = self.doc["bufferViews"][i]
            ext = bv.get("extensions", {}).get(EXT)
            if ext is not None:
                assert ext["buffer"] == 0
                src = self.bin[ext.get("byteOffset", 0):ext.get("byteOffset", 0) + ext["byteLength"]]
                filt = ext.get("filter", "NONE")
                out = meshopt.decode_gltf_buffer(src, ext["count"], ext["byteStride"], ext["mode"],
                                                 None if filt == "NONE" else filt)
                self.views[i] = (out.tobytes(), filt not in ("NONE", "EXPONENTIAL"))
            else:
                assert bv["buffer"] == 0
                off = bv.get("byteOffset", 0)
                self.views[i] = (self.bin[off:off + bv["byteLength"]], False)
        return self.views[i]

    def accessor(self, i):
        """Accessor i as float64 rows, normalised integers mapped as glTF says; and its tolerance."""
        a = self.doc["accessors"][i]
        dt = np.dtype(COMPONENT[a["componentType"]])
        n = SIZE[a["type"]]
        out = np.zeros((a["count"], n))
        tol = 0.0
        if "bufferView" in a:
            data, filtered = self.view(a["bufferView"])
            stride = self.doc["bufferViews"][a["bufferView"]].get("byteStride") or dt.itemsize * n
            raw = np.ndarray((a["count"], n), dtype=dt, buffer=data, offset=a.get("byteOffset", 0),
                             strides=(stride, dt.itemsize))
            out = raw.astype(np.float64)
            if filtered:
                tol = 1.0
        if "sparse" in a:
            sp = a["sparse"]
            idata, _ = self.view(sp["indices"]["bufferView"])
            vdata, _ = self.view(sp["values"]["bufferView"])
            idx = np.frombuffer(idata, dtype=COMPONENT[sp["indices"]["componentType"]], count=sp["count"],
                                offset=sp["indices"].get("byteOffset", 0))
            vals = np.frombuffer(vdata, dtype=dt, count=sp["count"] * n, offset=sp["values"].get("byteOffset", 0))
            out[idx.astype(np.int64)] = vals.reshape(-1, n)
        if a.get("normalized"):
            if np.issubdtype(dt, np.signedinteger):
                m = float(np.iinfo(dt).max)
                out = np.maximum(out / m, -1.0)
            else:
                m = float(np.iinfo(dt).max)
                out = out / m
            tol = tol / m
        return out, tol + 1e-6

    def texture_image(self, t):
        tex = self.doc["textures"][t]
        webp = tex.get("extensions", {}).get("EXT_texture_webp")
        return webp["source"] if webp is not None else tex["source"]

    def image_bytes(self, i):
        img = self.doc["images"][i]
        return self.view(img["bufferView"])[0]


def read_manifest(directory):
    rows = [line.split() for line in open(os.path.join(directory, "manifest.txt"))]
    return rows


def raw(directory, name, dtype, cols):
    return np.fromfile(os.path.join(directory, name), dtype=dtype).astype(np.float64).reshape(-1, cols)


def compare(what, got, want, tol, problems):
    if got.shape != want.shape:
        problems.append(f"{what}: shape {got.shape}, oracle {want.shape}")
        return 0.0
    if got.size == 0:
        return 0.0
    err = np.abs(got - want).max()
    if err > tol:
        k = int(np.abs(got - want).reshape(len(got), -1).max(axis=1).argmax())
        problems.append(f"{what}: max error {err:.3g} > {tol:.3g} (row {k}: ours {got[k]}, oracle {want[k]})")
    return err


def check_file(tool, path):
    g = Gltf(path)
    problems = []
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run([tool, path, d], capture_output=True, text=True)
        if r.returncode != 0:
            return [f"render_avatar_dump failed: {r.stderr.strip()}"], ""
        rows = read_manifest(d)
        meshes = [r for r in rows if r[0] == "mesh"]
        prims = {(int(r[1]), int(r[2])): r for r in rows if r[0] == "primitive"}
        doc = g.doc
        if len(meshes) != len(doc.get("meshes", [])):
            problems.append(f"{len(meshes)} meshes, oracle {len(doc['meshes'])}")
        worst = 0.0
        targets = 0
        for m, mesh in enumerate(doc.get("meshes", [])):
            nt = len(mesh["primitives"][0].get("targets", []))
            targets += nt
            if int(meshes[m][-1]) != nt or int(meshes[m][4]) != len(mesh["primitives"]):
                problems.append(f"mesh {m}: {meshes[m][4]} primitives / {meshes[m][-1]} targets, oracle "
                                f"{len(mesh['primitives'])} / {nt}")
                continue
            for p, prim in enumerate(mesh["primitives"]):
                w = f"mesh {m} '{mesh['name']}' primitive {p}"
                pos, ptol = g.accessor(prim["attributes"]["POSITION"])
                nv = len(pos)
                row = prims[(m, p)]
                if int(row[4]) != nv:
                    problems.append(f"{w}: {row[4]} vertices, oracle {nv}")
                    continue
                stem = f"m{m}_p{p}_"
                worst = max(worst, compare(f"{w} POSITION", raw(d, stem + "positions.f32", np.float32, 3), pos, ptol,
                                           problems))
                if "NORMAL" in prim["attributes"]:
                    nrm, ntol = g.accessor(prim["attributes"]["NORMAL"])
                else:
                    nrm, ntol = np.tile([0.0, 0.0, 1.0], (nv, 1)), 0.0
                worst = max(worst, compare(f"{w} NORMAL", raw(d, stem + "normals.f32", np.float32, 3), nrm, ntol,
                                           problems))
                if "TEXCOORD_0" in prim["attributes"]:
                    uv, utol = g.accessor(prim["attributes"]["TEXCOORD_0"])
                else:
                    uv, utol = np.zeros((nv, 2)), 0.0
                worst = max(worst, compare(f"{w} TEXCOORD_0", raw(d, stem + "uvs.f32", np.float32, 2), uv, utol,
                                           problems))
                if "indices" in prim:
                    idx = g.accessor(prim["indices"])[0].reshape(-1, 1)
                else:
                    idx = np.arange(nv, dtype=np.float64).reshape(-1, 1)
                compare(f"{w} indices", raw(d, stem + "indices.u32", np.uint32, 1), idx, 0.0, problems)
                for attr, name in (("POSITION", "morph_positions"), ("NORMAL", "morph_normals")):
                    got = raw(d, stem + name + ".f32", np.float32, 3)
                    want = np.zeros((nt * nv, 3))
                    tol = 1e-6
                    for t, target in enumerate(prim.get("targets", [])):
                        if attr in target:
                            vals, tol_t = g.accessor(target[attr])
                            want[t * nv:(t + 1) * nv] = vals
                            tol = max(tol, tol_t)
                    worst = max(worst, compare(f"{w} target {attr} deltas", got, want, tol, problems))
        # Materials and images.
        mats = [r for r in rows if r[0] == "material"]
        colour, normal = set(), set()
        for k, mat in enumerate(doc.get("materials", [])):
            row = mats[k]
            fields = {row[i]: row[i + 1:i + 3] for i in range(3, len(row)) if not row[i].lstrip("-").replace(".", "").isdigit()}
            base = mat.get("pbrMetallicRoughness", {}).get("baseColorTexture")
            want_base = g.texture_image(base["index"]) if base else -1
            nt = mat.get("normalTexture")
            want_normal = g.texture_image(nt["index"]) if nt else -1
            if want_base >= 0:
                colour.add(want_base)
            if want_normal >= 0:
                normal.add(want_normal)
            tt = (base or {}).get("extensions", {}).get("KHR_texture_transform", {})
            checks = [("base_color_image", [want_base]), ("normal_image", [want_normal]),
                      ("normal_scale", [nt.get("scale", 1.0) if nt else 1.0]),
                      ("uv_offset", tt.get("offset", [0, 0])), ("uv_scale", tt.get("scale", [1, 1])),
                      ("uv_rotation", [tt.get("rotation", 0.0)])]
            for key, want in checks:
                got = [float(v) for v in fields[key][:len(want)]]
                if not np.allclose(got, want, atol=1e-6):
                    problems.append(f"material {k} '{mat.get('name', '')}' {key}: ours {got}, oracle {want}")
        imgs = [r for r in rows if r[0] == "image"]
        pixel_err = {}
        for i, img in enumerate(doc.get("images", [])):
            ref = Image.open(io.BytesIO(g.image_bytes(i)))
            fmt = ref.format
            ref = np.asarray(ref.convert("RGBA"), dtype=np.int32)
            w_, h_, srgb = int(imgs[i][2]), int(imgs[i][3]), int(imgs[i][5])
            if (w_, h_) != (ref.shape[1], ref.shape[0]):
                problems.append(f"image {i}: {w_}x{h_}, oracle {ref.shape[1]}x{ref.shape[0]}")
                continue
            got = np.fromfile(os.path.join(d, f"image{i}.rgba"), dtype=np.uint8).astype(np.int32).reshape(h_, w_, 4)
            diff = np.abs(got - ref)
            pixel_err[i] = (fmt, int(diff.max()), float(diff.mean()))
            # libwebp (Debian 1.2.4 here, Pillow's own there) and PNG decode alike; JPEG decoders
            # (stb_image, libjpeg) differ in their IDCT and chroma upsampling.
            limit_max, limit_mean = (255, 2.0) if fmt == "JPEG" else (1, 0.05)
            if diff.max() > limit_max or diff.mean() > limit_mean:
                problems.append(f"image {i} ({fmt}): pixel error max {diff.max()}, mean {diff.mean():.3f}")
            want_srgb = 0 if (i in normal and i not in colour) else 1
            if srgb != want_srgb:
                problems.append(f"image {i}: srgb {srgb}, oracle {want_srgb}")
        # Animations.
        channels = {(int(r[1]), int(r[2])): r for r in rows if r[0] == "channel"}
        nch = 0
        for a, anim in enumerate(doc.get("animations", [])):
            c_out = 0
            for ch in anim["channels"]:
                if "node" not in ch["target"]:
                    continue
                s = anim["samplers"][ch["sampler"]]
                row = channels.get((a, c_out))
                stem = f"a{a}_c{c_out}_"
                c_out += 1
                nch += 1
                if row is None or int(row[4]) != ch["target"]["node"] or row[6] != ch["target"]["path"]:
                    problems.append(f"animation {a} channel {c_out - 1}: ours {row}, oracle {ch['target']}")
                    continue
                times, ttol = g.accessor(s["input"])
                values, vtol = g.accessor(s["output"])
                compare(f"animation {a} channel {c_out - 1} times", raw(d, stem + "times.f32", np.float32, 1), times,
                        max(ttol, 1e-6), problems)
                comps = int(row[10])
                compare(f"animation {a} channel {c_out - 1} values", raw(d, stem + "values.f32", np.float32, comps),
                        values.reshape(-1, comps), vtol + 1e-6 * max(1.0, np.abs(values).max()), problems)
    images = ", ".join(f"{i}:{f} max {m} mean {mean:.3f}" for i, (f, m, mean) in pixel_err.items())
    summary = (f"{len(doc.get('meshes', []))} meshes, {len(prims)} primitives, {targets} morph targets, "
               f"{nch} channels, max vertex error {worst:.3g}; image pixel error {images}")
    return problems, summary


def main():
    tool = sys.argv[1]
    failed = 0
    for path in sys.argv[2:]:
        problems, summary = check_file(tool, path)
        name = os.path.basename(path)
        if problems:
            failed += 1
            print(f"{name}: {len(problems)} problems")
            for p in problems[:20]:
                print(f"  {p}")
        else:
            print(f"{name}: agrees: {summary}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
