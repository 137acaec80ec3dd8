"""End-to-end latency measurement on the host: the REAL player, headless, against uAPI fakes.

Usage: test_app_probe.py DBTOOL PLAYER CORPUS_TOML CLIENT_DIR AVATAR FAKE_GPIOCHIP FAKE_V4L2 WORKDIR [N] [KEEP_DIR]

FAKE_V4L2 may be "-": then the camera stage is not exercised.

Builds the sample pack with signcom-dbtool and starts

  signcom-player --display headless --realtime --socket S --probe-log LOG --out OUT.y4m (a FIFO)
                 --gpio-marker-line 22 --gpio-photodiode-line 27 --marker-rect 0,0,32,32 ...

with the fake gpiochip (tests/fakes/fake_gpiochip.cpp) LD_PRELOADed. This process plays the
photodiode: it reads the rendered frames from the y4m FIFO (the render sink writes each frame after
its present), measures the mean luminance of the marker patch AS RENDERED, and on each dark -> lit or
lit -> dark transition drives the fake's input line 27 through its control FIFO
(FAKE_GPIOCHIP_CONTROL) with the CLOCK_MONOTONIC time at which the patch's rows arrived. The player's
probe reads those edges back through libgpiod from the fake's event FIFO. A client says N glosses,
one `say` each, waiting for each to finish; then `signcom-player latency-report LOG --json --png
--csv` must give every GPIO stage N values, ordered per gloss (receipt <= plan <= sample <= present
<= photodiode rise) and plausible.

The camera: with the fake V4L2 device (tests/fakes/fake_v4l2.cpp) also LD_PRELOADed and
--probe-camera on it, this process feeds it each rendered frame's Y plane (FAKE_V4L2_FEED), stamped
with the same arrival time, as a camera locked to the display would capture it; the player's marker
detector must then find N rises, each equal to the photodiode's (to the V4L2 stamp's microsecond),
reported with a bound of one camera frame period (the fake's 30 fps).
With KEEP_DIR, the log, JSON, CSV and PNG are copied there (docs/latency_example.*).
"""

import json
import os
import random
import shutil
import signal
import struct
import subprocess
import sys
import threading
import time

DBTOOL, PLAYER, CORPUS, CLIENT_DIR, AVATAR, FAKE_GPIOCHIP, FAKE_V4L2, WORKDIR = sys.argv[1:9]
N = int(sys.argv[9]) if len(sys.argv) > 9 else 8
KEEP = sys.argv[10] if len(sys.argv) > 10 else ""
CAMERA = FAKE_V4L2 != "-"
FAKE_CAMERA_PATH = "/dev/video-signcom-fake"  # kFakeV4l2Path
sys.path.insert(0, CLIENT_DIR)
from signcom_client import Client  # noqa: E402

FPS = 30
W, H = 160, 120
RECT = (0, 0, 32, 32)   # the marker patch, pixels from the top left
MARKER_FRAMES = 3
PD_LINE = 27
THRESHOLD = 128.0       # Y is limited range: black 16, white 235
SLOW_MS = 500.0         # a headless frame's worst case on a loaded 2-core host, with margin
FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)


def read_exact(f, n):
    buf = bytearray()
    while len(buf) < n:
        chunk = f.read(n - len(buf))
        if not chunk:
            return None
        buf += chunk
    return bytes(buf)


class Photodiode(threading.Thread):
    """Reads the y4m FIFO; drives the fake gpiochip's line on each patch transition."""

    def __init__(self, y4m_path, control_fd, feed_fd):
        super().__init__(daemon=True)
        self.y4m_path = y4m_path
        self.control_fd = control_fd
        self.feed_fd = feed_fd
        self.frames = 0
        self.edges = []  # (t_ns, level)
        self.means = []
        self.error = None

    def run(self):
        try:
            with open(self.y4m_path, "rb", buffering=0) as f:
                header = b""
                while not header.endswith(b"\n"):
                    c = f.read(1)
                    if not c:
                        return
                    header += c
                fields = header.split()
                w = int(next(x[1:] for x in fields if x.startswith(b"W")))
                h = int(next(x[1:] for x in fields if x.startswith(b"H")))
                frame_bytes = w * h * 3 // 2
                x, y, rw, rh = RECT
                patch_rows = y + rh
                lit = False
                while True:
                    tag = read_exact(f, 6)
                    if tag is None:
                        return
                    if tag != b"FRAME\n":
                        raise ValueError(f"frame {self.frames}: expected FRAME, got {tag!r}")
                    # The patch's rows come first (top of the frame): time them as they arrive, as a
                    # photodiode on the top-left corner of a scanned-out display would.
                    top = read_exact(f, patch_rows * w)
                    if top is None:
                        return
                    t = time.clock_gettime_ns(time.CLOCK_MONOTONIC)
                    total = 0
                    for row in range(y, y + rh):
                        total += sum(top[row * w + x: row * w + x + rw])
                    mean = total / (rw * rh)
                    self.means.append(mean)
                    now_lit = mean > THRESHOLD
                    if now_lit != lit:
                        lit = now_lit
                        self.edges.append((t, 1 if lit else 0))
                        os.write(self.control_fd, f"{PD_LINE} {1 if lit else 0} {t}\n".encode())
                    rest = read_exact(f, frame_bytes - patch_rows * w)
                    if rest is None:
                        return
                    if self.feed_fd is not None:
                        luma = top + rest[:w * h - patch_rows * w]
                        os.write(self.feed_fd, struct.pack("<IIq", w, h, t) + luma)
                    self.frames += 1
        except Exception as e:  # reported by the main thread
            self.error = e


