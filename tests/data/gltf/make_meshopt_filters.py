#!/usr/bin/env python3
"""Writes tests/data/gltf/MeshoptFilters.glb: a small glTF 2.0 file that uses every part of
EXT_meshopt_compression the loader reads, with KHR_mesh_quantization, EXT_texture_webp and
KHR_texture_transform. Its values follow the formulas below, which test_render_load.cpp repeats;
it is also a seed of the fuzz_avatar target (tests/data/gltf/*.glb).

Usage (from the repository root, with the test venv): build/pyenv/bin/python tests/data/gltf/make_meshopt_filters.py

Contents (i = 0..4, j = 0..3, vertex v = 5 j + i; k = 0..4):
- mesh "Grid", node "Grid" (scale 0.5, translation (0, 1, 0)), 2 primitives sharing the attributes:
  POSITION (-1 + i/2, -1 + 2j/3, x y / 4) as SHORT normalised, stride 8, mode ATTRIBUTES;
  NORMAL normalize(-y/4, -x/4, 1) as BYTE normalised, stride 4, filter OCTAHEDRAL (8 bits);
  TEXCOORD_0 (i/4, j/3) as UNSIGNED_SHORT normalised, stride 4;
  one morph target, POSITION delta (0, 0, x/2) as BYTE normalised, stride 4;
  primitive 0: triangles (a, b, c), (c, b, d) per quad (a = v(i, j), b = v(i+1, j), c = v(i, j+1),
  d = v(i+1, j+1)) as UNSIGNED_SHORT, mode TRIANGLES; primitive 1: the same triangles in reverse
  order as UNSIGNED_INT, mode INDICES.
- animation "Spin" of node "Spinner": times k/4 (FLOAT, no filter); rotation k/2 rad about
  normalize(1, 2, 3) as SHORT normalised, stride 8, filter QUATERNION (12 bits); translation
  (1.5 k, 0.25 k, -2 k) as FLOAT, stride 12, filter EXPONENTIAL (16 bits, shared exponent).
- images: 0 "checker" 4x4 lossless WebP, pixel (x, y) = (64 x, 64 y, 32 (x + y), 255 - 16 x);
  1 "flat_normal" 2x2 lossless WebP, all (128, 128, 255, 255); 2 "fallback" 1x1 PNG (255, 0, 0, 255).
- textures: 0 -> EXT_texture_webp source 0; 1 -> source 1; 2 -> source 2 with EXT_texture_webp
  source 0 (so it shows image 0).
- materials: 0 "Checker": baseColorTexture 0 with KHR_texture_transform offset (0.25, 0.5), scale
  (2, 3), rotation 0.5, normalTexture 1 with scale 0.75 (primitive 0); 1 "Fallback":
  baseColorTexture 2 (primitive 1).
- buffer 0 is the BIN chunk (compressed streams and images); buffer 1 is the fallback buffer
  (byteLength only, `fallback: true`).
"""

import io
import json
import math
import struct

import meshopt
import numpy as np
from PIL import Image

OUT = "tests/data/gltf/MeshoptFilters.glb"
NX, NY, NK = 5, 4, 5


def grid():
    pos, nrm, uv, delta = [], [], [], []
    for j in range(NY):
        for i in range(NX):
            x, y = -1 + i / 2, -1 + 2 * j / 3
            pos.append((x, y, x * y / 4))
            n = np.array([-y / 4, -x / 4, 1.0])
            nrm.append(n / np.linalg.norm(n))
            uv.append((i / 4, j / 3))
            delta.append((0.0, 0.0, x / 2))
    tris = []
    for j in range(NY - 1):
        for i in range(NX - 1):
            a, b, c, d = j * NX + i, j * NX + i + 1, (j + 1) * NX + i, (j + 1) * NX + i + 1
            tris += [(a, b, c), (c, b, d)]
    return np.array(pos), np.array(nrm), np.array(uv), np.array(delta), tris


