"""Integration test of the recognizer socket with the REAL player.

Usage: ipc_player_socket.py DBTOOL PLAYER CORPUS_TOML CLIENT_DIR WORKDIR

Builds the sample pack with the real signcom-dbtool, starts `signcom-player --display none --realtime
--socket WORKDIR/s.sock`, and talks to it with the Python client (player/clients/python, imported
from CLIENT_DIR), raw sockets and socat (when installed). Checks: a say round trip with events in
order and monotonic times, an unknown gloss, fingerspelling, queue vs interrupt, cancel and replace,
bad clients (malformed, wrong types, unknown command, oversized, binary garbage, half lines, a client
that never reads) while a good client keeps getting its events, and prints the latency figure
(sign-start shown_ns - received_ns, p50 / p99) at 60 Hz. Exit status 0 when all checks pass.
"""

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

DBTOOL, PLAYER, CORPUS, CLIENT_DIR, WORKDIR = sys.argv[1:6]
sys.path.insert(0, CLIENT_DIR)
from signcom_client import Client, SignComError  # noqa: E402

FPS = 60.0
PERIOD_MS = 1000.0 / FPS
FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)


def events_until_done(client, utterance, timeout=30.0):
    return client.wait_done(utterance, timeout=timeout)


def of(events, utterance):
    return [e for e in events if e.get("utterance") == utterance]


def check_order(events, plan, label):
    """accepted, then per sign sign-start, sign-end (index order), then utterance-done finished."""
    events = [e for e in events if e["event"] != "underrun"]  # interleaved, legitimately
    kinds = [(e["event"], e.get("index")) for e in events]
    expected = [("accepted", None)]
    for i in range(len(plan["signs"])):
        expected += [("sign-start", i), ("sign-end", i)]
    expected.append(("utterance-done", None))
    check(kinds == expected, f"{label}: events in order, got {kinds}")
    check(events[-1].get("reason") == "finished", f"{label}: finished")
    shown = [e["shown_ns"] for e in events if "shown_ns" in e and e["event"] != "accepted"]
    check(all(a <= b for a, b in zip(shown, shown[1:])), f"{label}: shown_ns monotonic {shown}")
    for e in events:
        if e["event"] in ("sign-start", "sign-end"):
            check(e["received_ns"] <= e["planned_ns"] <= e["shown_ns"],
                  f"{label}: received <= planned <= shown in {e}")
            check(e["gloss"] == plan["signs"][e["index"]]["gloss"], f"{label}: gloss of {e}")


def percentile(values, q):
    v = sorted(values)
    k = min(len(v) - 1, int(q * (len(v) - 1) + 0.5))
    return v[k]


def main():
    os.makedirs(WORKDIR, exist_ok=True)
    pack = os.path.join(WORKDIR, "socket_sample.scpk")
    sock_path = os.path.join(WORKDIR, "s.sock")
    stats_path = os.path.join(WORKDIR, "socket_stats.json")
    for p in (sock_path, stats_path):
        if os.path.exists(p):
            os.unlink(p)
    subprocess.run([DBTOOL, "pack", CORPUS, "-o", pack], check=True, stdout=subprocess.DEVNULL)
    log = open(os.path.join(WORKDIR, "socket_player.log"), "w")
    player = subprocess.Popen([PLAYER, "--pack", pack, "--display", "none", "--realtime", "--fps", str(int(FPS)),
                               "--socket", sock_path, "--stats-json", stats_path], stdout=log, stderr=log)
    try:
        deadline = time.monotonic() + 30
        while not os.path.exists(sock_path):
            if player.poll() is not None or time.monotonic() > deadline:
                raise SystemExit("player did not open its socket; see socket_player.log")
            time.sleep(0.05)
        run_checks(player, sock_path)
    finally:
        if player.poll() is None:
            player.send_signal(signal.SIGTERM)
        try:
            rc = player.wait(timeout=20)
        except subprocess.TimeoutExpired:
            player.kill()
            rc = -9
        log.close()
    check(rc == 0, f"player exits 0 on SIGTERM (got {rc})")
    if os.path.exists(stats_path):
        stats = json.load(open(stats_path))
        print(f"player: {stats['frames']} frames, late_frames {stats['late_frames']}, "
              f"underruns {stats['underruns']}, anim p99 {stats['anim_us_p99']:.0f} us", flush=True)
    else:
        check(False, "stats json written on SIGTERM")
    if FAILURES:
        print(f"{len(FAILURES)} failure(s)")
        return 1
    print("all socket checks passed")
    return 0


