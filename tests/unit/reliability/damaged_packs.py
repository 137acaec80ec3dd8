"""Damaged packs during playback, with the REAL binaries (docs/reliability.md).

Usage: damaged_packs.py DBTOOL PLAYER FAULT_IO_SO CORPUS_TOML WORKDIR

Packs the tiny test corpus with signcom-dbtool, then damages copies of it and runs
`signcom-player --display none --say ...` and `signcom-dbtool verify` on each:

- structured damage: truncation (inside the header, the directory, the metadata, the fragments,
  the last byte), bit flips in the header (magic, version field, flags, file size, checksum), the
  directory, the strings, skeleton, index and sequences sections, a wrong version (with a valid
  header checksum), fragment records pointing past the end, over the header, misaligned or
  overlapping (with every checksum made valid again, so that the reader's record checks are what
  finds them), fragment payloads with a bad checksum, and a fragment whose bytes are garbage but
  whose checksum was recomputed (so that the codec refuses it);
- random damage: RANDOM_CASES packs with 1 to 8 random bit flips anywhere, or a random truncation
  (fixed seed);
- read errors: EIO from pread on the pack during playback (fault_io.cpp as LD_PRELOAD).

Expected: where the metadata is damaged, the player exits 1 with one line naming the pack
header or section; where a fragment record's offset or size is wrong, it warns once per record at
open (naming the record's byte), plays every frame and exits 0; where only fragment payloads are
damaged or unreadable, it reports each damaged fragment on stderr (sequence, part, block, byte),
holds the last pose of that part, runs every frame and exits 0. Never a signal, a sanitizer report or another status. verify
exits 1 and names the same place for every damaged pack (random ones included: every byte of a
pack is covered by a checksum or must be zero).
"""

import json
import os
import random
import re
import struct
import subprocess
import sys

import xxhash

DBTOOL, PLAYER, FAULT_SO, CORPUS, WORKDIR = sys.argv[1:6]
SAY = "BONJOUR MERCI POINT"
RANDOM_CASES = int(os.environ.get("SIGNCOM_RANDOM_DAMAGE_CASES", "40"))
HEADER_SIZE = 48 + 6 * 32
SECTIONS = ["strings", "skeleton", "index", "sequences", "face", "fragments"]
FAILURES = []
SANITIZER = re.compile(r"ERROR: (Address|Leak|Undefined)Sanitizer|runtime error:")


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)


def run(cmd, env=None, timeout=120):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, timeout=timeout)
    return p.returncode, p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace")


def sections(b):
    out = {}
    for i, name in enumerate(SECTIONS):
        _, _, off, size, _ = struct.unpack_from("<IIQQQ", b, 48 + i * 32)
        out[name] = (off, size)
    return out


def fix_checksums(b):
    """Recomputes every metadata section checksum, then the header checksum (pack_format.h)."""
    for i, name in enumerate(SECTIONS):
        off, size = sections(b)[name]
        if name != "fragments":
            struct.pack_into("<Q", b, 48 + i * 32 + 24, xxhash.xxh3_64_intdigest(bytes(b[off:off + size])))
    h = bytearray(b[:HEADER_SIZE])
    h[32:40] = b"\0" * 8
    struct.pack_into("<Q", b, 32, xxhash.xxh3_64_intdigest(bytes(h)))
    return b


def fragment_records(b):
    """(absolute byte of each fragment record, offset, size) from the sequences section."""
    off, _ = sections(b)["sequences"]
    seqs, _, frags, labels = struct.unpack_from("<IIII", b, off)
    at = off + 16 + seqs * 64 + labels * 8
    recs = []
    for k in range(frags):
        o, s = struct.unpack_from("<QI", b, at + k * 32)
        recs.append((at + k * 32, o, s))
    return recs


def block_records(b):
    """Version 2: (absolute byte of each block record, extent offset, extent size)."""
    off, _ = sections(b)["sequences"]
    seqs, _, frags, labels = struct.unpack_from("<IIII", b, off)
    at = off + 16 + seqs * 64 + labels * 8 + frags * 32
    blocks = sum(struct.unpack_from("<I", b, off + 16 + i * 64 + 28)[0] for i in range(seqs))
    return [(at + k * 16,) + struct.unpack_from("<QI", b, at + k * 16) for k in range(blocks)]


