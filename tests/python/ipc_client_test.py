"""Real client processes against the real ipc::Server (signcom-ipc-echo-server, stand-in planner):
the Python client package, its CLI, raw sockets with hostile input, socat, systemd socket activation
and sd_notify.

    python tests/python/ipc_client_test.py PATH/TO/signcom-ipc-echo-server
(with PYTHONPATH=player/clients/python; ctest sets it).
"""

import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "player", "clients", "python"))

from signcom_client import Client, ConnectionClosed, SignComError  # noqa: E402

SERVER = None  # set from argv


def start_server(path, *flags, env=None, stdin=None, wrapper=None):
    cmd = [SERVER, "--socket", path, *flags]
    if wrapper:
        cmd = ["sh", "-c", wrapper, "sh", *cmd]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stdin=stdin, env=env, text=True)
    line = proc.stdout.readline()
    if not line.startswith("listening"):
        proc.kill()
        raise RuntimeError("server did not start: %r" % line)
    return proc


def stop_server(proc):
    proc.terminate()
    try:
        rc = proc.wait(5)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    finally:
        proc.stdout.close()
    assert rc == 0, "server exited with %d" % rc


class RawConnection:
    def __init__(self, path):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.connect(path)
        self.sock.settimeout(5)
        self.buf = b""

    def send(self, data):
        self.sock.sendall(data)

    def message(self):
        while b"\n" not in self.buf:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionClosed("closed")
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return json.loads(line)

    def reply(self):
        while True:
            msg = self.message()
            if "event" not in msg:
                return msg

    def close(self):
        self.sock.close()


class ServerTest(unittest.TestCase):
    flags = ()

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="signcom-ipc-py-")
        cls.path = os.path.join(cls.dir, "player.sock")
        cls.proc = start_server(cls.path, *cls.flags)

    @classmethod
    def tearDownClass(cls):
        stop_server(cls.proc)
        self_path = cls.path
        assert not os.path.exists(self_path), "socket file left behind"
        shutil.rmtree(cls.dir)

    def assert_alive(self):
        with Client(self.path, timeout=5) as c:
            self.assertIsInstance(c.ping(), int)
        self.assertIsNone(self.proc.poll())


class ClientApi(ServerTest):
    def test_say_round_trip_with_events_in_order(self):
        with Client(self.path, timeout=5) as c:
            plan = c.say(["MOI", {"gloss": "DEMANDER", "speed": 2.0}, "AMI"])
            self.assertEqual([s["gloss"] for s in plan["signs"]], ["MOI", "DEMANDER", "AMI"])
            events = c.wait_done(plan["utterance"], timeout=5)
        kinds = [(e["event"], e.get("gloss")) for e in events]
        self.assertEqual(kinds, [("accepted", None),
                                 ("sign-start", "MOI"), ("sign-end", "MOI"),
                                 ("sign-start", "DEMANDER"), ("sign-end", "DEMANDER"),
                                 ("sign-start", "AMI"), ("sign-end", "AMI"),
                                 ("utterance-done", None)])
        self.assertEqual(events[-1]["reason"], "finished")
        shown = [e["shown_ns"] for e in events[1:]]
        self.assertEqual(shown, sorted(shown))
        self.assertLessEqual(events[0]["received_ns"], events[0]["planned_ns"])
        self.assertLessEqual(events[0]["planned_ns"], shown[0])

    def test_unknown_gloss_is_named_or_fingerspelled(self):
        with Client(self.path, timeout=5) as c:
            with self.assertRaises(SignComError) as err:
                c.say(["MOI", "PARIS"])
            self.assertEqual(err.exception.code, "not_found")
            self.assertEqual(err.exception.where, "glosses[1]")
            self.assertIn("PARIS", err.exception.message)
            plan = c.say(["MOI", "PARIS"], fingerspell=True)
            self.assertEqual(plan["fingerspelled"], ["PARIS"])

    def test_properties_glosses_subscriptions(self):
        with Client(self.path, timeout=5) as c:
            self.assertEqual(c.set("gaze", False), False)
            self.assertEqual(c.get("gaze"), False)
            with self.assertRaises(SignComError) as err:
                c.set("speed", "fast")
            self.assertEqual(err.exception.where, "value")
            self.assertEqual(c.list_glosses()["AMI"], 4)
            self.assertEqual(c.unsubscribe(["sign-start", "sign-end"]),
                             ["accepted", "utterance-done", "underrun", "error", "overflow"])
            plan = c.say(["MOI"])
            kinds = [e["event"] for e in c.wait_done(plan["utterance"], timeout=5)]
            self.assertEqual(kinds, ["accepted", "utterance-done"])
            c.set("gaze", True)

    def test_cancel_and_replace(self):
        with Client(self.path, timeout=5) as c:
            first = c.say([{"gloss": "MOI", "repeat": 16}])["utterance"]
            second = c.replace(first, ["AMI"])["utterance"]
            self.assertEqual(c.cancel(second), [second])
            with self.assertRaises(SignComError) as err:
                c.cancel(999999)
            self.assertEqual(err.exception.code, "not_found")
            reasons = {}
            for e in c.events(timeout=2):
                if e["event"] == "utterance-done":
                    reasons[e["utterance"]] = e["reason"]
                    if len(reasons) == 2:
                        break
            self.assertEqual(reasons, {first: "replaced", second: "cancelled"})


