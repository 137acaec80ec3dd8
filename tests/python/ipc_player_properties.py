"""The socket's properties take effect, seen in the REAL player's rendered frames.

Usage: ipc_player_properties.py DBTOOL PLAYER CORPUS_TOML CLIENT_DIR WORKDIR

Builds the sample pack with the real signcom-dbtool and starts

  signcom-player --display headless --realtime --fps 25 --size 192x192 --socket S --out OUT.y4m

then, through the socket (the Python client), sets the properties one after the other while the
avatar stands idle, and reads the rendered frames back from the y4m file. The frame at which each
setting took effect is bracketed by the `stats` frame count read just before and just after the
`set` reply. Checks:
  - idle: with idle motion and gaze on, consecutive frames differ (breathing, sway, eye movement);
    after `set gaze false` and `set idle false` and the fade (0.5 s), consecutive frames are
    pixel-identical; `set idle true` brings the motion back.
The waits count frames, not seconds: the timeline advances 1/25 s per frame however slowly this
machine renders them, and the fades and eases are timeline time.
  - camera: `set camera face` moves the view with an ease: the frames between the old view and the
    new one are several distinct intermediate frames (not a cut), the move ends within the documented
    ease plus a margin, the avatar's silhouette grows (the head fills the frame), and the view then
    holds still; `set camera upper_body` goes back to the first view's frames exactly.
  - gaze: `set gaze "viewer"` changes the eyes (the frame differs from the gaze-off one) and then
    holds; `get gaze` reports "viewer"; `set gaze false` returns to the gaze-off frame exactly.
Exit status 0 when all checks pass. Uses numpy from the test environment (build/pyenv).
"""

import os
import signal
import subprocess
import sys
import time

import numpy as np

DBTOOL, PLAYER, CORPUS, CLIENT_DIR, WORKDIR = sys.argv[1:6]
sys.path.insert(0, CLIENT_DIR)
from signcom_client import Client  # noqa: E402

FPS = 25
SIZE = 192
# The render sink's camera ease and the timeline's fades (docs/protocol.md "get and set").
CAMERA_EASE_S = 0.4
IDLE_FADE_S = 0.5
GAZE_SWITCH_S = 0.2
FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)
    return cond


def read_y4m(path):
    """The Y planes of every frame, as an array (frames, height, width)."""
    data = open(path, "rb").read()
    header_end = data.index(b"\n")
    header = data[:header_end].split()
    w = int(next(t[1:] for t in header if t.startswith(b"W")))
    h = int(next(t[1:] for t in header if t.startswith(b"H")))
    frame_bytes = w * h * 3 // 2
    frames = []
    pos = header_end + 1
    while pos + 6 + frame_bytes <= len(data):
        assert data[pos:pos + 6] == b"FRAME\n", f"frame marker at byte {pos}"
        pos += 6
        frames.append(np.frombuffer(data, dtype=np.uint8, count=w * h, offset=pos).reshape(h, w))
        pos += frame_bytes
    return np.stack(frames)


def diff(a, b):
    return int(np.count_nonzero(a != b))


def silhouette_area(y, background):
    return int(np.count_nonzero(np.abs(y.astype(np.int16) - background) > 12))


