#!/usr/bin/env python3
"""Recognizer socket measurements and checks with the REAL player (issue 7, docs/protocol.md).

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
        cmd = [args.player, "--pack", args.pack, "--display", display, "--realtime", "--fps", str(args.fps),
               "--socket", self.sock] + extra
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


def ensure_pack(args):
    if args.pack:
        return
    args.pack = os.path.join(args.work, "bench_sample.scpk")
    corpus = os.path.join(ROOT, "assets", "corpus", "corpus.toml")
    if not os.path.exists(args.pack) or os.path.getmtime(args.pack) < os.path.getmtime(corpus):
        subprocess.run([args.dbtool, "pack", corpus, "-o", args.pack], check=True, cwd=ROOT,
                       stdout=subprocess.DEVNULL)


# ---------------------------------------------------------------------------------------------
# The good client: interrupting one-gloss says at spread phases; latencies and event order.

def good_client_run(path, gloss, seconds, label, record):
    """Says `gloss` (priority interrupt) every 80-160 ms for `seconds`. Returns the samples and
    appends every event of its utterances to record[utterance]."""
    c = Client(path, timeout=20)
    c.subscribe(["accepted", "sign-start", "sign-end", "utterance-done", "error", "overflow"])
    reply_ms, shown_ms = [], []
    said = []
    end = time.monotonic() + seconds
    i = 0
    while time.monotonic() < end:
        time.sleep(0.08 + (i * 7919 % 81) / 1000.0)  # spread over frame phases
        i += 1
        t0 = time.monotonic_ns()
        plan = c.say([gloss], priority="interrupt")
        reply_ms.append((time.monotonic_ns() - t0) / 1e6)
        u = plan["utterance"]
        said.append(u)
        record.setdefault(u, [])
        while True:
            e = c.next_event(10)
            if "utterance" in e:
                record.setdefault(e["utterance"], []).append(e)
            if e["event"] == "sign-start" and e.get("utterance") == u and e.get("index") == 0:
                shown_ms.append((e["shown_ns"] - e["received_ns"]) / 1e6)
                break
    last = said[-1] if said else None
    if last is not None:
        c.cancel()
        for e in c.wait_done(last, timeout=10):
            if "utterance" in e:
                record.setdefault(e["utterance"], []).append(e)
    c.close()
    return {"label": label, "said": said, "reply_ms": reply_ms, "shown_ms": shown_ms}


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
        expect = []
        for k in range(len(signs)):
            expect.append(("sign-start", k // 2) if k % 2 == 0 else ("sign-end", k // 2))
        good = good and signs == expect and len(signs) >= 1
        shown = [e["shown_ns"] for e in ev if e["event"] in ("sign-start", "sign-end")]
        good = good and all(a <= b for a, b in zip(shown, shown[1:]))
        if not good:
            ok = check(False, f"{label}: events of utterance {u} in order: {kinds} {signs}")
            break
    return ok


# ---------------------------------------------------------------------------------------------
# The flood client (a separate process, so that the good client's timing does not share its GIL).

def flood_client_main(path, rate, seconds, out_path):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect(path)
    s.setblocking(False)
    batch_period = 0.01
    per_batch = max(1, int(round(rate * batch_period)))
    payload = b"".join(FLOOD_LINES[i % len(FLOOD_LINES)] for i in range(per_batch))
    sent = 0
    errors = other = 0
    dropped = False
    pending = b""
    buf = b""
    t_start = time.monotonic()
    next_t = t_start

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
                m = json.loads(line)
                if "event" in m:
                    continue  # the good client's events: every client is subscribed by default
                if m.get("error") != "success":
                    errors += 1
                else:
                    other += 1

    while time.monotonic() - t_start < seconds and not dropped:
        now = time.monotonic()
        if now >= next_t:
            pending += payload
            sent += per_batch
            next_t += batch_period
        if pending:
            try:
                n = s.send(pending)
                pending = pending[n:]
            except BlockingIOError:
                pass
            except (ConnectionResetError, BrokenPipeError):
                dropped = True
        read_some()
        select.select([s], [s] if pending else [], [], max(0.0, min(next_t - time.monotonic(), 0.01)))
    elapsed = time.monotonic() - t_start
    # Unsent bytes were never offered to the server: not counted as sent.
    unsent_lines = pending.count(b"\n")
    sent -= unsent_lines
    deadline = time.monotonic() + 10
    while errors + other < sent and not dropped and time.monotonic() < deadline:
        select.select([s], [], [], 0.05)
        read_some()
    s.close()
    json.dump({"sent": sent, "errors": errors, "other": other, "dropped": dropped, "seconds": elapsed,
               "unsent_at_end": unsent_lines}, open(out_path, "w"))


def frame_stats(c):
    st = c.stats()
    return st["player"], st["server"]


def summarize(run, frames):
    return {"reply_p50": percentile(run["reply_ms"], 0.5), "reply_p99": percentile(run["reply_ms"], 0.99),
            "shown_p50": percentile(run["shown_ms"], 0.5), "shown_p99": percentile(run["shown_ms"], 0.99),
            "frame_p50": frames["frame_ms_p50"], "frame_p99": frames["frame_ms_p99"],
            "interval_p99": frames["interval_ms_p99"], "n": len(run["shown_ms"]), "frames": frames["frames"]}


def print_run(name, s):
    print(f"  {name:<10} n={s['n']:<4} reply p50 {s['reply_p50']:6.2f} p99 {s['reply_p99']:6.2f} ms | "
          f"received->shown p50 {s['shown_p50']:6.2f} p99 {s['shown_p99']:6.2f} ms | "
          f"frame work p50 {s['frame_p50']:6.3f} p99 {s['frame_p99']:6.3f} ms | "
          f"present interval p99 {s['interval_p99']:6.2f} ms ({s['frames']} frames)", flush=True)


def mode_flood(args):
    ensure_pack(args)
    display = args.display or "none"
    seconds = args.seconds if args.seconds else (2.5 if args.check else 10.0)
    p = Player(args, args.work, [], display)
    results = {}
    try:
        ctl = Client(p.sock, timeout=20)
        glosses = ctl.list_glosses()
        gloss = "MOI" if "MOI" in glosses else sorted(glosses)[0]
        record = {}
        phases = ["unloaded", "flood"] if args.check else ["unloaded", "flood", "unloaded2"]
        flood_out = os.path.join(args.work, "flood_client.json")
        for phase in phases:
            frame_stats(ctl)
            ctl.stats(reset=True)
            server_before = frame_stats(ctl)[1]
            flood = None
            if phase == "flood":
                if os.path.exists(flood_out):
                    os.unlink(flood_out)
                flood = subprocess.Popen([sys.executable, os.path.abspath(__file__), "flood-client", p.sock,
                                          str(args.rate), str(seconds), flood_out])
                time.sleep(0.2)  # the flood is on before the good client starts
            run = good_client_run(p.sock, gloss, seconds, phase, record)
            frames, server_after = frame_stats(ctl)
            if flood is not None:
                flood.wait(timeout=seconds + 30)
                f = json.load(open(flood_out))
                results["flood_client"] = f
                results["flood_server"] = {k: server_after[k] - server_before[k]
                                           for k in ("requests", "request_errors", "dropped")}
            results[phase] = summarize(run, frames)
            check_events_in_order(record, run["said"], phase)
            check(len(run["shown_ms"]) == len(run["said"]) and run["said"],
                  f"{phase}: every say got its reply and its sign-start ({len(run['said'])} says)")
            check(p.running(), f"player running after the {phase} run")
        ctl.close()
    finally:
        rc = p.stop()
    check(rc == 0, f"player exits 0 on SIGTERM (got {rc}); see {p.log_path}")
    f = results.get("flood_client", {})
    print(f"flood: {display} display, {args.fps} Hz, {seconds:.1f} s per run; command: {' '.join(p.cmd)}")
    if f:
        print(f"  flood client: {f['sent']} malformed lines in {f['seconds']:.2f} s "
              f"({f['sent'] / max(f['seconds'], 1e-9):.0f}/s), {f['errors']} error replies, "
              f"dropped {f['dropped']}; server: {results['flood_server']}", flush=True)
        check(f["dropped"] or f["errors"] == f["sent"],
              f"every flood line got an error reply, or the flood client was dropped: {f}")
        check(f["other"] == 0, f"no success reply to a malformed line: {f}")
        if args.check:
            check(f["sent"] >= args.rate * seconds * 0.2,
                  f"the flood reached the server ({f['sent']} lines of {args.rate * seconds:.0f})")
    for phase in ("unloaded", "flood", "unloaded2"):
        if phase in results:
            print_run(phase, results[phase])
    if "flood" in results:
        base = results["unloaded"]
        if "unloaded2" in results:  # the unloaded figure: the worse of the runs before and after
            base = {k: max(results["unloaded"][k], results["unloaded2"][k]) for k in base}
        fl = results["flood"]
        ratios = {k: fl[k] / base[k] if base[k] else float("nan")
                  for k in ("reply_p50", "reply_p99", "shown_p50", "shown_p99", "frame_p50", "frame_p99")}
        print("  flood/unloaded: " + ", ".join(f"{k} {v:.3f}" for k, v in ratios.items()), flush=True)
        if not args.check:
            worst = max(ratios["shown_p50"], ratios["shown_p99"], ratios["reply_p50"], ratios["frame_p99"])
            print(f"  criterion (<= 1.10 for latency medians/p99 and frame p99): "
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
        path, rate, seconds, out = sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
        flood_client_main(path, rate, seconds, out)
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