class HostileInput(ServerTest):
    def test_each_bad_line_gets_its_error_and_others_are_unaffected(self):
        bad = RawConnection(self.path)
        cases = [
            (b'{"command":"ping"\n', "syntax"),
            (b'{"command":"say","request_id":4,"glosses":[7]}\n', "bad_value"),
            (b'{"command":"explode","request_id":5}\n', "unsupported"),
            (bytes(range(10)) + bytes(range(11, 256)) + b"\n", "syntax"),
            (b'{"command":"ping"}\x00\x00\n', "syntax"),
            (b'{"command":"say","glosses":["\xc3\x28"]}\n', "syntax"),
            (b"[" * 5000 + b"\n", "syntax"),
        ]
        with Client(self.path, timeout=5) as good:
            for line, code in cases:
                bad.send(line)
                r = bad.reply()
                self.assertEqual(r["code"], code, r)
                self.assertNotEqual(r["error"], "success")
                good.ping()
            r = None
        bad.send(b'{"command":"say","request_id":4,"glosses":[7]}\n')
        r = bad.reply()
        self.assertEqual((r["request_id"], r["where"]), (4, "glosses[0]"))
        bad.send(b'{"command":"ping","request_id":9}\n')
        self.assertEqual(bad.reply()["error"], "success")
        bad.close()
        self.assert_alive()

    def test_oversized_line_is_discarded_and_the_connection_stays(self):
        c = RawConnection(self.path)
        c.send(b'{"command":"say","glosses":["' + b"A" * (200 * 1024) + b'"]}\n')
        r = c.reply()
        self.assertEqual(r["code"], "out_of_bounds")
        c.send(b'{"command":"ping","request_id":3}\n')
        r = c.reply()
        self.assertEqual((r["request_id"], r["error"]), (3, "success"))
        c.close()

    def test_half_lines_are_joined(self):
        c = RawConnection(self.path)
        for piece in (b'{"comm', b'and":"pi', b'ng","requ', b'est_id":12}', b"\n"):
            c.send(piece)
            time.sleep(0.03)
        self.assertEqual(c.reply()["request_id"], 12)
        c.close()

    def test_client_that_never_reads_is_dropped(self):
        deaf = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        deaf.connect(self.path)
        chunk = b'{"command":"ping","request_id":1}\n' * 100
        sent = [0]
        dropped = threading.Event()

        def flood():
            try:
                while sent[0] < 200000:  # 20 million requests at most: far past any queue
                    deaf.sendall(chunk)
                    sent[0] += 1
            except OSError:
                dropped.set()

        t = threading.Thread(target=flood, daemon=True)
        t.start()
        # Meanwhile another client is served.
        with Client(self.path, timeout=5) as good:
            for _ in range(20):
                good.ping()
        # The server stops reading a client once its queue overflowed: the flood stalls. Then read
        # (within the server's one-second grace): the replies that fitted, the overflow event, the end.
        last, since = -1, time.monotonic()
        while time.monotonic() - since < 0.2:
            if sent[0] != last:
                last, since = sent[0], time.monotonic()
            time.sleep(0.01)
            self.assertLess(sent[0], 200000, "the deaf client was never cut off")
        data = b""
        deaf.settimeout(5)
        while True:
            # The server closes a dropped client with its unread requests still queued: Linux then
            # ends the stream with ECONNRESET instead of EOF, after every byte the server sent.
            try:
                part = deaf.recv(1 << 20)
            except ConnectionResetError:
                break
            if not part:
                break
            data += part
        t.join(10)
        self.assertTrue(dropped.is_set(), "the deaf client's connection stayed open")
        last = json.loads(data.rstrip(b"\n").rsplit(b"\n", 1)[-1])
        self.assertEqual(last["event"], "overflow")
        deaf.close()
        self.assert_alive()