def flip(b, at, bit=0):
    c = bytearray(b)
    c[at] ^= 1 << bit
    return c


def play(path, env=None):
    stats = path + ".stats.json"
    if os.path.exists(stats):
        os.unlink(stats)
    rc, out, err = run([PLAYER, "--pack", path, "--say", SAY, "--display", "none", "--stats-json", stats], env=env)
    st = json.load(open(stats)) if rc == 0 and os.path.exists(stats) else None
    return rc, out, err, st


def ran_to_end(st):
    """Frames of a run that went to its end (frame_loop.h). The plan, so the duration, may differ
    from the undamaged pack's: the planner measures the fragments it can read."""
    return int(st["duration_s"] * st["fps"] + 1e-9) + 1


def verify(path):
    return run([DBTOOL, "verify", path])


def no_crash(label, rc, err):
    check(rc >= 0, f"{label}: killed by signal {-rc}")
    check(not SANITIZER.search(err), f"{label}: sanitizer report:\n{err[-3000:]}")


def expect_refused(label, data, where, frames):
    """The player exits 1 with one error line containing `where`; verify names it too."""
    path = os.path.join(WORKDIR, label + ".scpk")
    open(path, "wb").write(data)
    rc, _, err, _ = play(path)
    no_crash(label, rc, err)
    lines = [l for l in err.splitlines() if l.startswith("signcom-player:") and "warning" not in l]
    check(rc == 1, f"{label}: player exit {rc}, expected 1 (stderr: {err.strip()[-400:]})")
    check(len(lines) == 1 and where in lines[0], f"{label}: player's error names '{where}': {lines}")
    vrc, vout, verr = verify(path)
    no_crash(label + " verify", vrc, verr)
    check(vrc == 1 and where in (vout + verr), f"{label}: verify exit {vrc} naming '{where}': {(vout + verr)[-400:]}")
    print(f"ok {label}: refused, '{lines[0] if lines else ''}'", flush=True)


def expect_played(label, data, fragments, frames, env=None, damaged_min=1, verify_too=True):
    """The player reports each damaged fragment and runs every frame; verify names each one."""
    path = os.path.join(WORKDIR, label + ".scpk")
    open(path, "wb").write(data)
    rc, _, err, st = play(path, env)
    no_crash(label, rc, err)
    check(rc == 0, f"{label}: player exit {rc}, expected 0 (stderr: {err.strip()[-400:]})")
    if st is None:
        return
    check(st["frames"] == ran_to_end(st), f"{label}: {st['frames']} frames played, expected {ran_to_end(st)}")
    check(st["damaged"] >= damaged_min, f"{label}: damaged {st['damaged']}, expected >= {damaged_min}")
    reported = re.findall(r"signcom-player: damaged fragment: (fragment seq \d+ '[^']*' part \w+ #\d+ @byte \d+)", err)
    check(len(reported) == st["damaged"], f"{label}: {len(reported)} damage lines, stats say {st['damaged']}")
    for w in reported:
        check(any(w.endswith(f"@byte {o}") for o in fragments), f"{label}: reported {w}, damaged {fragments}")
    if verify_too:
        vrc, vout, verr = verify(path)
        no_crash(label + " verify", vrc, verr)
        check(vrc == 1, f"{label}: verify exit {vrc}, expected 1")
        for o in fragments:
            check(f"@byte {o}:" in vout + verr, f"{label}: verify names the fragment @byte {o}")
    print(f"ok {label}: {st['frames']} frames, {st['damaged']} damaged fragments reported", flush=True)


