#!/usr/bin/env python3
"""Recognizer socket measurements and checks with the REAL player (docs/protocol.md).

Usage: bench_ipc_socket.py [--build DIR] [--work DIR] MODE [options]
  flood    one client sends --rate malformed lines per second for --seconds while another says
           one-gloss utterances (interrupting, at spread phases); the same player first runs the
           good client alone for --seconds (the unloaded run), then both, then the good client alone
           again. Prints, per run, the good client's latencies (request -> reply, gloss received ->
           sign-start shown_ns) and the frame loop's frame times (`stats`: poll at the frame's start to
           the return of present, and present to present), medians and p99, and the flood/unloaded
           ratios. --check: a short functional run for ctest (see check_flood); exit 1 on failure.
  latency  --samples one-gloss interrupting says at spread phases: gloss received -> sign-start
           shown_ns (the return of the present of the first frame showing the sign), p50 / p99, and
           request -> reply.
  peers    ctest: the peer allow-list and the client cap through the real binary.
Common options: --display none|headless (default: none for flood, headless for latency), --fps 60.
The player runs from the repository root (assets/) with --realtime; the pack is built from
assets/corpus/corpus.toml by the build's signcom-dbtool. Standard library only.
"""

import argparse
import json
import os
import select
import signal
import socket
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "player", "clients", "python"))
from signcom_client import Client, SignComError  # noqa: E402

FAILURES = []

# Malformed lines of the flood, cycled: bad JSON, binary bytes, a wrong type, an unknown command.
FLOOD_LINES = [
    b"{not json\n",
    bytes(range(1, 10)) + bytes(range(11, 40)) + b"\n",
    b'{"command":"say","request_id":1,"glosses":"MOI"}\n',
    b'{"command":"dance"}\n',
]


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)
    return cond


def percentile(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]


class Player:
    """signcom-player --socket in the background; stop() sends SIGTERM and returns the exit status."""

    def __init__(self, args, work, extra, display):
        self.sock = os.path.join(work, "bench.sock")
        if os.path.exists(self.sock):
            os.unlink(self.sock)
        self.log_path = os.path.join(work, "player.log")
        self.log = open(self.log_path, "w")
        self.stats_path = os.path.join(work, "player_stats.json")
        if os.path.exists(self.stats_path):
            os.unlink(self.stats_path)
        cmd = [args.player, "--pack", args.pack, "--display", display, "--realtime", "--fps", str(args.fps),
               "--socket", self.sock, "--stats-json", self.stats_path] + extra
        if display != "none":
            cmd += ["--size", args.size]
        self.cmd = cmd
        self.proc = subprocess.Popen(cmd, cwd=ROOT, stdout=self.log, stderr=self.log)
        deadline = time.monotonic() + 60
        while not os.path.exists(self.sock):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise SystemExit(f"player did not open its socket; see {self.log_path}")
            time.sleep(0.02)

    def running(self):
        return self.proc.poll() is None

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            rc = self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            rc = -9
        self.log.close()
        return rc

    def run_stats(self):
        """The player's --stats-json after stop(), or {}."""
        try:
            return json.load(open(self.stats_path))
        except (OSError, ValueError):
            return {}


def ensure_pack(args):
    if args.pack:
        return
    args.pack = os.path.join(args.work, "bench_sample.scpk")
    corpus = os.path.join(ROOT, "assets", "corpus", "corpus.toml")
    if not os.path.exists(args.pack) or os.path.getmtime(args.pack) < os.path.getmtime(corpus):
        subprocess.run([args.dbtool, "pack", corpus, "-o", args.pack], check=True, cwd=ROOT,
                       stdout=subprocess.DEVNULL)


# ---------------------------------------------------------------------------------------------
# The flood runs in slots: slot k of `slot_s` seconds from a common CLOCK_MONOTONIC origin t0 has
# the flood on when k is odd (off, on, off, ..., off), so that the unloaded and the flooded figures
# come from the same minutes of a machine whose background load varies.

def slot_of(t_ns, t0_ns, slot_ns):
    return (t_ns - t0_ns) // slot_ns


