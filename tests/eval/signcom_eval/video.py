"""The rendered clips: YUV4MPEG2 files as the player writes them, and the plan JSON that says where
each sign is in them."""
from dataclasses import dataclass

import numpy as np


def read_y4m(path):
    """(frames as RGB uint8 arrays, fps) of a 4:2:0 YUV4MPEG2 file (full-range BT.601, as the player
    writes it: player/render, y4m writer)."""
    data = open(path, "rb").read()
    end = data.index(b"\n")
    header = data[:end].split()
    if not header or header[0] != b"YUV4MPEG2":
        raise ValueError(f"{path}: not a YUV4MPEG2 file (byte 0)")
    fields = {h[:1]: h[1:] for h in header[1:]}
    w, h = int(fields[b"W"]), int(fields[b"H"])
    num, den = (int(x) for x in fields.get(b"F", b"25:1").split(b":"))
    frames, pos, size = [], end + 1, w * h * 3 // 2
    while pos < len(data):
        line_end = data.index(b"\n", pos)
        if not data[pos:line_end].startswith(b"FRAME"):
            raise ValueError(f"{path}: expected FRAME at byte {pos}")
        pos = line_end + 1
        if pos + size > len(data):
            raise ValueError(f"{path}: frame {len(frames)} truncated at byte {pos}")
        buf = np.frombuffer(data, np.uint8, size, pos).astype(np.float32)
        pos += size
        y = buf[: w * h].reshape(h, w)
        u = buf[w * h: w * h + w * h // 4].reshape(h // 2, w // 2).repeat(2, 0).repeat(2, 1) - 128.0
        v = buf[w * h + w * h // 4:].reshape(h // 2, w // 2).repeat(2, 0).repeat(2, 1) - 128.0
        rgb = np.stack([y + 1.402 * v, y - 0.344136 * u - 0.714136 * v, y + 1.772 * u], -1)
        frames.append(np.clip(rgb + 0.5, 0, 255).astype(np.uint8))
    return frames, num / den


def write_y4m(path, frames, fps):
    """RGB frames to a 4:2:0 YUV4MPEG2 file (full-range BT.601), for the side-by-side stimuli."""
    h, w = frames[0].shape[:2]
    with open(path, "wb") as f:
        f.write(f"YUV4MPEG2 W{w} H{h} F{int(round(fps))}:1 Ip A1:1 C420jpeg XYSCSS=420JPEG\n".encode())
        for rgb in frames:
            x = rgb.astype(np.float32)
            y = 0.299 * x[..., 0] + 0.587 * x[..., 1] + 0.114 * x[..., 2]
            u = (x[..., 2] - y) / 1.772 + 128.0
            v = (x[..., 0] - y) / 1.402 + 128.0
            sub = lambda c: c.reshape(h // 2, 2, w // 2, 2).mean(axis=(1, 3))
            f.write(b"FRAME\n")
            for plane in (y, sub(u), sub(v)):
                f.write(np.clip(plane + 0.5, 0, 255).astype(np.uint8).tobytes())


@dataclass
class SignSpan:
    """Where one planned sign is: in the rendered clip (seconds of the clip) and in its source
    (seconds from the start of the sequence the pack cut it from)."""
    gloss: str
    start_s: float       # the clip's time when the sign starts
    end_s: float         # ... and ends
    source_in_s: float   # the source's time shown at start_s
    speed: float

    def source_time(self, clip_t):
        return self.source_in_s + (clip_t - self.start_s) * self.speed

    @property
    def source_out_s(self):
        return self.source_time(self.end_s)


def sign_spans(plan, rate=100.0):
    """The SignSpans of a plan JSON (`signcom-player --plan-json`); the pack's frames are at `rate`
    per second, and a lexicon row's sequence starts at the start of its .pose file."""
    out = []
    for s in plan["signs"]:
        out.append(SignSpan(s["gloss"], s["start_s"], s["end_s"],
                            s["frame_in"] / rate + s["trim_in_s"], s.get("speed", 1.0) or 1.0))
    return out