def expect_record_damaged(label, data, records):
    """Fragment records (absolute byte of the record, text of the reason) damaged at open: the
    player warns once per record, naming it, plays every frame and exits 0; any damaged-fragment
    line during playback names one of those records; verify exits 1 naming each."""
    path = os.path.join(WORKDIR, label + ".scpk")
    open(path, "wb").write(data)
    rc, _, err, st = play(path)
    no_crash(label, rc, err)
    check(rc == 0, f"{label}: player exit {rc}, expected 0 (stderr: {err.strip()[-400:]})")
    warned = [l for l in err.splitlines() if l.startswith("signcom-player: warning: damaged fragment record:")]
    check(len(warned) == len(records), f"{label}: {len(warned)} record warnings, expected {len(records)}: {warned}")
    for at, why in records:
        check(any(f"pack section 'sequences' @byte {at}: fragment seq " in l and why in l for l in warned),
              f"{label}: a warning names the record @byte {at} ({why}): {warned}")
    names = [f"pack section 'sequences' @byte {at}:" for at, _ in records]
    for l in err.splitlines():
        if l.startswith("signcom-player: damaged fragment:"):
            check(any(nm in l for nm in names), f"{label}: damage line names a damaged record: {l}")
    if st is not None:
        check(st["frames"] == ran_to_end(st), f"{label}: {st['frames']} frames played, expected {ran_to_end(st)}")
    vrc, vout, verr = verify(path)
    no_crash(label + " verify", vrc, verr)
    check(vrc == 1, f"{label}: verify exit {vrc}, expected 1")
    for (at, why), nm in zip(records, names):
        check(any(nm in l and why in l for l in (vout + verr).splitlines()), f"{label}: verify names {nm} {why}")
    print(f"ok {label}: {st['frames'] if st else '?'} frames, {len(warned)} records warned, "
          f"{st['damaged'] if st else '?'} reported during playback; '{warned[0] if warned else ''}'", flush=True)