def snorm(values, bits, width):
    """Rows of `values` as signed normalised integers, padded with zeros to `width` columns."""
    m = (1 << (bits - 1)) - 1
    q = np.zeros((len(values), width), dtype=np.int16 if bits == 16 else np.int8)
    q[:, : values.shape[1]] = np.round(np.asarray(values) * m)
    return q


def webp(pixels, size):
    img = Image.frombytes("RGBA", size, bytes(pixels))
    buf = io.BytesIO()
    img.save(buf, "WEBP", lossless=True, exact=True)
    return buf.getvalue()


def main():
    pos, nrm, uv, delta, tris = grid()
    nv = len(pos)
    t = np.arange(NK, dtype=np.float32) / 4
    axis = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    rot = np.array([[*(axis * math.sin(k / 4)), math.cos(k / 4)] for k in range(NK)], dtype=np.float32)
    tra = np.array([[1.5 * k, 0.25 * k, -2.0 * k] for k in range(NK)], dtype=np.float32)

    bin_ = bytearray()
    fallback_length = 0
    views = []

    def align(b, n=4):
        while len(b) % n:
            b.append(0)

    def compressed_view(raw_rows, encoded, mode, stride, count, filt=None, target=None, vertex=False):
        nonlocal fallback_length
        align(bin_)
        ext = {"buffer": 0, "byteOffset": len(bin_), "byteLength": len(encoded), "byteStride": stride,
               "count": count, "mode": mode}
        if filt:
            ext["filter"] = filt
        bin_.extend(encoded)
        fallback_length = (fallback_length + 3) & ~3
        view = {"buffer": 1, "byteOffset": fallback_length, "byteLength": stride * count,
                "extensions": {"EXT_meshopt_compression": ext}}
        if vertex:
            view["byteStride"] = stride
        if target:
            view["target"] = target
        fallback_length += stride * count
        views.append(view)
        return len(views) - 1

    def attributes(rows, filt=None, vertex=True):
        rows = np.ascontiguousarray(rows)
        enc = meshopt.encode_gltf_buffer(rows.view(np.uint8).reshape(len(rows), -1), "ATTRIBUTES")
        stride = rows.view(np.uint8).reshape(len(rows), -1).shape[1]
        return compressed_view(rows, enc, "ATTRIBUTES", stride, len(rows), filt, 34962 if vertex else None, vertex)

    v_pos = attributes(snorm(pos, 16, 4))
    oct_rows = meshopt.encode_filter_oct(np.c_[nrm, np.zeros(nv)].astype(np.float32), 4, 8)
    v_nrm = attributes(oct_rows.view(np.int8), "OCTAHEDRAL")
    uvq = np.round(uv * 65535).astype(np.uint16)
    v_uv = attributes(uvq)
    v_delta = attributes(snorm(delta, 8, 4))
    idx = np.array(tris, dtype=np.uint32).reshape(-1)
    v_tri = compressed_view(None, meshopt.encode_index_buffer(idx), "TRIANGLES", 2, len(idx), target=34963)
    rev = np.array(tris[::-1], dtype=np.uint32).reshape(-1)
    v_seq = compressed_view(None, meshopt.encode_index_sequence(rev), "INDICES", 4, len(rev), target=34963)
    v_time = attributes(t.reshape(-1, 1), vertex=False)
    v_rot = attributes(meshopt.encode_filter_quat(rot, 8, 12).view(np.int16), "QUATERNION", vertex=False)
    v_tra = attributes(meshopt.encode_filter_exp(tra, 16, "SharedVector").view(np.uint32), "EXPONENTIAL", vertex=False)

    images = []
    checker = [c for y in range(4) for x in range(4) for c in (64 * x, 64 * y, 32 * (x + y), 255 - 16 * x)]
    for name, data, mime in (("checker", webp(checker, (4, 4)), "image/webp"),
                             ("flat_normal", webp([128, 128, 255, 255] * 4, (2, 2)), "image/webp"),
                             ("fallback", None, "image/png")):
        if data is None:
            buf = io.BytesIO()
            Image.new("RGBA", (1, 1), (255, 0, 0, 255)).save(buf, "PNG")
            data = buf.getvalue()
        align(bin_)
        views.append({"buffer": 0, "byteOffset": len(bin_), "byteLength": len(data)})
        bin_.extend(data)
        images.append({"name": name, "mimeType": mime, "bufferView": len(views) - 1})
    align(bin_)

    q = snorm(pos, 16, 3)
    accessors = [
        {"bufferView": v_pos, "componentType": 5122, "normalized": True, "count": nv, "type": "VEC3",
         "min": q.min(axis=0).tolist(), "max": q.max(axis=0).tolist()},
        {"bufferView": v_nrm, "componentType": 5120, "normalized": True, "count": nv, "type": "VEC3"},
        {"bufferView": v_uv, "componentType": 5123, "normalized": True, "count": nv, "type": "VEC2"},
        {"bufferView": v_delta, "componentType": 5120, "normalized": True, "count": nv, "type": "VEC3"},
        {"bufferView": v_tri, "componentType": 5123, "count": len(idx), "type": "SCALAR"},
        {"bufferView": v_seq, "componentType": 5125, "count": len(rev), "type": "SCALAR"},
        {"bufferView": v_time, "componentType": 5126, "count": NK, "type": "SCALAR", "min": [0.0], "max": [1.0]},
        {"bufferView": v_rot, "componentType": 5122, "normalized": True, "count": NK, "type": "VEC4"},
        {"bufferView": v_tra, "componentType": 5126, "count": NK, "type": "VEC3"},
    ]
    attrs = {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}
    doc = {
        "asset": {"version": "2.0", "generator": "signcom tests/data/gltf/make_meshopt_filters.py"},
        "extensionsUsed": ["EXT_meshopt_compression", "KHR_mesh_quantization", "EXT_texture_webp",
                           "KHR_texture_transform"],
        "extensionsRequired": ["EXT_meshopt_compression", "KHR_mesh_quantization", "EXT_texture_webp"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "Root", "children": [1, 2]},
                  {"name": "Grid", "mesh": 0, "scale": [0.5, 0.5, 0.5], "translation": [0.0, 1.0, 0.0]},
                  {"name": "Spinner"}],
        "meshes": [{"name": "Grid", "extras": {"targetNames": ["lift"]}, "weights": [0.0],
                    "primitives": [{"attributes": attrs, "indices": 4, "material": 0, "targets": [{"POSITION": 3}]},
                                   {"attributes": attrs, "indices": 5, "material": 1, "targets": [{"POSITION": 3}]}]}],
        "animations": [{"name": "Spin",
                        "samplers": [{"input": 6, "output": 7}, {"input": 6, "output": 8}],
                        "channels": [{"sampler": 0, "target": {"node": 2, "path": "rotation"}},
                                     {"sampler": 1, "target": {"node": 2, "path": "translation"}}]}],
        "materials": [
            {"name": "Checker",
             "pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {
                 "offset": [0.25, 0.5], "scale": [2.0, 3.0], "rotation": 0.5}}}},
             "normalTexture": {"index": 1, "scale": 0.75}},
            {"name": "Fallback", "pbrMetallicRoughness": {"baseColorTexture": {"index": 2}}}],
        "textures": [{"extensions": {"EXT_texture_webp": {"source": 0}}},
                     {"source": 1},
                     {"source": 2, "extensions": {"EXT_texture_webp": {"source": 0}}}],
        "images": images,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(bin_)},
                    {"byteLength": fallback_length, "extensions": {"EXT_meshopt_compression": {"fallback": True}}}],
    }
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + 8 + len(bin_))
    glb += struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(bin_), 0x004E4942) + bytes(bin_)
    with open(OUT, "wb") as f:
        f.write(glb)
    print(f"{OUT}: {len(glb)} bytes")


if __name__ == "__main__":
    main()
