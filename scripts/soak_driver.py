"""Soak of signcom-player under socket load (docs/reliability.md "Soak").

Usage: soak_driver.py --build DIR [--seconds N] [--workdir DIR] [--display none|headless]
                      [--talkers K] [--rss-growth-kib N] [--fd-growth N]

Packs assets/corpus with DIR's signcom-dbtool, starts DIR's signcom-player with --socket, --realtime,
--display (none by default) for N seconds, and drives it with:
- K talkers (own connections, subscribed to every event): random utterances of 1 to 4 glosses from
  the pack's list-glosses, mostly queued, one in ten interrupting, one in ten cancelled shortly after
  it was accepted; each waits for its utterance-done;
- one flooder: malformed lines without pause (broken JSON, wrong types, unknown commands, binary
  bytes, lines over the 64 KiB limit, half lines), reading and discarding the error replies;
- one client that never reads: it subscribes to every event, then only sends; the player closes it
  on overflow and it connects again.
Once a second it samples the player's VmRSS and open descriptors (/proc/PID). At the end it sends
SIGTERM and reads --stats-json. It prints the report and writes it to WORKDIR/soak-report.json;
exit status 1 when the player crashed or exited non-zero, the timeline underran, no utterance
finished, or RSS (median of the last minute minus that of the first) or the fd count grew by more
than the bounds. With N < 180 the windows are N/3 long.
"""

import argparse
import json
import os
import random
import signal
import socket
import statistics
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "player", "clients", "python"))
from signcom_client import Client, SignComError  # noqa: E402
from signcom_client.client import ConnectionClosed  # noqa: E402


class Counters:
    def __init__(self):
        self.lock = threading.Lock()
        self.c = {}

    def add(self, key, n=1):
        with self.lock:
            self.c[key] = self.c.get(key, 0) + n


def talker(path, glosses, stop, counters, seed):
    rnd = random.Random(seed)
    while not stop.is_set():
        try:
            with Client(path, timeout=30.0) as c:
                c.subscribe()
                while not stop.is_set():
                    words = [rnd.choice(glosses) for _ in range(rnd.randint(1, 4))]
                    r = rnd.random()
                    priority = "interrupt" if r < 0.1 else None
                    plan = c.say(words, priority=priority)
                    counters.add("said")
                    if r > 0.9:
                        time.sleep(rnd.uniform(0.05, 0.5))
                        try:
                            c.cancel(plan["utterance"])
                        except SignComError:
                            pass  # it had already ended
                    for e in c.wait_done(plan["utterance"], timeout=60.0):
                        if e.get("event") == "underrun":
                            counters.add("underrun_events")
                        if e.get("event") == "utterance-done" and e.get("utterance") == plan["utterance"]:
                            counters.add("done_" + e.get("reason", "?"))
        except (OSError, SignComError, TimeoutError, ValueError) as e:
            if stop.is_set():
                return
            counters.add("talker_errors")
            counters.add("talker_error:" + type(e).__name__)
            time.sleep(0.2)


MALFORMED = [
    b"{", b"}", b"[]", b"null", b"{\"command\":}", b"{\"command\":\"say\"}", b"{\"command\":\"say\",\"glosses\":42}",
    b"{\"command\":\"say\",\"glosses\":[\"\"]}", b"{\"command\":\"nope\"}", b"{\"command\":\"say\",\"glosses\":[1,2,3]}",
    b"\xff\xfe\x00garbage\x01", b"{\"command\":\"set\",\"property\":\"idle\",\"value\":\"x\"}",
    b"{\"a\":" * 40, b"{\"command\":\"cancel\",\"utterance\":-1}", b"\"just a string\"",
]


def flooder(path, stop, counters):
    rnd = random.Random(7)
    while not stop.is_set():
        try:
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.connect(path)
            s.setblocking(False)
            sent = 0
            while not stop.is_set():
                r = rnd.random()
                if r < 0.02:
                    line = b"x" * 70000 + b"\n"  # over the line limit
                elif r < 0.1:
                    line = bytes(rnd.randrange(256) for _ in range(rnd.randint(1, 200))) + b"\n"
                elif r < 0.15:
                    line = b"{\"command\":\"pi"  # half a line; the next write completes it or not
                else:
                    line = rnd.choice(MALFORMED) + b"\n"
                try:
                    s.sendall(line)
                    sent += 1
                except BlockingIOError:
                    pass
                try:
                    while s.recv(1 << 16):
                        counters.add("flood_replies")
                except BlockingIOError:
                    pass
                if sent % 50 == 0:
                    time.sleep(0.01)  # about 2,000 lines a second at most
            counters.add("flood_lines", sent)
            s.close()
        except OSError:
            counters.add("flood_reconnects")
            time.sleep(0.1)


def never_reader(path, glosses, stop, counters):
    while not stop.is_set():
        try:
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.connect(path)
            s.sendall(b"{\"command\":\"subscribe\",\"request_id\":1}\n")
            counters.add("never_reader_connections")
            while not stop.is_set():
                s.sendall(b"{\"command\":\"ping\",\"request_id\":2}\n" * 64)
                time.sleep(0.05)
        except OSError:
            time.sleep(0.2)  # closed by the player (overflow): connect again
        finally:
            s.close()


