"""signcom-say: say glosses through the player's socket and print the plan and events.

    signcom-say MOI DEMANDER AMI
    signcom-say --interrupt --fingerspell BONJOUR PARIS
    signcom-say --no-wait MOI          # print the plan only
Exit status: 0 done, 1 the player refused (error reply), 2 no connection or timeout.
"""

import argparse
import json
import sys

from .client import Client, ConnectionClosed, SignComError, default_socket_path


def main(argv=None):
    parser = argparse.ArgumentParser(prog="signcom-say", description="Say glosses with the SignCom Player.")
    parser.add_argument("glosses", nargs="+", metavar="GLOSS")
    parser.add_argument("--socket", default=None, help="socket path (default: %s)" % default_socket_path())
    parser.add_argument("--interrupt", action="store_true", help="interrupt what plays instead of queueing")
    parser.add_argument("--fingerspell", action="store_true", help="fingerspell glosses the corpus lacks")
    parser.add_argument("--no-wait", action="store_true", help="do not wait for the utterance to finish")
    parser.add_argument("--json", action="store_true", help="print messages as JSON lines")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds to wait (default 60)")
    args = parser.parse_args(argv)

    def show(kind, msg):
        if args.json:
            print(json.dumps(msg, ensure_ascii=False))
        elif kind == "plan":
            signs = " ".join(s["gloss"] for s in msg["signs"])
            print("utterance %d: %s (%.2f s)" % (msg["utterance"], signs, msg["expected_duration_ns"] / 1e9))
            for word in msg.get("fingerspelled", []):
                print("  fingerspelled: %s" % word)
        else:
            detail = msg.get("gloss") or msg.get("reason") or msg.get("message") or ""
            print("%-15s %s" % (msg["event"], detail))
        sys.stdout.flush()

    try:
        with Client(args.socket, timeout=args.timeout) as client:
            plan = client.say(args.glosses, priority="interrupt" if args.interrupt else None,
                              fingerspell=args.fingerspell)
            show("plan", plan)
            if args.no_wait:
                return 0
            for event in client.wait_done(plan["utterance"], timeout=args.timeout):
                show("event", event)
            return 0
    except SignComError as e:
        if isinstance(e, ConnectionClosed):
            print("signcom-say: %s" % e, file=sys.stderr)
            return 2
        print("signcom-say: %s" % e, file=sys.stderr)
        return 1
    except (OSError, TimeoutError) as e:
        print("signcom-say: %s" % e, file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
