"""Blocking client over a Unix stream socket speaking newline-delimited JSON."""

import collections
import json
import os
import socket
import time

EVENT_KINDS = ("accepted", "sign-start", "sign-end", "utterance-done", "underrun", "error", "overflow")


class SignComError(Exception):
    """An error reply: `message` is the server's text, `code` its error code ("not_found", ...),
    `where` the field or place it names ("glosses[1]")."""

    def __init__(self, message, code=None, where=None, request_id=None):
        super().__init__(message)
        self.message = message
        self.code = code
        self.where = where
        self.request_id = request_id


class ConnectionClosed(SignComError):
    """The server closed the connection (it may have sent a last error or overflow event)."""


def default_socket_path():
    """$SIGNCOM_SOCKET, else $XDG_RUNTIME_DIR/signcom.sock, else /run/signcom/signcom.sock."""
    if os.environ.get("SIGNCOM_SOCKET"):
        return os.environ["SIGNCOM_SOCKET"]
    xdg = os.environ.get("XDG_RUNTIME_DIR", "")
    if xdg.startswith("/"):
        return os.path.join(xdg, "signcom.sock")
    return "/run/signcom/signcom.sock"


class Client:
    """One connection. `timeout` (seconds) bounds each wait for a reply; None waits forever."""

    def __init__(self, path=None, timeout=10.0):
        self.path = path or default_socket_path()
        self.timeout = timeout
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            self._sock.connect(self.path)
        except OSError:
            self._sock.close()
            raise
        self._buf = b""
        self._events = collections.deque()
        self._next_id = 1
        self._closed = False

    # Connection management.
    def close(self):
        if not self._closed:
            self._closed = True
            self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def fileno(self):
        return self._sock.fileno()

    # Wire level.
    def send_line(self, line):
        """Sends raw bytes or text (a newline is added when missing); for tests and experiments."""
        if isinstance(line, str):
            line = line.encode("utf-8")
        if not line.endswith(b"\n"):
            line += b"\n"
        self._sock.sendall(line)

    def _read_message(self, deadline):
        """The next message (a dict), waiting until `deadline` (monotonic seconds or None)."""
        while b"\n" not in self._buf:
            if deadline is None:
                self._sock.settimeout(None)
            else:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise TimeoutError("no message from the player within the timeout")
                self._sock.settimeout(remaining)
            try:
                chunk = self._sock.recv(65536)
            except socket.timeout:
                raise TimeoutError("no message from the player within the timeout") from None
            if not chunk:
                raise ConnectionClosed("the player closed the connection")
            self._buf += chunk
        line, self._buf = self._buf.split(b"\n", 1)
        return json.loads(line.decode("utf-8"))

    def request(self, command, **args):
        """Sends {"command": command, "request_id": N, **args} and returns the reply's data, or raises
        SignComError with the reply's message. Events read meanwhile are kept for events()."""
        request_id = self._next_id
        self._next_id += 1
        message = {"command": command, "request_id": request_id}
        message.update(args)
        self.send_line(json.dumps(message, ensure_ascii=False))
        deadline = None if self.timeout is None else time.monotonic() + self.timeout
        while True:
            msg = self._read_message(deadline)
            if "event" in msg:
                self._events.append(msg)
                if msg["event"] == "overflow":
                    raise ConnectionClosed(msg.get("message", "overflow"), code="overflow")
                continue
            if msg.get("request_id") != request_id:
                continue  # a reply to a raw line sent with send_line()
            if msg.get("error") != "success":
                raise SignComError(msg.get("error"), msg.get("code"), msg.get("where"), request_id)
            return msg.get("data")

    # Commands.
    def say(self, glosses, priority=None, fingerspell=False):
        """Says glosses (strings or dicts {"gloss", "reverse", "speed", "repeat", "location"}); returns
        the plan: {"utterance", "signs", "fingerspelled", "expected_duration_ns", ...}."""
        args = {"glosses": list(glosses)}
        if priority is not None:
            args["priority"] = priority
        if fingerspell:
            args["fingerspell"] = True
        return self.request("say", **args)

    def replace(self, utterance, glosses, priority=None, fingerspell=False):
        args = {"utterance": utterance, "glosses": list(glosses)}
        if priority is not None:
            args["priority"] = priority
        if fingerspell:
            args["fingerspell"] = True
        return self.request("replace", **args)

    def cancel(self, utterance=None):
        """Cancels one utterance, or all when `utterance` is None; returns the ids cancelled."""
        args = {} if utterance is None else {"utterance": utterance}
        return self.request("cancel", **args)["cancelled"]

    def list_glosses(self):
        """{gloss: instance count} for every gloss of the corpus."""
        return {g["gloss"]: g["count"] for g in self.request("list-glosses")["glosses"]}

    def get(self, prop):
        return self.request("get", property=prop)["value"]

    def set(self, prop, value):
        return self.request("set", property=prop, value=value)["value"]

    def subscribe(self, events=None):
        args = {} if events is None else {"events": list(events)}
        return self.request("subscribe", **args)["events"]

    def unsubscribe(self, events=None):
        args = {} if events is None else {"events": list(events)}
        return self.request("unsubscribe", **args)["events"]

    def ping(self):
        """The player's CLOCK_MONOTONIC time in nanoseconds."""
        return self.request("ping")["now_ns"]

    def stats(self, reset=False):
        """{"server": counters, "player": frame times since the last reset}; reset=True starts a new
        frame-time window after this reply (docs/protocol.md, "stats")."""
        return self.request("stats", reset=True) if reset else self.request("stats")

    # Events.
    def next_event(self, timeout=None):
        """The next event (kept ones first); raises TimeoutError after `timeout` seconds."""
        if self._events:
            return self._events.popleft()
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            msg = self._read_message(deadline)
            if "event" in msg:
                return msg

    def events(self, timeout=None):
        """Iterates over events; stops when `timeout` seconds pass without one, or the server closes."""
        while True:
            try:
                yield self.next_event(timeout)
            except (TimeoutError, ConnectionClosed):
                return

    def wait_done(self, utterance, timeout=None):
        """Events up to and including the utterance-done of `utterance`, as a list."""
        seen = []
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            remaining = None if deadline is None else max(0.0, deadline - time.monotonic())
            event = self.next_event(remaining)
            seen.append(event)
            if event.get("event") == "utterance-done" and event.get("utterance") == utterance:
                return seen