def main():
    os.makedirs(WORKDIR, exist_ok=True)
    good_path = os.path.join(WORKDIR, "good.scpk")
    rc, _, err = run([DBTOOL, "pack", CORPUS, "-o", good_path])
    check(rc == 0, f"pack: {err}")
    good = bytearray(open(good_path, "rb").read())
    rc, _, err, st = play(good_path)
    check(rc == 0 and st is not None and st["damaged"] == 0, f"the undamaged pack plays: {rc} {err}")
    frames = st["frames"]
    vrc, _, _ = verify(good_path)
    check(vrc == 0, "the undamaged pack verifies")
    sec = sections(good)
    recs = fragment_records(good)
    n = len(good)

    # Truncation: every one is refused at open (the header states the file size).
    for label, at in [("trunc-in-header", 40), ("trunc-in-directory", 200), ("trunc-in-metadata", sec["sequences"][0] + 8),
                      ("trunc-in-fragments", recs[len(recs) // 2][1] + 100), ("trunc-last-byte", n - 1)]:
        expect_refused(label, good[:at], "pack header", frames)

    # The header and directory.
    expect_refused("flip-magic", flip(good, 1), "pack header", frames)
    wrong = bytearray(good)
    struct.pack_into("<I", wrong, 4, 2)
    struct.pack_into("<I", wrong, 4, 3)
    expect_refused("wrong-version", fix_checksums(wrong), "pack format version 3, this reader supports versions 1, 2", frames)
    expect_refused("flip-version", flip(good, 4, 3), "pack header", frames)
    expect_refused("flip-flags", flip(good, 12, 0), "pack header", frames)
    expect_refused("flip-file-size", flip(good, 17, 2), "pack header", frames)
    expect_refused("flip-header-checksum", flip(good, 33, 5), "pack header", frames)
    expect_refused("flip-directory-offset", flip(good, 48 + 5 * 32 + 9, 1), "pack header", frames)
    fixed = fix_checksums(flip(good, 48 + 2 * 32 + 9, 0))  # the index section's offset, checksums valid
    expect_refused("directory-index-offset", fixed, "pack section 'index'", frames)

    # Each metadata section: a flipped bit fails its checksum.
    for name in ["strings", "skeleton", "index", "sequences"]:
        off, size = sec[name]
        expect_refused(f"flip-{name}", flip(good, off + size // 2, 4), f"pack section '{name}'", frames)

    # Version 2's block records that lie (checksums valid again): every fragment of that block is
    # damaged and named with the block record's byte; a part record outside its block's extent
    # damages that fragment only.
    blocks = block_records(good)
    b_at, b_off, b_size = blocks[len(blocks) // 2]
    past_block = bytearray(good)
    struct.pack_into("<Q", past_block, b_at, (n + 15) // 16 * 16 + 4096)
    parts = [r for r in recs if b_off <= r[1] < b_off + b_size]
    check(len(parts) >= 4, f"block {b_off}: {len(parts)} parts")
    expect_record_damaged("block-past-the-end", fix_checksums(past_block), [(b_at, "points past the end")] * len(parts))
    grown_block = bytearray(good)
    struct.pack_into("<I", grown_block, b_at + 8, b_size + 32)
    expect_record_damaged("block-grown", fix_checksums(grown_block),
                          [(b_at, "does not end where its last payload does")] * len(parts))
    part_out = bytearray(good)
    struct.pack_into("<I", part_out, parts[1][0] + 8, b_size + 100)
    expect_record_damaged("fragment-outside-its-block", fix_checksums(part_out),
                          [(parts[1][0], "lies outside its block's extent")])

    # Version 1's fragment records that lie, with every checksum valid again (only a writer that
    # recomputes the sequences checksum can make them): the reader marks that one fragment damaged,
    # the player warns once per record, plays on and exits 0; verify names the record.
    v2_good, v2_recs, v2_n = good, recs, n
    good_path = os.path.join(WORKDIR, "good-v1.scpk")
    rc, _, err = run([DBTOOL, "pack", CORPUS, "-o", good_path, "--format-version", "1"])
    check(rc == 0, f"pack --format-version 1: {err}")
    good = bytearray(open(good_path, "rb").read())
    check(struct.unpack_from("<I", good, 4)[0] == 1, "the version-1 pack says version 1")
    vrc, _, _ = verify(good_path)
    check(vrc == 0, "the undamaged version-1 pack verifies")
    recs = fragment_records(good)
    n = len(good)
    last_at, last_off, last_size = recs[-1]
    past = bytearray(good)
    struct.pack_into("<I", past, last_at + 8, last_size + 10 * 4096)
    expect_record_damaged("fragment-past-the-end", fix_checksums(past),
                          [(last_at, f"points past the end (offset {last_off} + size {last_size + 10 * 4096} > file size {n})")])
    moved = bytearray(good)
    mid_at, mid_off, _ = recs[len(recs) // 2]
    struct.pack_into("<Q", moved, mid_at, n + 4096)
    expect_record_damaged("fragment-offset-past-the-end", fix_checksums(moved), [(mid_at, "points past the end")])
    header = bytearray(good)
    first_at = recs[0][0]
    struct.pack_into("<Q", header, first_at, 0)
    expect_record_damaged("fragment-over-the-header", fix_checksums(header),
                          [(first_at, "points before the fragments section (offset 0")])
    odd = bytearray(good)
    struct.pack_into("<Q", odd, mid_at, mid_off + 8)
    expect_record_damaged("fragment-misaligned", fix_checksums(odd), [(mid_at, "is misaligned")])
    overlap = bytearray(good)
    struct.pack_into("<Q", overlap, recs[3][0], recs[2][1])
    expect_record_damaged("fragment-overlapping", fix_checksums(overlap), [(recs[3][0], "overlaps the previous payload")])
    # A record's size grown into the next payload (still inside the file): that record's payload
    # fails its checksum, so it is the one marked, not the next.
    grown = bytearray(good)
    struct.pack_into("<I", grown, recs[5][0] + 8, recs[5][2] + 4096)
    expect_record_damaged("fragment-size-grown", fix_checksums(grown), [(recs[5][0], "disagrees with the next record")])
    # Every seventh record past the end: that part holds its pose throughout.
    every = bytearray(good)
    for at, _, _ in recs[1::7]:
        struct.pack_into("<Q", every, at, 1 << 40)
    expect_record_damaged("fragment-records-seventh", fix_checksums(every),
                          [(at, "points past the end") for at, _, _ in recs[1::7]])

    # Back to the version-2 pack. Fragment payloads: flipped bits (checksum fails) in every fourth fragment.
    v1_good = good
    good, recs, n = v2_good, v2_recs, v2_n
    bad = bytearray(good)
    hit = []
    for _, o, s in recs[::4]:
        bad[o + s // 2] ^= 0x20
        hit.append(o)
    expect_played("flip-fragments", bad, hit, frames)
    # Garbage with a recomputed checksum: the codec refuses it. Which fragments the utterance plays
    # is the planner's choice, so every fragment is garbled.
    garbage = bytearray(good)
    rnd = random.Random(9)
    for at, o, s in recs:
        garbage[o:o + s] = bytes(rnd.randrange(256) for _ in range(s))
        struct.pack_into("<Q", garbage, at + 24, xxhash.xxh3_64_intdigest(bytes(garbage[o:o + s])))
    expect_played("garbage-fragments-valid-checksum", fix_checksums(garbage), [o for _, o, _ in recs], frames)

    # Read errors during playback: EIO from the streamer's pread of the pack (calls 2 to 5). In the
    # version-1 pack each read is one fragment: 4 fragments are lost. In version 2 a read may be a
    # whole block; when it fails the block's parts are read one by one, so each lost fragment is one
    # failed read and at most 4 are lost.
    env = dict(os.environ)
    env.update({"LD_PRELOAD": FAULT_SO, "SIGNCOM_FAULT_CALL": "pread", "SIGNCOM_FAULT_PATH": "pread-eio",
                "SIGNCOM_FAULT_NTH": "2", "SIGNCOM_FAULT_COUNT": "4", "SIGNCOM_FAULT_ERRNO": "EIO",
                "ASAN_OPTIONS": env.get("ASAN_OPTIONS", "") + ":verify_asan_link_order=0"})
    for label, data, lost in [("pread-eio-v1", v1_good, (4, 4)), ("pread-eio-v2", good, (1, 4))]:
        path = os.path.join(WORKDIR, label + ".scpk")
        open(path, "wb").write(data)
        rc, _, err, st = play(path, env)
        no_crash(label, rc, err)
        check(rc == 0 and st is not None, f"{label}: exit {rc}: {err[-400:]}")
        if st is not None:
            check(st["frames"] == ran_to_end(st), f"{label}: {st['frames']} frames, expected {ran_to_end(st)}")
            check(lost[0] <= st["damaged"] <= lost[1],
                  f"{label}: {st['damaged']} damaged, expected {lost[0]} to {lost[1]} of the 4 failed reads")
            check(err.count("Input/output error (holding the last pose)") == st["damaged"],
                  f"{label}: a line naming the read error per lost fragment: {err[-800:]}")
            print(f"ok {label}: {st['frames']} frames, {st['damaged']} fragments unreadable, reported", flush=True)

    # Random damage: every case is detected by verify; the player never crashes, and either plays
    # every frame (exit 0) or refuses at open with one line naming where (exit 1).
    rnd = random.Random(20261214)
    outcomes = {"refused": 0, "played": 0, "played-with-damage": 0}
    for i in range(RANDOM_CASES):
        c = bytearray(good)
        if rnd.random() < 0.2:
            c = c[:rnd.randrange(n)]
            what = f"truncated to {len(c)}"
        else:
            # A third of the flips land anywhere, a third in the
            # metadata (the first page), a third in fragment payloads.
            def spot():
                r = rnd.random()
                if r < 1 / 3:
                    return rnd.randrange(n)
                if r < 2 / 3:
                    return rnd.randrange(sec["fragments"][0])
                _, o, s = recs[rnd.randrange(len(recs))]
                return o + rnd.randrange(s)
            spots = [spot() for _ in range(rnd.randint(1, 8))]
            for at in spots:
                c[at] ^= 1 << rnd.randrange(8)
            what = f"bits flipped at {spots}"
        label = f"random-{i:02d}"
        path = os.path.join(WORKDIR, label + ".scpk")
        open(path, "wb").write(c)
        rc, _, err, st = play(path)
        no_crash(label, rc, err)
        check(rc in (0, 1), f"{label} ({what}): exit {rc}")
        if rc == 1:
            lines = [l for l in err.splitlines() if l.startswith("signcom-player:") and "warning" not in l]
            check(len(lines) == 1 and re.search(r"pack header|pack section '\w+'|fragment seq \d+", lines[0]),
                  f"{label} ({what}): the error names the place: {lines}")
            outcomes["refused"] += 1
        elif st is not None:
            check(st["frames"] == ran_to_end(st), f"{label} ({what}): {st['frames']} frames, expected {ran_to_end(st)}")
            outcomes["played-with-damage" if st["damaged"] else "played"] += 1
        vrc, vout, verr = verify(path)
        no_crash(label + " verify", vrc, verr)
        check(vrc == 1, f"{label} ({what}): verify exit {vrc}, expected 1 (every byte is checked)")
    print(f"random damage: {RANDOM_CASES} cases, {outcomes}", flush=True)

    if FAILURES:
        print(f"{len(FAILURES)} checks failed", flush=True)
        return 1
    print("all damaged-pack checks passed", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