class CommandLine(ServerTest):
    def run_cli(self, *args):
        env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "player", "clients", "python"))
        return subprocess.run([sys.executable, "-m", "signcom_client.cli", "--socket", self.path, *args],
                              capture_output=True, text=True, env=env, timeout=30)

    def test_signcom_say(self):
        r = self.run_cli("MOI", "DEMANDER", "AMI")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = r.stdout.splitlines()
        self.assertTrue(lines[0].startswith("utterance "), r.stdout)
        self.assertIn("MOI DEMANDER AMI", lines[0])
        self.assertEqual(lines[-1].split()[0], "utterance-done")
        self.assertEqual(sum(1 for x in lines if x.startswith("sign-start")), 3)

    def test_signcom_say_refused_and_json(self):
        r = self.run_cli("PARIS")
        self.assertEqual(r.returncode, 1)
        self.assertIn("unknown gloss 'PARIS'", r.stderr)
        r = self.run_cli("--json", "--fingerspell", "--no-wait", "AMI", "PARIS")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(json.loads(r.stdout)["fingerspelled"], ["PARIS"])

    def test_no_player(self):
        r = subprocess.run([sys.executable, "-m", "signcom_client.cli", "--socket", self.path + ".none", "MOI"],
                           capture_output=True, text=True,
                           env=dict(os.environ, PYTHONPATH=os.path.join(REPO, "player", "clients", "python")))
        self.assertEqual(r.returncode, 2)


@unittest.skipUnless(shutil.which("socat"), "socat is not installed (scripts/install-deps.sh installs it)")
class Socat(ServerTest):
    def test_ping_and_say_through_socat(self):
        lines = (b'{"command":"ping","request_id":1}\n'
                 b'{"command":"say","request_id":2,"glosses":["MOI"]}\n')
        r = subprocess.run(["socat", "-t", "1", "-", "UNIX-CONNECT:" + self.path], input=lines,
                           capture_output=True, timeout=10)
        self.assertEqual(r.returncode, 0, r.stderr)
        msgs = [json.loads(x) for x in r.stdout.splitlines()]
        self.assertEqual(msgs[0]["request_id"], 1)
        self.assertEqual(msgs[1]["request_id"], 2)
        self.assertEqual(msgs[1]["error"], "success")
        self.assertEqual(msgs[2]["event"], "accepted")
        self.assertEqual(msgs[3]["event"], "sign-start")

    def test_garbage_through_socat(self):
        r = subprocess.run(["socat", "-t", "1", "-", "UNIX-CONNECT:" + self.path],
                           input=os.urandom(3000).replace(b"\n", b"") + b"\n{\"command\":\"ping\",\"request_id\":2}\n",
                           capture_output=True, timeout=10)
        msgs = [json.loads(x) for x in r.stdout.splitlines()]
        self.assertEqual(msgs[0]["code"], "syntax")
        self.assertEqual(msgs[1]["request_id"], 2)
        self.assert_alive()


class Systemd(unittest.TestCase):
    def test_socket_activation_and_notify(self):
        d = tempfile.mkdtemp(prefix="signcom-ipc-sd-")
        path = os.path.join(d, "activated.sock")
        listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        listener.bind(path)
        listener.listen(4)
        notify = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        notify_path = os.path.join(d, "notify")
        notify.bind(notify_path)
        notify.settimeout(5)
        env = dict(os.environ, NOTIFY_SOCKET=notify_path, WATCHDOG_USEC="200000")
        # The shell moves the socket from stdin to fd 3 and names itself in LISTEN_PID, then execs
        # the server (same pid), as systemd does.
        wrapper = 'exec 3<&0 0</dev/null; LISTEN_PID=$$; LISTEN_FDS=1; export LISTEN_PID LISTEN_FDS; exec "$@"'
        proc = start_server(os.path.join(d, "unused.sock"), env=env, stdin=listener.fileno(), wrapper=wrapper)
        try:
            self.assertFalse(os.path.exists(os.path.join(d, "unused.sock")))
            self.assertEqual(notify.recv(256), b"READY=1")
            self.assertEqual(notify.recv(256), b"WATCHDOG=1")
            self.assertEqual(notify.recv(256), b"WATCHDOG=1")
            with Client(path, timeout=5) as c:
                self.assertIsInstance(c.ping(), int)
        finally:
            stop_server(proc)
            listener.close()
            notify.close()
            shutil.rmtree(d)


class Packaging(unittest.TestCase):
    def test_pip_builds_a_wheel_with_the_cli(self):
        try:
            import setuptools  # noqa: F401
        except ImportError:
            self.skipTest("setuptools is not in this environment")
        d = tempfile.mkdtemp(prefix="signcom-ipc-wheel-")
        try:
            src = os.path.join(d, "src")
            shutil.copytree(os.path.join(REPO, "player", "clients", "python"), src,
                            ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
            r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                                "--no-index", "-q", "-w", os.path.join(d, "dist"), src],
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            wheels = os.listdir(os.path.join(d, "dist"))
            self.assertEqual(len(wheels), 1)
            import zipfile
            with zipfile.ZipFile(os.path.join(d, "dist", wheels[0])) as z:
                names = z.namelist()
                self.assertIn("signcom_client/client.py", names)
                ep = [n for n in names if n.endswith("entry_points.txt")]
                self.assertIn("signcom-say = signcom_client.cli:main", z.read(ep[0]).decode())
        finally:
            shutil.rmtree(d)


if __name__ == "__main__":
    SERVER = os.path.abspath(sys.argv.pop(1))
    unittest.main(verbosity=2)