def good_client_run(path, gloss, t0_ns, slot_ns, nslots, record):
    """Says `gloss` (priority interrupt) every 40-80 ms over the slots. Returns its samples (slot,
    request -> reply ms, gloss received -> sign-start shown ms, request -> server read ms) and appends
    every event of its utterances to record[utterance]."""
    c = Client(path, timeout=20)
    c.subscribe(["accepted", "sign-start", "sign-end", "utterance-done", "error", "overflow"])
    samples, said = [], []
    end_ns = t0_ns + nslots * slot_ns
    i = 0
    while True:
        time.sleep(0.04 + (i * 7919 % 41) / 1000.0)  # spread over frame phases
        i += 1
        t0 = time.monotonic_ns()
        if t0 >= end_ns:
            break
        plan = c.say([gloss], priority="interrupt")
        reply_ms = (time.monotonic_ns() - t0) / 1e6
        u = plan["utterance"]
        said.append(u)
        record.setdefault(u, [])
        while True:
            e = c.next_event(10)
            if "utterance" in e:
                record.setdefault(e["utterance"], []).append(e)
            if e["event"] == "sign-start" and e.get("utterance") == u and e.get("index") == 0:
                samples.append({"slot": slot_of(t0, t0_ns, slot_ns), "reply_ms": reply_ms,
                                "shown_ms": (e["shown_ns"] - e["received_ns"]) / 1e6,
                                "read_ms": (e["received_ns"] - t0) / 1e6})
                break
    if said:
        c.cancel()
        for e in c.wait_done(said[-1], timeout=10):
            if "utterance" in e:
                record.setdefault(e["utterance"], []).append(e)
    c.close()
    return samples, said