def main():
    os.makedirs(WORKDIR, exist_ok=True)
    pack = os.path.join(WORKDIR, "properties.scpk")
    sock = os.path.join(WORKDIR, "p.sock")
    out = os.path.join(WORKDIR, "properties.y4m")
    for p in (sock, out):
        if os.path.exists(p):
            os.unlink(p)
    subprocess.run([DBTOOL, "pack", CORPUS, "-o", pack], check=True, stdout=subprocess.DEVNULL)
    log = open(os.path.join(WORKDIR, "player.log"), "w")
    player = subprocess.Popen(
        [PLAYER, "--pack", pack, "--display", "headless", "--realtime", "--fps", str(FPS), "--size",
         f"{SIZE}x{SIZE}", "--socket", sock, "--out", out, "--duration", "60"],
        stdout=log, stderr=subprocess.STDOUT)
    marks = {}
    try:
        deadline = time.monotonic() + 60
        while not os.path.exists(sock):
            if player.poll() is not None or time.monotonic() > deadline:
                raise SystemExit("player did not open its socket; see player.log")
            time.sleep(0.05)
        c = Client(sock, timeout=30)

        def frames_now():
            return c.stats()["player"]["frames"]

        def wait_frames(count):
            """Until `count` more frames were shown (timeline time is frames / FPS however slowly
            the machine renders them)."""
            target = frames_now() + count
            while frames_now() < target:
                if player.poll() is not None:
                    raise SystemExit("the player exited; see player.log")
                time.sleep(0.05)

        def set_and_mark(name, prop, value, settle_s):
            before = frames_now()
            c.set(prop, value)
            after = frames_now()
            marks[name] = (before, after)
            wait_frames(int(settle_s * FPS) + 12)

        wait_frames(30)  # idle motion and generated gaze on
        marks["start"] = (frames_now(), frames_now())
        set_and_mark("gaze_off", "gaze", False, GAZE_SWITCH_S)
        set_and_mark("idle_off", "idle", False, IDLE_FADE_S)
        set_and_mark("idle_on", "idle", True, IDLE_FADE_S)
        set_and_mark("idle_off2", "idle", False, IDLE_FADE_S)
        set_and_mark("camera_face", "camera", "face", CAMERA_EASE_S)
        set_and_mark("gaze_viewer", "gaze", "viewer", GAZE_SWITCH_S)
        check(c.get("gaze") == "viewer", f"get gaze after set viewer: {c.get('gaze')!r}")
        set_and_mark("gaze_off2", "gaze", False, GAZE_SWITCH_S)
        set_and_mark("camera_back", "camera", "upper_body", CAMERA_EASE_S)
        check(c.get("camera") == "upper_body", "get camera")
        c.close()
    finally:
        if player.poll() is None:
            player.send_signal(signal.SIGTERM)
        try:
            player.wait(timeout=30)
        except subprocess.TimeoutExpired:
            player.kill()
        log.close()
    print(open(os.path.join(WORKDIR, "player.log")).read(), flush=True)
    check(player.returncode == 0, f"player exits 0 on SIGTERM (got {player.returncode})")
    y = read_y4m(out)
    n = len(y)
    print(f"{n} frames in {os.path.getsize(out)} bytes; marks (frames before, after each set): {marks}", flush=True)
    background = int(np.median(np.concatenate([y[0, 0, :], y[0, -1, :], y[0, :, 0], y[0, :, -1]])))

    def window(start_mark, delay_s, end_mark):
        """Frames from `delay_s` after the setting of start_mark to just before end_mark's."""
        a = marks[start_mark][1] + int(np.ceil(delay_s * FPS)) + 2
        b = marks[end_mark][0] - 1
        return a, min(b, n)

    def still(a, b):
        return max((diff(y[k], y[k + 1]) for k in range(a, b - 1)), default=-1)

    def moving(a, b):
        return sum(1 for k in range(a, b - 1) if diff(y[k], y[k + 1]) > 0)

    # Idle and gaze on: the avatar moves.
    a, b = 5, marks["gaze_off"][0]
    check(b - a >= 20 and moving(a, b) >= (b - a) // 3,
          f"idle on: consecutive frames differ ({moving(a, b)} of {b - a - 1} pairs moved)")
    # Idle off (and gaze off): still after the fade.
    a, b = window("idle_off", IDLE_FADE_S, "idle_on")
    check(b - a >= 8, f"idle off window has frames ({a}..{b})")
    check(still(a, b) == 0, f"idle off: consecutive frames identical after the fade (max {still(a, b)} px)")
    # Idle back on: moving again.
    a, b = window("idle_on", IDLE_FADE_S, "idle_off2")
    check(moving(a, b) >= (b - a) // 3, f"idle back on: frames move ({moving(a, b)} of {b - a - 1})")
    # Camera: an ease from the still upper-body view to the face view.
    a, b = window("idle_off2", IDLE_FADE_S, "camera_face")
    check(still(a, b) == 0, f"still before the camera move (max {still(a, b)} px)")
    before = y[b - 1]
    t0 = marks["camera_face"][0]
    e0, e1 = window("camera_face", CAMERA_EASE_S, "gaze_viewer")
    check(still(e0, e1) == 0, f"the face view holds still after the ease (max {still(e0, e1)} px)")
    after = y[e0]
    # The frames in between: distinct intermediate views, none left after the ease.
    changes = [k for k in range(t0, e0) if diff(y[k], y[k + 1]) > 0]
    check(len(changes) >= 3, f"camera: the move spans several frames ({len(changes)} changed), not a cut")
    check(changes and changes[-1] - changes[0] <= int((CAMERA_EASE_S + 0.2) * FPS),
          f"camera: the move ends within the ease ({changes[:1]}..{changes[-1:]})")
    area_before, area_after = silhouette_area(before, background), silhouette_area(after, background)
    check(area_after > 1.3 * area_before,
          f"camera face: the avatar fills more of the frame ({area_before} -> {area_after} px)")
    # Gaze to the viewer: the eyes move, then hold.
    g0, g1 = window("gaze_viewer", GAZE_SWITCH_S, "gaze_off2")
    viewer = y[g0]
    check(still(g0, g1) == 0, f"gaze viewer holds (max {still(g0, g1)} px)")
    check(diff(viewer, after) > 0, "gaze viewer: the eyes moved (the frame differs from gaze off)")
    o0, o1 = window("gaze_off2", GAZE_SWITCH_S, "camera_back")
    check(diff(y[o0], after) == 0, f"gaze off again: the gaze-off frame comes back ({diff(y[o0], after)} px)")
    # Camera back: the first view exactly.
    c0 = marks["camera_back"][1] + int(np.ceil(CAMERA_EASE_S * FPS)) + 2
    if check(c0 < n, f"frames after camera back ({c0} < {n})"):
        check(diff(y[c0], before) == 0, f"camera upper_body again: the first view comes back ({diff(y[c0], before)} px)")
    if FAILURES:
        print(f"{len(FAILURES)} failure(s)")
        return 1
    print("properties: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
