"""I/O faults while packing, with the REAL signcom-dbtool pack (docs/reliability.md).

Usage: pack_faults.py DBTOOL PLAYER FAULT_IO_SO CORPUS_TOML WORKDIR

The fault injector (tests/fakes/fault_io.cpp, LD_PRELOAD) fails one call of the packer's on the
temporary file (pwrite at several points, ftruncate, fsync, close) or the rename, with ENOSPC or
EIO. Each time: dbtool exits 1 with one error line naming the file and the errno's text, an
existing pack at the output path is byte-identical afterwards (or, when there was none, none
appears), and no temporary file is left in the folder. A failed fsync of the folder after the
rename leaves the NEW pack in place, complete (it verifies), and says so.
"""

import os
import subprocess
import sys

DBTOOL, PLAYER, FAULT_SO, CORPUS, WORKDIR = sys.argv[1:6]
FAILURES = []
TEXT = {"ENOSPC": "No space left on device", "EIO": "Input/output error"}


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)


def dbtool(args, fault=None):
    env = dict(os.environ)
    if fault:
        env.update({"LD_PRELOAD": FAULT_SO, "SIGNCOM_FAULT_LOG": "1",
                    "ASAN_OPTIONS": env.get("ASAN_OPTIONS", "") + ":verify_asan_link_order=0"})
        env.update({"SIGNCOM_FAULT_" + k.upper(): str(v) for k, v in fault.items()})
    p = subprocess.run([DBTOOL] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, timeout=120)
    return p.returncode, p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace")


def leftovers(folder):
    return [f for f in os.listdir(folder) if ".tmp-" in f]


def main():
    os.makedirs(WORKDIR, exist_ok=True)
    for f in os.listdir(WORKDIR):
        os.unlink(os.path.join(WORKDIR, f))
    out = os.path.join(WORKDIR, "out.scpk")
    # The existing pack differs from the one a run would write (other fragment length).
    rc, _, err = dbtool(["pack", CORPUS, "-o", out, "--fragment-frames", "16"])
    check(rc == 0, f"the first pack: {err}")
    existing = open(out, "rb").read()
    fresh = os.path.join(WORKDIR, "fresh.scpk")
    rc, _, err = dbtool(["pack", CORPUS, "-o", fresh])
    check(rc == 0 and open(fresh, "rb").read() != existing, "a pack of the default fragment length differs")
    os.unlink(fresh)

    cases = [
        ("pwrite", "ENOSPC", 1), ("pwrite", "ENOSPC", 4), ("pwrite", "ENOSPC", 40), ("pwrite", "EIO", 2),
        ("pwrite", "EIO", 60), ("ftruncate", "ENOSPC", 1), ("fsync", "EIO", 1), ("close", "EIO", 1),
        ("rename", "EIO", 1), ("rename", "ENOSPC", 1),
    ]
    for call, errno_name, nth in cases:
        label = f"{call}-{errno_name}-#{nth}"
        fault = {"call": call, "errno": errno_name, "nth": nth, "path": "out.scpk"}
        for have_existing in (True, False):
            if have_existing:
                open(out, "wb").write(existing)
            elif os.path.exists(out):
                os.unlink(out)
            rc, _, err = dbtool(["pack", CORPUS, "-o", out], fault)
            tag = label + (" over an existing pack" if have_existing else " with no pack there")
            check(f"fault_io: {call} #{nth}" in err, f"{tag}: the fault was injected: {err[-300:]}")
            check(rc == 1, f"{tag}: exit {rc}, expected 1")
            lines = [l for l in err.splitlines() if l.startswith("signcom-dbtool:") and "warning" not in l]
            check(len(lines) == 1, f"{tag}: one error line: {lines}")
            if lines:
                check(TEXT[errno_name] in lines[0], f"{tag}: names the errno: {lines[0]}")
                check("out.scpk" in lines[0], f"{tag}: names the file: {lines[0]}")
            if have_existing:
                check(open(out, "rb").read() == existing, f"{tag}: the existing pack is byte-identical")
            else:
                check(not os.path.exists(out), f"{tag}: no pack appeared")
            check(not leftovers(WORKDIR), f"{tag}: temporary files left: {leftovers(WORKDIR)}")
            if lines:
                print(f"ok {tag}: {lines[0]}", flush=True)

    # The folder's fsync after the rename (the second fsync under WORKDIR): the new pack is in place.
    open(out, "wb").write(existing)
    folder = os.path.basename(WORKDIR.rstrip("/"))
    rc, _, err = dbtool(["pack", CORPUS, "-o", out], {"call": "fsync", "errno": "EIO", "nth": 2, "path": folder})
    check(rc == 1 and "renamed into place but the folder could not be synced: Input/output error" in err,
          f"folder fsync: exit {rc}: {err[-300:]}")
    check(open(out, "rb").read() != existing, "folder fsync: the new pack replaced the old one")
    vrc, _, verr = dbtool(["verify", out])
    check(vrc == 0, f"folder fsync: the new pack verifies: {verr[-300:]}")
    check(not leftovers(WORKDIR), "folder fsync: no temporary file left")
    print("ok folder-fsync-EIO: the new pack is in place and verifies; reported", flush=True)

    if FAILURES:
        print(f"{len(FAILURES)} checks failed", flush=True)
        return 1
    print(f"all I/O-fault checks passed ({2 * len(cases) + 1} faulted runs)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