def sample(pid):
    rss = None
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1])
    fds = len(os.listdir(f"/proc/{pid}/fd"))
    return rss, fds


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--seconds", type=float, default=600)
    ap.add_argument("--workdir", default=None)
    ap.add_argument("--display", default="none")
    ap.add_argument("--talkers", type=int, default=3)
    ap.add_argument("--rss-growth-kib", type=int, default=4096)
    ap.add_argument("--fd-growth", type=int, default=2)
    a = ap.parse_args()
    build = os.path.abspath(a.build)
    work = os.path.abspath(a.workdir or os.path.join(build, "soak"))
    os.makedirs(work, exist_ok=True)
    dbtool = os.path.join(build, "dbtool", "tool", "signcom-dbtool")
    player = os.path.join(build, "player", "app", "signcom-player")
    pack = os.path.join(work, "soak.scpk")
    sock = os.path.join(work, "soak.sock")
    stats_path = os.path.join(work, "soak-stats.json")
    for p in (sock, stats_path):
        if os.path.exists(p):
            os.unlink(p)
    subprocess.run([dbtool, "pack", os.path.join(ROOT, "assets", "corpus", "corpus.toml"), "-o", pack], check=True,
                   stdout=subprocess.DEVNULL)
    log = open(os.path.join(work, "soak-player.log"), "w")
    cmd = [player, "--pack", pack, "--socket", sock, "--realtime", "--display", a.display, "--stats-json", stats_path]
    if a.display != "none":
        cmd += ["--size", "320x240", "--avatar", os.path.join(ROOT, "assets", "avatar", "signer.glb")]
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    t0 = time.monotonic()
    while not os.path.exists(sock) and proc.poll() is None and time.monotonic() - t0 < 60:
        time.sleep(0.05)
    if proc.poll() is not None:
        print(f"soak: the player exited at start with {proc.returncode}; see {log.name}")
        return 1
    time.sleep(0.2)
    with Client(sock) as c:
        glosses = sorted(c.list_glosses())

    stop = threading.Event()
    counters = Counters()
    threads = [threading.Thread(target=talker, args=(sock, glosses, stop, counters, 100 + i)) for i in range(a.talkers)]
    threads.append(threading.Thread(target=flooder, args=(sock, stop, counters)))
    threads.append(threading.Thread(target=never_reader, args=(sock, glosses, stop, counters)))
    for t in threads:
        t.daemon = True
        t.start()

    samples = []  # (seconds since start, rss KiB, fds)
    start = time.monotonic()
    crashed = None
    while time.monotonic() - start < a.seconds:
        if proc.poll() is not None:
            crashed = proc.returncode
            break
        try:
            rss, fds = sample(proc.pid)
            samples.append((time.monotonic() - start, rss, fds))
        except OSError:
            pass
        time.sleep(1.0)
    stop.set()
    for t in threads:
        t.join(timeout=70)
    if crashed is None:
        proc.send_signal(signal.SIGTERM)
        try:
            rc = proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            rc = proc.wait()
    else:
        rc = crashed
    elapsed = time.monotonic() - start
    stats = json.load(open(stats_path)) if os.path.exists(stats_path) else {}

    window = min(60.0, elapsed / 3)
    first = [s for s in samples if s[0] <= window]
    last = [s for s in samples if s[0] >= samples[-1][0] - window] if samples else []
    med = lambda xs, k: statistics.median(x[k] for x in xs) if xs else 0  # noqa: E731
    rss_growth = med(last, 1) - med(first, 1)
    fd_growth = max(x[2] for x in last) - max(x[2] for x in first) if first and last else 0
    c = dict(sorted(counters.c.items()))
    report = {
        "seconds": round(elapsed, 1), "display": a.display, "talkers": a.talkers, "exit_status": rc,
        "utterances_said": c.get("said", 0), "utterances_finished": c.get("done_finished", 0),
        "utterances_cancelled": c.get("done_cancelled", 0), "utterances_replaced": c.get("done_replaced", 0),
        "frames": stats.get("frames"), "underruns": stats.get("underruns"),
        "stream_underruns": stats.get("stream_underruns"), "late_frames": stats.get("late_frames"),
        "damaged": stats.get("damaged"), "resident_bytes_max": stats.get("resident_bytes_max"),
        "window_s": round(window, 1), "rss_kib_first": med(first, 1), "rss_kib_last": med(last, 1),
        "rss_growth_kib": rss_growth, "rss_kib_max": max((s[1] for s in samples), default=0),
        "fds_first": max((x[2] for x in first), default=0), "fds_last": max((x[2] for x in last), default=0),
        "fd_growth": fd_growth, "fds_max": max((s[2] for s in samples), default=0),
        "bounds": {"rss_growth_kib": a.rss_growth_kib, "fd_growth": a.fd_growth}, "clients": c,
    }
    with open(os.path.join(work, "soak-report.json"), "w") as f:
        json.dump(report, f, indent=2)
    with open(os.path.join(work, "soak-samples.tsv"), "w") as f:
        f.write("seconds\trss_kib\tfds\n")
        for s in samples:
            f.write(f"{s[0]:.1f}\t{s[1]}\t{s[2]}\n")
    print(json.dumps(report, indent=2))

    problems = []
    if crashed is not None:
        problems.append(f"the player exited during the soak with {crashed}")
    elif rc != 0:
        problems.append(f"the player exited with {rc} after SIGTERM")
    # The timeline's underruns are frames that held a pose for want of data: they must be 0. The
    # streamer's misses (stream_underruns) are reported only: a brand-new utterance's first fragments
    # cannot have been prefetched (docs/protocol.md "underrun"), and the handover covers them.
    if stats.get("underruns", 1) != 0:
        problems.append(f"underruns: {stats.get('underruns')} (timeline)")
    if report["utterances_finished"] == 0:
        problems.append("no utterance finished")
    if rss_growth > a.rss_growth_kib:
        problems.append(f"RSS grew by {rss_growth} KiB (bound {a.rss_growth_kib})")
    if fd_growth > a.fd_growth:
        problems.append(f"open fds grew by {fd_growth} (bound {a.fd_growth})")
    for p in problems:
        print("soak: FAIL:", p)
    print("soak:", "FAILED" if problems else "passed", f"(report in {work}/soak-report.json)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