def main():
    if os.path.isdir(WORKDIR):
        shutil.rmtree(WORKDIR)
    os.makedirs(WORKDIR)
    pack = os.path.join(WORKDIR, "probe_sample.scpk")
    sock = os.path.join(WORKDIR, "s.sock")
    y4m = os.path.join(WORKDIR, "out.y4m")
    control = os.path.join(WORKDIR, "gpio.ctl")
    log_path = os.path.join(WORKDIR, "probe.ndjson")
    stats_path = os.path.join(WORKDIR, "stats.json")
    os.mkfifo(y4m)
    os.mkfifo(control)
    feed = os.path.join(WORKDIR, "camera.feed")
    if CAMERA:
        os.mkfifo(feed)
    subprocess.run([DBTOOL, "pack", CORPUS, "-o", pack], check=True, stdout=subprocess.DEVNULL)
    # O_RDWR: opening never blocks, and the FIFO stays open until the fake's thread reads it.
    control_fd = os.open(control, os.O_RDWR)
    feed_fd = os.open(feed, os.O_RDWR) if CAMERA else None
    pd = Photodiode(y4m, control_fd, feed_fd)
    pd.start()
    preload = FAKE_GPIOCHIP + (" " + FAKE_V4L2 if CAMERA else "")
    env = dict(os.environ, LD_PRELOAD=" ".join(filter(None, [preload, os.environ.get("LD_PRELOAD")])), FAKE_GPIOCHIP_CONTROL=control, FAKE_V4L2_FEED=feed,
               LIBGL_ALWAYS_SOFTWARE="1")
    cmd = [PLAYER, "--pack", pack, "--display", "headless", "--realtime", "--fps", str(FPS), "--size", f"{W}x{H}",
           "--avatar", AVATAR, "--socket", sock, "--duration", "120", "--out", y4m, "--stats-json", stats_path,
           "--probe-log", log_path, "--marker-frames", str(MARKER_FRAMES), "--marker-rect", ",".join(map(str, RECT)),
           "--gpio-chip", "gpiochip0", "--gpio-marker-line", "22", "--gpio-photodiode-line", str(PD_LINE)]
    if CAMERA:
        cmd += ["--probe-camera", FAKE_CAMERA_PATH]
    print(" ".join(cmd), flush=True)
    out = open(os.path.join(WORKDIR, "player.log"), "w")
    player = subprocess.Popen(cmd, env=env, stdout=out, stderr=out)
    said = []
    try:
        deadline = time.monotonic() + 60
        while not os.path.exists(sock):
            if player.poll() is not None or time.monotonic() > deadline:
                raise SystemExit("player did not open its socket; see player.log")
            time.sleep(0.05)
        client = Client(sock, timeout=30)
        glosses = sorted(client.list_glosses())
        check(len(glosses) >= 2, f"the sample pack has glosses: {glosses}")
        time.sleep(0.5)  # idle frames first: the patch is dark
        # Idle gaps between glosses, each marker flash alone; their lengths vary (fixed seed) so that
        # receipts fall at every phase of the frame period, as a recognizer's would.
        gaps = random.Random(20261214)
        for i in range(N):
            g = glosses[i % len(glosses)]
            plan = client.say([g])
            client.wait_done(plan["utterance"], timeout=30)
            said.append(g)
            time.sleep(gaps.uniform(0.3, 0.6))
        client.close()
    finally:
        if player.poll() is None:
            player.send_signal(signal.SIGTERM)
        try:
            rc = player.wait(timeout=30)
        except subprocess.TimeoutExpired:
            player.kill()
            rc = -9
        out.close()
        pd.join(timeout=10)
        os.close(control_fd)
        if feed_fd is not None:
            os.close(feed_fd)
    print(open(os.path.join(WORKDIR, "player.log")).read(), flush=True)
    check(rc == 0, f"player exits 0 on SIGTERM (got {rc})")
    check(pd.error is None, f"y4m reader: {pd.error}")
    check(pd.frames > N * 10, f"frames read from the y4m FIFO: {pd.frames}")
    rises = [t for t, v in pd.edges if v == 1]
    falls = [t for t, v in pd.edges if v == 0]
    check(len(rises) == N and len(falls) == N,
          f"the rendered patch went lit {len(rises)} and dark {len(falls)} times, expected {N} each")
    if pd.means:
        print(f"patch luminance: min {min(pd.means):.1f}, max {max(pd.means):.1f}", flush=True)

    # The log: every photodiode edge that was driven came back through libgpiod, with its stamp.
    events = [json.loads(line) for line in open(log_path) if line.strip()]
    pd_events = [e for e in events if e["ev"] == "pd"]
    check([e["t"] for e in pd_events if e["edge"] == "rise"] == rises, "photodiode rise stamps round-trip")
    check([e["t"] for e in pd_events if e["edge"] == "fall"] == falls, "photodiode fall stamps round-trip")
    check(sum(1 for e in events if e["ev"] == "gloss") == N, "one gloss event per gloss")
    presents = [e for e in events if e["ev"] == "present"]
    check(all(e["src"] == "swap" for e in presents), "headless presents are stamped at present()'s return")

    report_json = os.path.join(WORKDIR, "report.json")
    png = os.path.join(WORKDIR, "report.png")
    csv = os.path.join(WORKDIR, "report.csv")
    r = subprocess.run([PLAYER, "latency-report", log_path, "--json", "--png", png, "--csv", csv],
                       capture_output=True, text=True)
    check(r.returncode == 0, f"latency-report exits 0: {r.stderr}")
    report = json.loads(r.stdout)
    open(report_json, "w").write(r.stdout)
    text = subprocess.run([PLAYER, "latency-report", log_path], capture_output=True, text=True).stdout
    print(text, flush=True)
    stages = report["stages"]
    for name in ("plan", "sample", "present", "photon", "display_rise", "display_fall"):
        check(stages[name]["n"] == N, f"stage {name}: n = {stages[name]['n']}, expected {N}")
    check(report["unmatched_edges"] == 0, f"unmatched edges: {report['unmatched_edges']}")
    # Plausible, with room for a loaded shared machine (llvmpipe frames of 20-150 ms were seen there):
    # planning is fast, a sign starts within a few seconds, present comes within SLOW_MS of sampling,
    # and the patch's rows reach the reader within SLOW_MS of present.
    check(stages["plan"]["max_ms"] < 500, f"plan max {stages['plan']['max_ms']} ms")
    check(stages["sample"]["max_ms"] < 5000, f"sample max {stages['sample']['max_ms']} ms")
    check(0 <= stages["display_rise"]["min_ms"] and stages["display_rise"]["max_ms"] < SLOW_MS,
          f"display_rise in [0, {SLOW_MS}) ms: {stages['display_rise']}")
    check(0 <= stages["display_fall"]["min_ms"] and stages["display_fall"]["max_ms"] < SLOW_MS,
          f"display_fall in [0, {SLOW_MS}) ms: {stages['display_fall']}")
    # Per gloss, in order: receipt <= plan <= sample <= present <= photon; present - sample < SLOW_MS.
    rows = [line.split(",") for line in open(csv).read().splitlines()]
    head = rows[0]
    col = {name: head.index(name + "_ms") for name in ("plan", "sample", "present", "photon")}
    check(len(rows) - 1 == N, f"{len(rows) - 1} CSV rows, expected {N}")
    for row in rows[1:]:
        v = [float(row[col[s]]) for s in ("plan", "sample", "present", "photon")]
        check(0 <= v[0] <= v[1] <= v[2] <= v[3], f"gloss {row[0]} {row[1]}: stages ordered {v}")
        check(v[2] - v[1] < SLOW_MS, f"gloss {row[0]}: present - sample {v[2] - v[1]:.2f} ms")
    if CAMERA:
        cam = stages["camera"]
        check(cam["n"] == N, f"stage camera: n = {cam['n']}, expected {N}")
        check(abs(cam.get("error_bound_ms", 0) - 1000.0 / 30) < 0.01, f"camera bound one 30 fps period: {cam}")
        c_cam = head.index("camera_ms")
        for row in rows[1:]:
            if row[c_cam] and row[col["photon"]]:
                d = float(row[c_cam]) - float(row[col["photon"]])
                check(-0.002 <= d <= 0.0, f"gloss {row[0]}: camera - photon {d:.4f} ms (same frame, us stamp)")
        cam_events = [e for e in events if e["ev"] == "cam"]
        check(sum(1 for e in cam_events if e["edge"] == "rise") == N and
              sum(1 for e in cam_events if e["edge"] == "fall") == N, f"camera edges: {len(cam_events)}")
    check(os.path.getsize(png) > 1000, "histogram PNG written")
    # --probe-log measures glosses from the socket: without --socket it is refused before any frame.
    r = subprocess.run([PLAYER, "--pack", pack, "--say", said[0] if said else "A", "--probe-log",
                        os.path.join(WORKDIR, "refused.ndjson")], capture_output=True, text=True, timeout=60)
    check(r.returncode == 1 and "--probe-log" in r.stderr and "--socket" in r.stderr,
          f"--probe-log without --socket refused: rc {r.returncode}, {r.stderr.strip()}")
    if KEEP:
        os.makedirs(KEEP, exist_ok=True)
        for p in (log_path, report_json, png, csv):
            shutil.copy(p, os.path.join(KEEP, "latency_example" + os.path.splitext(p)[1]))
    if FAILURES:
        print(f"{len(FAILURES)} failure(s)")
        return 1
    print(f"all probe checks passed ({N} glosses)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