def run_checks(player, path):
    good = Client(path, timeout=20)
    glosses = good.list_glosses()
    check(glosses.get("MOI", 0) >= 1 and glosses.get("AMI", 0) >= 1, f"list-glosses has MOI and AMI: {glosses}")
    check(list(glosses) == sorted(glosses), "list-glosses sorted")
    words = [g for g in ("MOI", "DEMANDER", "AMI") if g in glosses]

    # Round trip.
    plan = good.say(words)
    events = of(events_until_done(good, plan["utterance"]), plan["utterance"])
    check_order(events, plan, "round trip")
    check(events[0]["plan"]["utterance"] == plan["utterance"], "accepted carries the plan")

    # Unknown gloss, then fingerspelling.
    try:
        good.say(["MOI", "PARIS"])
        check(False, "unknown gloss refused")
    except SignComError as e:
        check(e.code == "not_found" and "PARIS" in str(e) and e.where == "glosses[1]", f"unknown gloss error: {e} {e.where}")
    plan = good.say(["MOI", "PARIS"], fingerspell=True)
    check(plan["fingerspelled"] == ["PARIS"], f"fingerspelled words {plan['fingerspelled']}")
    spelt = [s for s in plan["signs"] if s["fingerspelled"]]
    check(len(spelt) == 5, f"one sign per letter of PARIS: {[s['gloss'] for s in plan['signs']]}")
    events = of(events_until_done(good, plan["utterance"]), plan["utterance"])
    check_order(events, plan, "fingerspell")

    # Modifiers and locations map through.
    plan = good.say([{"gloss": words[0], "reverse": True, "speed": 1.5, "repeat": 2, "location": "left"},
                     {"gloss": words[-1], "location": [0.2, 1.2, 0.3]}])
    events = of(events_until_done(good, plan["utterance"]), plan["utterance"])
    check_order(events, plan, "modifiers")
    try:
        good.say([{"gloss": words[0], "location": "behind"}])
        check(False, "unknown locus refused")
    except SignComError as e:
        check(e.code == "not_found" and "behind" in str(e), f"unknown locus: {e}")

    # Queue: the second starts after the first is done.
    a = good.say(words)
    b = good.say(words[:1])
    events = good.wait_done(b["utterance"], timeout=30)
    seq = [(e["event"], e.get("utterance")) for e in events if e["event"] != "accepted"]
    a_done = seq.index(("utterance-done", a["utterance"]))
    b_start = seq.index(("sign-start", b["utterance"]))
    check(a_done < b_start, f"queue: second starts after first done: {seq}")
    check(b["expected_start_ns"] > a["expected_start_ns"], "queue: expected start later")

    # Interrupt: the first ends cancelled, the second starts without waiting.
    a = good.say(words)
    while True:
        e = good.next_event(10)
        if e["event"] == "sign-start" and e["utterance"] == a["utterance"]:
            break
    b = good.say(words[:1], priority="interrupt")
    events = good.wait_done(b["utterance"], timeout=30)
    a_events = of(events, a["utterance"])
    check(a_events and a_events[0]["event"] == "utterance-done" and a_events[0]["reason"] == "cancelled",
          f"interrupt: first cancelled: {a_events}")
    check(len(a_events) == 1, "interrupt: no more events of the interrupted one")
    check_order(of(events, b["utterance"]), b, "interrupt")

    # Cancel the playing one (blends to idle), a pending one, an unknown one.
    a = good.say(words)
    b = good.say(words)
    check(good.cancel(b["utterance"]) == [b["utterance"]], "cancel pending")
    check(good.cancel(a["utterance"]) == [a["utterance"]], "cancel playing")
    done = {}
    deadline = time.monotonic() + 5
    while len(done) < 2 and time.monotonic() < deadline:
        e = good.next_event(5)
        if e["event"] == "utterance-done":
            done[e["utterance"]] = e["reason"]
    check(done == {a["utterance"]: "cancelled", b["utterance"]: "cancelled"}, f"cancel: {done}")
    try:
        good.cancel(999999)
        check(False, "cancel unknown refused")
    except SignComError as e:
        check(e.code == "not_found", f"cancel unknown: {e}")

    # Replace a pending utterance.
    a = good.say(words)
    b = good.say(words)
    c = good.replace(b["utterance"], words[:1])
    events = good.wait_done(c["utterance"], timeout=30)
    reasons = {e["utterance"]: e["reason"] for e in events if e["event"] == "utterance-done"}
    check(reasons.get(b["utterance"]) == "replaced" and reasons.get(a["utterance"]) == "finished"
          and reasons.get(c["utterance"]) == "finished", f"replace: {reasons}")

    # Properties.
    check(good.set("speed", 1.25) == 1.25 and good.get("speed") == 1.25, "speed property")
    good.set("speed", 1.0)
    check(good.set("camera", "face") == "face" and good.get("camera") == "face", "camera property")
    try:
        good.set("camera", "drone")
        check(False, "unknown camera refused")
    except SignComError as e:
        check(e.code == "not_found", f"unknown camera: {e}")
    check(good.set("idle", False) is False and good.get("idle") is False, "idle property")
    check(good.set("gaze", False) is False and good.get("gaze") is False, "gaze property")

    bad_clients(path, good, words)
    latency(path, words)
    good.close()
    check(player.poll() is None, "player still running")


def raw_reply(sock, buf):
    while b"\n" not in buf[0]:
        chunk = sock.recv(65536)
        if not chunk:
            raise ConnectionError("closed")
        buf[0] += chunk
    line, buf[0] = buf[0].split(b"\n", 1)
    return json.loads(line)


