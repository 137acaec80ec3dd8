"""The self-view panel (--self-view DEVICE) end to end on the host against the fake V4L2 device.

Usage: test_app_probe_selfview.py DBTOOL PLAYER CORPUS_TOML AVATAR FAKE_V4L2 WORKDIR

Runs `signcom-player --display headless --size 320x240 --self-view /dev/video-signcom-fake --out F.y4m`
with tests/fakes/fake_v4l2.cpp LD_PRELOADed in feed mode (FAKE_V4L2_FEED): this process feeds it
camera frames whose top-left quadrant is bright (luma 200) and the rest dark (30). The panel must
appear in the bottom-right corner (a quarter of the width, 8 px margin, the camera's 4:3 aspect)
mirrored left-right and upright: in the rendered frame, its TOP-RIGHT quadrant bright, the others
dark. Exit status 0 when the checks pass.
"""

import os
import shutil
import struct
import subprocess
import sys
import threading
import time

DBTOOL, PLAYER, CORPUS, AVATAR, FAKE_V4L2, WORKDIR = sys.argv[1:7]
W, H = 320, 240
CW, CH = 160, 120  # fed frames (the fake scales them to the negotiated 640x480)
FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)


def camera_frame():
    rows = []
    for y in range(CH):
        rows.append(bytes([200 if (x < CW // 2 and y < CH // 2) else 30 for x in range(CW)]))
    return b"".join(rows)


def main():
    if os.path.isdir(WORKDIR):
        shutil.rmtree(WORKDIR)
    os.makedirs(WORKDIR)
    pack = os.path.join(WORKDIR, "selfview_sample.scpk")
    feed = os.path.join(WORKDIR, "camera.feed")
    out = os.path.join(WORKDIR, "out.y4m")
    os.mkfifo(feed)
    subprocess.run([DBTOOL, "pack", CORPUS, "-o", pack], check=True, stdout=subprocess.DEVNULL)
    feed_fd = os.open(feed, os.O_RDWR)
    stop = threading.Event()
    frame = camera_frame()

    def feeder():
        # The fake drops frames fed before streaming starts: keep feeding at about 100 Hz.
        while not stop.is_set():
            t = time.clock_gettime_ns(time.CLOCK_MONOTONIC)
            os.write(feed_fd, struct.pack("<IIq", CW, CH, t) + frame)
            time.sleep(0.01)

    th = threading.Thread(target=feeder, daemon=True)
    th.start()
    env = dict(os.environ, LD_PRELOAD=" ".join(filter(None, [FAKE_V4L2, os.environ.get("LD_PRELOAD")])), FAKE_V4L2_FEED=feed, LIBGL_ALWAYS_SOFTWARE="1")
    cmd = [PLAYER, "--pack", pack, "--say", "A", "--display", "headless", "--realtime", "--size", f"{W}x{H}",
           "--fps", "30", "--duration", "1", "--avatar", AVATAR, "--self-view", "/dev/video-signcom-fake",
           "--out", out]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    stop.set()
    th.join(timeout=5)
    os.close(feed_fd)
    print(r.stdout + r.stderr, flush=True)
    check(r.returncode == 0, f"player exits 0 (got {r.returncode})")
    check("self-view /dev/video-signcom-fake: 640x480" in r.stderr, "the self-view camera is opened at 640x480")
    data = open(out, "rb").read()
    header_end = data.index(b"\n") + 1
    frame_bytes = W * H * 3 // 2
    frames = (len(data) - header_end) // (6 + frame_bytes)
    check(frames == 31, f"31 frames written, got {frames}")
    last = data[header_end + (frames - 1) * (6 + frame_bytes) + 6:][:W * H]

    pw, ph = W // 4, (W // 4) * 480 // 640
    x0, y0 = W - pw - 8, H - 8 - ph  # top-down rows

    def mean(xa, xb, ya, yb):
        vals = [last[y * W + x] for y in range(ya, yb) for x in range(xa, xb)]
        return sum(vals) / len(vals)

    inset = 4
    q = {}
    for name, (xa, ya) in {"top_left": (x0, y0), "top_right": (x0 + pw // 2, y0),
                           "bottom_left": (x0, y0 + ph // 2), "bottom_right": (x0 + pw // 2, y0 + ph // 2)}.items():
        q[name] = mean(xa + inset, xa + pw // 2 - inset, ya + inset, ya + ph // 2 - inset)
    print("panel quadrant luma (y4m Y):", {k: round(v, 1) for k, v in q.items()}, flush=True)
    # Y (BT.601 limited range) of luma 200 is about 188, of 30 about 42.
    check(q["top_right"] > 150, f"mirrored: the camera's bright top-left shows top-right ({q['top_right']:.1f})")
    for k in ("top_left", "bottom_left", "bottom_right"):
        check(q[k] < 80, f"{k} of the panel dark ({q[k]:.1f})")
    if FAILURES:
        print(f"{len(FAILURES)} failure(s)")
        return 1
    print("self-view checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
