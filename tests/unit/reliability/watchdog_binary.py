"""The watchdog through the REAL player (docs/reliability.md "Watchdog").

Usage: watchdog_binary.py DBTOOL PLAYER FAULT_IO_SO CORPUS_TOML WORKDIR AVATAR_GLB

An honest stall: `signcom-player --display headless --out FIFO` writes each frame into a FIFO;
this script reads it for a while, then stops reading, so the frame thread blocks in write(2), as it
would on a stuck disk or a dead consumer. The player also serves --socket under a fake systemd:
NOTIFY_SOCKET is a datagram socket of this script and WATCHDOG_USEC asks for a keep-alive every
100 ms. Checks:
- while frames flow: READY=1, then WATCHDOG=1 about every 100 ms (sent from the frame thread);
- once the frame thread is stuck: no WATCHDOG=1 any more (systemd's watchdog would fire), and the
  internal watchdog (--watchdog-timeout 1.5) ends the process with exit status 70 and the line
  "signcom-player: watchdog: frame loop stuck for N s at frame F; exiting", N >= 1.5, after 1.5 to
  10 s;
- --watchdog-timeout 0: the same stall is not acted on (the process is still there after 4 s).
"""

import os
import re
import select
import signal
import socket
import subprocess
import sys
import time

DBTOOL, PLAYER, FAULT_SO, CORPUS, WORKDIR, AVATAR = sys.argv[1:7]
FAILURES = []
LINE = re.compile(r"signcom-player: watchdog: frame loop stuck for (\d+\.\d) s at frame (\d+); exiting")


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)


def start(pack, timeout_s, tag):
    fifo = os.path.join(WORKDIR, tag + ".y4m")
    notify = os.path.join(WORKDIR, tag + ".notify")
    sock = os.path.join(WORKDIR, tag + ".sock")
    for p in (fifo, notify, sock):
        if os.path.exists(p):
            os.unlink(p)
    os.mkfifo(fifo)
    ns = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    ns.bind(notify)
    ns.setblocking(False)
    # Opened first, non-blocking, so that the player's open for writing does not wait.
    rd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    env = dict(os.environ, NOTIFY_SOCKET=notify, WATCHDOG_USEC="200000")
    err = open(os.path.join(WORKDIR, tag + ".stderr"), "w+")
    proc = subprocess.Popen([PLAYER, "--pack", pack, "--socket", sock, "--display", "headless", "--size", "160x120",
                             "--avatar", AVATAR, "--out", fifo, "--realtime", "--fps", "30",
                             "--watchdog-timeout", str(timeout_s)],
                            stdout=subprocess.DEVNULL, stderr=err, env=env)
    return proc, rd, ns, err


def datagrams(ns):
    got = []
    while True:
        try:
            got.append((time.monotonic(), ns.recv(4096).decode(errors="replace")))
        except BlockingIOError:
            return got


def drain(rd, seconds, ns, proc):
    """Reads the FIFO for `seconds`; returns (bytes read, datagrams)."""
    total, msgs = 0, []
    end = time.monotonic() + seconds
    while time.monotonic() < end and proc.poll() is None:
        r, _, _ = select.select([rd, ns], [], [], 0.05)
        if rd in r:
            try:
                total += len(os.read(rd, 1 << 20))
            except BlockingIOError:
                pass
        msgs += datagrams(ns)
    return total, msgs


def main():
    os.makedirs(WORKDIR, exist_ok=True)
    pack = os.path.join(WORKDIR, "tiny.scpk")
    subprocess.run([DBTOOL, "pack", CORPUS, "-o", pack], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)

    proc, rd, ns, err = start(pack, 1.5, "stall")
    # Startup under a sanitizer and llvmpipe can be slow: wait for the first frames, then read 2 s more.
    flowed, before = 0, []
    t0 = time.monotonic()
    while time.monotonic() - t0 < 60 and proc.poll() is None and flowed == 0:
        n, m = drain(rd, 0.2, ns, proc)
        flowed += n
        before += m
    n, m = drain(rd, 2.0, ns, proc)
    flowed += n
    before += m
    t_stop = time.monotonic()
    after = []
    while proc.poll() is None and time.monotonic() - t_stop < 20:
        r, _, _ = select.select([ns], [], [], 0.05)
        after += datagrams(ns)
    rc = proc.poll()
    if rc is None:
        proc.kill()
        proc.wait()
    t_exit = time.monotonic()
    err.seek(0)
    text = err.read()
    pings_before = sum(1 for _, m in before if m == "WATCHDOG=1")
    late_pings = [t - t_stop for t, m in after if m == "WATCHDOG=1" and t - t_stop > 1.0]
    check(flowed > 0, "frames reached the FIFO before the stall")
    check(any(m == "READY=1" for _, m in before), f"READY=1 sent: {before[:3]}")
    check(pings_before >= 5, f"WATCHDOG=1 while frames flow: {pings_before} in about 2 s (expected ~20)")
    check(not late_pings, f"no WATCHDOG=1 once the frame thread is stuck: {late_pings}")
    check(rc == 70, f"exit status {rc}, expected 70 (stderr: {text[-500:]})")
    m = LINE.search(text)
    check(m is not None, f"the watchdog's line in stderr: {text[-500:]}")
    if m:
        check(float(m.group(1)) >= 1.5, f"stuck for {m.group(1)} s >= the 1.5 s timeout")
    check(1.0 <= t_exit - t_stop <= 12.0, f"exited {t_exit - t_stop:.1f} s after the reader stopped")
    os.close(rd)
    ns.close()
    print(f"stall: {flowed} bytes of frames, {pings_before} keep-alives while flowing, none after the stall; "
          f"exit {rc} {t_exit - t_stop:.1f} s after the reader stopped: '{m.group(0) if m else ''}'", flush=True)

    proc, rd, ns, err = start(pack, 0, "disabled")
    flowed = 0
    t0 = time.monotonic()
    while time.monotonic() - t0 < 60 and proc.poll() is None and flowed == 0:
        flowed += drain(rd, 0.2, ns, proc)[0]
    drain(rd, 0.5, ns, proc)
    time.sleep(4.0)
    check(flowed > 0 and proc.poll() is None, f"--watchdog-timeout 0: still running after a 4 s stall ({proc.poll()})")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    os.close(rd)
    ns.close()
    print("disabled: the stalled player was left alone (killed by the test)", flush=True)

    if FAILURES:
        print(f"{len(FAILURES)} checks failed", flush=True)
        return 1
    print("all watchdog checks passed", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