def raw_replies(sock, buf, n):
    out = []
    while len(out) < n:
        m = raw_reply(sock, buf)
        if "event" not in m:
            out.append(m)
    return out


def bad_clients(path, good, words):
    bad = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    bad.connect(path)
    bad.settimeout(10)
    buf = [b""]
    plan = good.say(words)  # the good client's utterance plays while the bad one misbehaves
    cases = [
        (b"{not json\n", "syntax"),
        (b'{"command": "say", "request_id": 5, "glosses": "MOI"}\n', "bad_value"),
        (b'{"command": "dance", "request_id": 6}\n', "unsupported"),
        (b"{" + b'"x":' * 0 + b'"pad": "' + b"a" * (70 * 1024) + b'"}\n', "out_of_bounds"),
        (bytes(range(256)).replace(b"\n", b"") + b"\n", "syntax"),
        (b"[" * 100 + b"\n", "syntax"),
    ]
    for line, code in cases:
        bad.sendall(line)
    replies = raw_replies(bad, buf, len(cases))
    for (line, code), r in zip(cases, replies):
        check(r["error"] != "success" and r.get("code") == code, f"bad line {line[:30]!r} -> {code}, got {r}")
    check(replies[1]["request_id"] == 5 and replies[2]["request_id"] == 6, "request_id kept on errors")
    bad.sendall(b'{"command": "ping", "request_id": 7}\n')
    r = raw_replies(bad, buf, 1)[0]
    check(r["error"] == "success", "connection stays after errors")
    bad.sendall(b'{"command": "pi')  # half a line, then gone
    bad.close()
    events = of(good.wait_done(plan["utterance"], timeout=30), plan["utterance"])
    check_order(events, plan, "good client beside a bad one")

    # socat, a real client process.
    if shutil.which("socat"):
        out = subprocess.run(["socat", "-t", "4", "-", "UNIX-CONNECT:" + path],
                             input=json.dumps({"command": "say", "request_id": 1, "glosses": words[:1]}) + "\n",
                             capture_output=True, text=True, timeout=20).stdout
        lines = [json.loads(x) for x in out.splitlines() if x.strip()]
        kinds = [m.get("event", "reply") for m in lines]
        check(kinds[:2] == ["reply", "accepted"] and "sign-start" in kinds and "sign-end" in kinds,
              f"socat round trip: {kinds}")
    else:
        print("socat not installed: skipped", flush=True)

    # A client that never reads: dropped (overflow) without stalling frames.
    lazy = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    lazy.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    lazy.connect(path)
    lazy.settimeout(0.5)
    request = b'{"command": "list-glosses"}\n' * 50
    t0 = time.monotonic()
    dropped = False
    while time.monotonic() - t0 < 15:
        try:
            lazy.sendall(request)
        except (BrokenPipeError, ConnectionResetError):
            dropped = True
            break
        except socket.timeout:
            pass
        # Frames keep running: pings answered promptly meanwhile.
        t = time.monotonic()
        good.ping()
        check(time.monotonic() - t < 0.5, "ping answered within 0.5 s while a client does not read")
    check(dropped, "a client that never reads is dropped")
    lazy.close()
    plan = good.say(words[:1])
    events = of(good.wait_done(plan["utterance"], timeout=30), plan["utterance"])
    check_order(events, plan, "after the dropped client")


def latency(path, words):
    c = Client(path, timeout=20)
    c.subscribe(["sign-start", "utterance-done"])
    samples = []
    n = int(os.environ.get("SIGNCOM_LATENCY_SAMPLES", "120"))
    for i in range(n):
        # Random phase within a frame period.
        time.sleep(0.05 + (i * 7919 % 17) / 1000.0)
        plan = c.say(words[:1], priority="interrupt")
        while True:
            e = c.next_event(10)
            if e["event"] == "sign-start" and e["utterance"] == plan["utterance"] and e["index"] == 0:
                samples.append((e["shown_ns"] - e["received_ns"]) / 1e6)
                break
    c.cancel()
    c.close()
    p50, p99 = percentile(samples, 0.5), percentile(samples, 0.99)
    budget = PERIOD_MS + 2.0
    print(f"latency received->first frame showing the sign (n={len(samples)}, {FPS:.0f} Hz, --display none): "
          f"p50 {p50:.2f} ms, p99 {p99:.2f} ms, max {max(samples):.2f} ms (budget p99 <= {budget:.2f} ms)",
          flush=True)
    # The budget holds on an unloaded machine (SIGNCOM_LATENCY_STRICT=1); on a shared CI host only the
    # median is held to it and the tail to three frame periods (scheduler wake-up jitter under load).
    check(p50 <= budget, f"latency p50 {p50:.2f} ms within {budget:.2f} ms")
    if os.environ.get("SIGNCOM_LATENCY_STRICT") == "1":
        check(p99 <= budget, f"latency p99 {p99:.2f} ms within {budget:.2f} ms")
    else:
        check(p99 <= 3 * PERIOD_MS, f"latency p99 {p99:.2f} ms within three frame periods")


if __name__ == "__main__":
    sys.exit(main())