def check_events_in_order(record, said, label):
    """Per utterance: accepted first, sign-start/sign-end alternating from index 0, one
    utterance-done last (finished or cancelled); shown_ns non-decreasing."""
    ok = True
    for u in said:
        ev = [e for e in record.get(u, []) if e["event"] != "underrun"]
        kinds = [e["event"] for e in ev]
        good = bool(kinds) and kinds[0] == "accepted" and kinds[-1] == "utterance-done" and \
            kinds.count("utterance-done") == 1
        signs = [(e["event"], e["index"]) for e in ev if e["event"] in ("sign-start", "sign-end")]
        expect = [("sign-start", k // 2) if k % 2 == 0 else ("sign-end", k // 2) for k in range(len(signs))]
        good = good and signs == expect and len(signs) >= 1
        shown = [e["shown_ns"] for e in ev if e["event"] in ("sign-start", "sign-end")]
        good = good and all(a <= b for a, b in zip(shown, shown[1:]))
        if not good:
            ok = check(False, f"{label}: events of utterance {u} in order: {kinds} {signs}")
            break
    return ok


# The flood client: a separate process (the good client's timing does not share its interpreter),
# cheap per line (no JSON decoding of the replies: they are counted by their first bytes).

def flood_client_main(path, rate, t0_ns, slot_ns, nslots, out_path):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect(path)
    s.setblocking(False)
    batch_period = 0.01
    per_batch = max(1, int(round(rate * batch_period)))
    payload = b"".join(FLOOD_LINES[i % len(FLOOD_LINES)] for i in range(per_batch))
    sent = errors = other = 0
    dropped = False
    pending = b""
    buf = b""
    end_ns = t0_ns + nslots * slot_ns

    def read_some():
        nonlocal buf, errors, other, dropped
        while True:
            try:
                chunk = s.recv(1 << 16)
            except BlockingIOError:
                return
            except (ConnectionResetError, BrokenPipeError):
                dropped = True
                return
            if not chunk:
                dropped = True
                return
            buf += chunk
            *lines, buf = buf.split(b"\n")
            for line in lines:
                if line.startswith(b'{"event"'):
                    continue  # the good client's events: every client is subscribed by default
                if b'"error":"success"' in line:
                    other += 1
                else:
                    errors += 1

    next_t = None
    while not dropped:
        now = time.monotonic_ns()
        if now >= end_ns:
            break
        flooding = now >= t0_ns and slot_of(now, t0_ns, slot_ns) % 2 == 1
        if flooding:
            if next_t is None:
                next_t = now
            if now >= next_t:
                pending += payload
                sent += per_batch
                next_t += int(batch_period * 1e9)
        else:
            next_t = None
        if pending:
            try:
                n = s.send(pending)
                pending = pending[n:]
            except BlockingIOError:
                pass
            except (ConnectionResetError, BrokenPipeError):
                dropped = True
        read_some()
        wait = 0.01 if next_t is None else max(0.0, min((next_t - time.monotonic_ns()) / 1e9, 0.01))
        select.select([s], [s] if pending else [], [], wait)
    unsent_lines = pending.count(b"\n")  # never offered to the server: not counted as sent
    sent -= unsent_lines
    deadline = time.monotonic() + 10
    while errors + other < sent and not dropped and time.monotonic() < deadline:
        select.select([s], [], [], 0.05)
        read_some()
    s.close()
    flood_s = (nslots // 2) * slot_ns / 1e9
    json.dump({"sent": sent, "errors": errors, "other": other, "dropped": dropped, "seconds": flood_s,
               "unsent_at_end": unsent_lines}, open(out_path, "w"))


def stats_per_slot(path, t0_ns, slot_ns, nslots, out):
    """Control client: at each slot boundary takes the player's frame times of the slot that ended
    (stats with reset)."""
    c = Client(path, timeout=20)
    for k in range(nslots + 1):
        delay = (t0_ns + k * slot_ns - time.monotonic_ns()) / 1e9
        if delay > 0:
            time.sleep(delay)
        st = c.stats(reset=True)
        if k > 0:
            out.append((k - 1, st["player"], st["server"]))
        else:
            out.append((-1, st["player"], st["server"]))
    c.close()


def median(values):
    return percentile(values, 0.5)


def summarize(samples, slots):
    return {"reply_p50": percentile([x["reply_ms"] for x in samples], 0.5),
            "reply_p99": percentile([x["reply_ms"] for x in samples], 0.99),
            "read_p99": percentile([x["read_ms"] for x in samples], 0.99),
            "shown_p50": percentile([x["shown_ms"] for x in samples], 0.5),
            "shown_p99": percentile([x["shown_ms"] for x in samples], 0.99),
            "frame_p50": median([p["frame_ms_p50"] for _, p, _ in slots]),
            "frame_p99": median([p["frame_ms_p99"] for _, p, _ in slots]),
            "frame_p99_max": max([p["frame_ms_p99"] for _, p, _ in slots] or [float("nan")]),
            "interval_p99": median([p["interval_ms_p99"] for _, p, _ in slots]),
            "n": len(samples), "frames": sum(p["frames"] for _, p, _ in slots), "slots": len(slots)}


def print_run(name, s):
    print(f"  {name:<9} n={s['n']:<4} reply p50 {s['reply_p50']:6.2f} p99 {s['reply_p99']:6.2f} ms "
          f"(send -> server read p99 {s['read_p99']:6.2f}) | received->shown p50 {s['shown_p50']:6.2f} "
          f"p99 {s['shown_p99']:6.2f} ms | frame work p50 {s['frame_p50']:6.3f} p99 {s['frame_p99']:6.3f} ms "
          f"(worst slot {s['frame_p99_max']:6.3f}) | present interval p99 {s['interval_p99']:6.2f} ms "
          f"({s['frames']} frames, {s['slots']} slots)", flush=True)


def mode_flood(args):
    import threading
    ensure_pack(args)
    display = args.display or "none"
    seconds = args.seconds if args.seconds else (2.5 if args.check else 10.0)
    slot_s = args.slot if args.slot else (1.25 if args.check else 2.0)
    n_on = max(1, int(round(seconds / slot_s)))
    nslots = 2 * n_on + 1
    slot_ns = int(slot_s * 1e9)
    p = Player(args, args.work, [], display)
    results = {}
    try:
        ctl = Client(p.sock, timeout=20)
        glosses = ctl.list_glosses()
        gloss = "MOI" if "MOI" in glosses else sorted(glosses)[0]
        server_before = ctl.stats()["server"]
        ctl.close()
        record = {}
        flood_out = os.path.join(args.work, "flood_client.json")
        if os.path.exists(flood_out):
            os.unlink(flood_out)
        t0_ns = time.monotonic_ns() + int(0.5e9)
        flood = subprocess.Popen([sys.executable, os.path.abspath(__file__), "flood-client", p.sock,
                                  str(args.rate), str(t0_ns), str(slot_ns), str(nslots), flood_out])
        slots = []
        ctl_thread = threading.Thread(target=stats_per_slot, args=(p.sock, t0_ns, slot_ns, nslots, slots))
        ctl_thread.start()
        samples, said = good_client_run(p.sock, gloss, t0_ns, slot_ns, nslots, record)
        ctl_thread.join(timeout=nslots * slot_s + 30)
        flood.wait(timeout=nslots * slot_s + 30)
        with Client(p.sock, timeout=20) as c:
            server_after = c.stats()["server"]
        results["flood_client"] = json.load(open(flood_out))
        results["flood_server"] = {k: server_after[k] - server_before[k]
                                   for k in ("requests", "request_errors", "dropped")}
        for name, parity in (("unloaded", 0), ("flood", 1)):
            results[name] = summarize([x for x in samples if x["slot"] % 2 == parity],
                                      [sl for sl in slots if sl[0] >= 0 and sl[0] % 2 == parity])
        check_events_in_order(record, said, "good client")
        check(len(samples) == len(said) and said, f"every say got its reply and its sign-start ({len(said)} says)")
        check(results["flood"]["n"] > 0 and results["unloaded"]["n"] > 0, "samples with and without the flood")
        check(p.running(), "player running after the flood")
    finally:
        rc = p.stop()
    check(rc == 0, f"player exits 0 on SIGTERM (got {rc}); see {p.log_path}")
    f = results.get("flood_client", {})
    print(f"flood: {display} display, {args.fps} Hz, {nslots} slots of {slot_s:.2f} s (flood in the odd ones, "
          f"{n_on * slot_s:.1f} s in all); command: {' '.join(p.cmd)}")
    if f:
        print(f"  flood client: {f['sent']} malformed lines in {f['seconds']:.2f} s of flood "
              f"({f['sent'] / max(f['seconds'], 1e-9):.0f}/s), {f['errors']} error replies, "
              f"dropped {f['dropped']}; server: {results['flood_server']}", flush=True)
        check(f["dropped"] or f["errors"] == f["sent"],
              f"every flood line got an error reply, or the flood client was dropped: {f}")
        check(f["other"] == 0, f"no success reply to a malformed line: {f}")
        check(f["sent"] >= args.rate * n_on * slot_s * 0.2,
              f"the flood reached the server ({f['sent']} lines of {args.rate * n_on * slot_s:.0f})")
    for name in ("unloaded", "flood"):
        if name in results:
            print_run(name, results[name])
    if "flood" in results:
        base, fl = results["unloaded"], results["flood"]
        keys = ("reply_p50", "reply_p99", "shown_p50", "shown_p99", "frame_p50", "frame_p99")
        ratios = {k: fl[k] / base[k] if base[k] else float("nan") for k in keys}
        print("  flood/unloaded: " + ", ".join(f"{k} {v:.3f}" for k, v in ratios.items()), flush=True)
        if not args.check:
            worst = max(ratios[k] for k in ("reply_p50", "reply_p99", "shown_p50", "shown_p99", "frame_p99"))
            print(f"  criterion (<= 1.10: both latencies' p50 and p99, frame work p99): "
                  f"{'met' if worst <= 1.10 else 'NOT met'} (worst {worst:.3f})", flush=True)
    return report()


def mode_latency(args):
    ensure_pack(args)
    display = args.display or "headless"
    p = Player(args, args.work, [], display)
    try:
        c = Client(p.sock, timeout=20)
        glosses = c.list_glosses()
        gloss = "MOI" if "MOI" in glosses else sorted(glosses)[0]
        c.subscribe(["sign-start"])
        c.stats(reset=True)
        shown, reply = [], []
        for i in range(args.samples):
            time.sleep(0.05 + (i * 7919 % 17) / 1000.0)
            t0 = time.monotonic_ns()
            plan = c.say([gloss], priority="interrupt")
            reply.append((time.monotonic_ns() - t0) / 1e6)
            while True:
                e = c.next_event(10)
                if e["event"] == "sign-start" and e["utterance"] == plan["utterance"] and e["index"] == 0:
                    shown.append((e["shown_ns"] - e["received_ns"]) / 1e6)
                    break
        frames = c.stats()["player"]
        c.cancel()
        c.close()
    finally:
        rc = p.stop()
    check(rc == 0, f"player exits 0 (got {rc})")
    period = 1000.0 / args.fps
    budget = period + 2.0
    p50, p99 = percentile(shown, 0.5), percentile(shown, 0.99)
    print(f"latency: {' '.join(p.cmd)}")
    print(f"  gloss received -> sign-start shown_ns (n={len(shown)}): p50 {p50:.2f} ms, p99 {p99:.2f} ms, "
          f"max {max(shown):.2f} ms; budget p99 <= {budget:.2f} ms: {'met' if p99 <= budget else 'NOT met'}")
    print(f"  request -> reply: p50 {percentile(reply, 0.5):.2f} ms, p99 {percentile(reply, 0.99):.2f} ms")
    st = p.run_stats()
    print(f"  player: {st.get('frames')} frames, late_frames {st.get('late_frames')}, "
          f"stream_underruns {st.get('stream_underruns')}, underruns {st.get('underruns')}")
    print(f"  frame work p50 {frames['frame_ms_p50']:.2f} ms, p99 {frames['frame_ms_p99']:.2f} ms; "
          f"present interval p99 {frames['interval_ms_p99']:.2f} ms ({frames['frames']} frames)", flush=True)
    return report()


# ---------------------------------------------------------------------------------------------
# Peers: the allow-list and the client cap.

def refused(path):
    """Connects; True when the server sends an error event and closes without answering a ping."""
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(10)
    s.connect(path)
    try:
        s.sendall(b'{"command":"ping","request_id":1}\n')
    except (BrokenPipeError, ConnectionResetError):
        pass
    data = b""
    try:
        while True:
            chunk = s.recv(65536)
            if not chunk:
                break
            data += chunk
            if b'"request_id":1' in data:
                break
    except (ConnectionResetError, socket.timeout):
        pass
    s.close()
    lines = [json.loads(x) for x in data.splitlines() if x.strip()]
    return lines, bool(lines) and lines[0].get("event") == "error" and \
        not any(m.get("request_id") == 1 for m in lines)


def mode_peers(args):
    ensure_pack(args)
    uid = os.geteuid()
    cases = [
        (["--socket-deny-own-uid"], True, "own uid denied, none allowed"),
        (["--socket-deny-own-uid", "--socket-allow-uid", str(uid + 1)], True, "another uid allowed"),
        (["--socket-deny-own-uid", "--socket-allow-uid", str(uid)], False, "own uid allowed by --socket-allow-uid"),
        (["--socket-deny-own-uid", "--socket-allow-gid", str(os.getegid())], False, "own gid allowed"),
    ]
    for extra, want_refused, label in cases:
        p = Player(args, args.work, extra, "none")
        try:
            lines, was_refused = refused(p.sock)
            check(was_refused == want_refused, f"{label}: refused={was_refused}, got {lines}")
            if want_refused:
                check(lines and "allow-list" in lines[0].get("message", ""), f"{label}: names the allow-list: {lines}")
            else:
                with Client(p.sock, timeout=10) as c:
                    check(c.ping() > 0, f"{label}: ping")
            check(p.running(), f"{label}: player running")
        finally:
            rc = p.stop()
        check(rc == 0, f"{label}: player exits 0 (got {rc})")
    # The client cap: N clients served, the N+1-th refused, a slot freed is reused.
    n = 3
    p = Player(args, args.work, ["--socket-max-clients", str(n)], "none")
    try:
        clients = [Client(p.sock, timeout=10) for _ in range(n)]
        for c in clients:
            check(c.ping() > 0, "clients within the cap answered")
        lines, was_refused = refused(p.sock)
        check(was_refused and "too many clients" in lines[0].get("message", ""),
              f"client {n + 1} of --socket-max-clients {n} refused: {lines}")
        for c in clients:
            check(c.ping() > 0, "clients within the cap still answered")
        clients.pop().close()
        time.sleep(0.2)  # the server sees the close at its next poll
        with Client(p.sock, timeout=10) as c:
            check(c.ping() > 0, "a freed slot takes a new client")
        for c in clients:
            c.close()
        check(p.running(), "cap: player running")
    finally:
        rc = p.stop()
    check(rc == 0, f"cap: player exits 0 (got {rc})")
    return report()


def report():
    if FAILURES:
        print(f"{len(FAILURES)} failure(s)")
        return 1
    print("ok")
    return 0


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "flood-client":
        a = sys.argv[2:]
        flood_client_main(a[0], float(a[1]), int(a[2]), int(a[3]), int(a[4]), a[5])
        return 0
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["flood", "latency", "peers"])
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--player")
    ap.add_argument("--dbtool")
    ap.add_argument("--pack")
    ap.add_argument("--work")
    ap.add_argument("--display", choices=["none", "headless"])
    ap.add_argument("--size", default="320x240")
    ap.add_argument("--fps", type=int, default=60)
    ap.add_argument("--seconds", type=float)
    ap.add_argument("--rate", type=float, default=10000.0)
    ap.add_argument("--slot", type=float, help="flood slot seconds (default 2, --check 1.25)")
    ap.add_argument("--samples", type=int, default=300)
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    args.player = args.player or os.path.join(args.build, "player", "app", "signcom-player")
    args.dbtool = args.dbtool or os.path.join(args.build, "dbtool", "tool", "signcom-dbtool")
    args.work = args.work or os.path.join(args.build, "bench", "ipc_socket")
    os.makedirs(args.work, exist_ok=True)
    return {"flood": mode_flood, "latency": mode_latency, "peers": mode_peers}[args.mode](args)


if __name__ == "__main__":
    sys.exit(main())
