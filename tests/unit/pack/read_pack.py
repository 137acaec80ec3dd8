#!/usr/bin/env python3
"""Independent reader of .scpk versions 1 and 2, written from docs/pack-format.md only (not from the C++).

Usage: read_pack.py PACK [--expect-golden] [--expect-version N]

Parses the header, directory, strings, skeleton, sequences and fragment tables, checks every rule
the format page states (checksums with the `xxhash` package, computed offsets, zero padding, the
fragment payload header counts), prints a summary, and with --expect-golden compares the content
with what tests/unit/pack/golden_pack.h and pack_test_data.h define for the golden packs
(golden-v1.scpk, golden-v2.scpk).
Exits 1 on the first disagreement.
"""

import struct
import sys

import xxhash

PAGE = 4096
NAMES = ["strings", "skeleton", "index", "sequences", "face", "fragments"]


def fail(msg):
    print("read_pack.py: " + msg, file=sys.stderr)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def align(v, a):
    return (v + a - 1) // a * a


def pages_touched(off, size):
    return (off + size - 1) // PAGE - off // PAGE + 1


def place_extent(end, size):
    """Version 2: where a block extent of `size` bytes goes after bytes ending at `end`."""
    packed = align(end, 16)
    if pages_touched(packed, size) == -(-size // PAGE):
        return packed
    paged = align(end, PAGE)
    return paged if paged - end <= PAGE // 4 else packed


def main():
    path = sys.argv[1]
    golden = "--expect-golden" in sys.argv[2:]
    want_version = int(sys.argv[sys.argv.index("--expect-version") + 1]) if "--expect-version" in sys.argv else None
    b = open(path, "rb").read()
    check(len(b) >= 240, "file shorter than header")
    check(b[:4] == b"SCPK", "magic")
    version, page, flags, file_size, nsec, res0, hsum, res1 = struct.unpack_from("<IIIQIIQQ", b, 4)
    check(version in (1, 2) and page == PAGE and flags == 0 and nsec == 6, "header fields")
    check(want_version is None or version == want_version, "version %d, expected %s" % (version, want_version))
    check(res0 == 0 and res1 == 0, "reserved header fields")
    check(file_size == len(b), "file size %d vs header %d" % (len(b), file_size))
    h = bytearray(b[:240])
    h[32:40] = bytes(8)
    check(xxhash.xxh3_64_intdigest(bytes(h)) == hsum, "header checksum")

    secs = []
    prev_end = 240
    for i in range(6):
        sid, res, off, size, csum = struct.unpack_from("<IIQQQ", b, 48 + 32 * i)
        check(sid == i + 1 and res == 0, "directory entry %d" % i)
        want = align(prev_end, (PAGE if version == 1 else 16) if sid == 6 else 8)
        check(off == want, "section %s at %d, expected %d" % (NAMES[i], off, want))
        check(off + size <= len(b), "section %s past end" % NAMES[i])
        check(all(x == 0 for x in b[prev_end:off]), "nonzero gap before %s" % NAMES[i])
        check(xxhash.xxh3_64_intdigest(b[off:off + size]) == csum, "checksum of %s" % NAMES[i])
        secs.append((off, size))
        prev_end = off + size
    check(secs[5][0] + secs[5][1] == len(b), "fragments section does not end the file")

    strings = b[secs[0][0]:secs[0][0] + secs[0][1]]

    def sref(buf, at):
        o, n = struct.unpack_from("<II", buf, at)
        check(o + n <= len(strings), "string ref outside strings")
        return strings[o:o + n].decode("utf-8")

    sk = b[secs[1][0]:secs[1][0] + secs[1][1]]
    nj, ne = struct.unpack_from("<II", sk, 0)
    check(len(sk) == 16 + 24 * nj + 16 * ne, "skeleton size")
    unit = sref(sk, 8)
    joints = []
    for j in range(nj):
        at = 16 + 24 * j
        name = sref(sk, at)
        parent, part, jflags = struct.unpack_from("<hBB", sk, at + 8)
        offset = struct.unpack_from("<3f", sk, at + 12)
        check(parent == -1 if j == 0 else 0 <= parent < j, "parent of joint %d" % j)
        check(part < 7 and jflags & ~1 == 0, "part/flags of joint %d" % j)
        joints.append((name, parent, part, jflags & 1, offset))
    ends = []
    for e in range(ne):
        at = 16 + 24 * nj + 16 * e
        parent, res = struct.unpack_from("<hH", sk, at)
        check(0 <= parent < nj and res == 0, "end site %d" % e)
        ends.append((parent, struct.unpack_from("<3f", sk, at + 4)))

    sq = b[secs[3][0]:secs[3][0] + secs[3][1]]
    ns, ff, nf, nl = struct.unpack_from("<IIII", sq, 0)
    check(ff >= 1 and len(sq) >= 16 + 64 * ns + 8 * nl + 32 * nf, "sequences size")
    labels_at = 16 + 64 * ns
    frags_at = labels_at + 8 * nl
    blocks_at = frags_at + 32 * nf
    next_block = 0
    payload_order = []  # (fragment index, block index or None) in the order payloads lie in the file
    joint_parts = sorted({p for (_, _, p, _, _) in joints})
    seqs = []
    next_label = next_frag = 0
    next_off = secs[5][0]
    for s in range(ns):
        at = 16 + 64 * s
        name = sref(sq, at)
        frames, markers, rate, label_first, blocks = struct.unpack_from("<IIdII", sq, at + 8)
        firsts = struct.unpack_from("<8I", sq, at + 32)
        check(frames >= 1 and rate > 0 and blocks == -(-frames // ff), "sequence %d header" % s)
        check(label_first == next_label, "marker labels of sequence %d" % s)
        labels = [sref(sq, labels_at + 8 * (label_first + m)) for m in range(markers)]
        next_label += markers
        parts = joint_parts + ([7] if markers > 0 else [])
        for p in range(8):
            if p in parts:
                check(firsts[p] == next_frag, "first fragment of seq %d part %d" % (s, p))
                next_frag += blocks
            else:
                check(firsts[p] == 0xFFFFFFFF, "absent part %d of seq %d" % (p, s))
        if version == 1:  # part by part, block by block, each payload on its own page
            payload_order += [(firsts[p] + k, None, p, markers, frames) for p in parts for k in range(blocks)]
        else:  # block by block, the parts of a block back to back
            payload_order += [(firsts[p] + k, next_block + k, p, markers, frames) for k in range(blocks) for p in parts]
            next_block += blocks
        seqs.append((name, frames, rate, labels, blocks))
    check(next_label == nl and next_frag == nf, "label/fragment totals")
    check(len(sq) == blocks_at + (16 * next_block if version == 2 else 0), "sequences size with the block table")

    current_block = None
    for (i, blk, p, markers, frames) in payload_order:
        off, size, first, count, part, r0, r1, r2, csum = struct.unpack_from("<QIIIBBBBQ", sq, frags_at + 32 * i)
        if version == 1:
            check(off == next_off and off % PAGE == 0 and size > 0, "fragment %d offset" % i)
        else:
            if blk != current_block:  # the first payload of a block starts its extent
                check(current_block is None or next_off == block_end, "block %s does not end with its last payload" % current_block)
                boff, bsize, bres = struct.unpack_from("<QII", sq, blocks_at + 16 * blk)
                check(bres == 0 and bsize > 0, "block %d record" % blk)
                check(boff == place_extent(next_off, bsize), "block %d at %d, expected %d" % (blk, boff, place_extent(next_off, bsize)))
                check(pages_touched(boff, bsize) <= -(-bsize // PAGE) + 1, "block %d touches too many pages" % blk)
                check(all(x == 0 for x in b[next_off:boff]), "block %d padding" % blk)
                current_block = blk
                want = boff
                block_end = boff + bsize
            else:
                want = align(next_off, 16)
                check(all(x == 0 for x in b[next_off:want]), "fragment %d padding" % i)
            check(off == want and size > 0 and off + size <= block_end, "fragment %d offset %d, expected %d" % (i, off, want))
        k = first // ff
        check(first == k * ff and count == min(ff, frames - first), "fragment %d frames" % i)
        check(part == p and r0 == r1 == r2 == 0, "fragment %d part" % i)
        payload = b[off:off + size]
        check(len(payload) == size, "fragment %d past end" % i)
        check(xxhash.xxh3_64_intdigest(payload) == csum, "fragment %d checksum" % i)
        if version == 1:
            end = align(off + size, PAGE)
            check(all(x == 0 for x in b[off + size:end]), "fragment %d padding" % i)
        else:
            end = off + size
        # The codec's fixed header: magic, version, bits, counts (fragment_codec.h).
        magic = payload[:4]
        fc, jc, tc, mc = struct.unpack_from("<IHHH", payload, 8)
        want_j = sum(1 for jt in joints if jt[2] == p) if p < 7 else 0
        want_t = sum(1 for jt in joints if jt[2] == p and jt[3]) if p < 7 else 0
        check(magic == b"SCFC" and fc == count and jc == want_j and tc == want_t and
              mc == (markers if p == 7 else 0), "fragment %d payload header" % i)
        next_off = end
    if version == 2 and current_block is not None:
        check(next_off == block_end, "the last block does not end with its last payload")
    check(next_off == len(b), "fragments do not end the file")

    print("%s: version %d, %d joints (%s), %d sequences, %d fragments of %d frames, %d bytes" %
          (path, version, nj, unit, ns, nf, ff, len(b)))
    for (name, frames, rate, labels, blocks) in seqs:
        print("  %s: %d frames at %.6g Hz, %d markers, %d fragments per part" % (name, frames, rate, len(labels), blocks))

    if golden:
        check(unit == "cm" and ff == 8, "golden unit / fragment_frames")
        check([j[0] for j in joints] == ["Hips", "RightArm", "RightHand", "RightIndex1", "LeftArm"], "golden names")
        check([j[1] for j in joints] == [-1, 0, 1, 2, 0], "golden parents")
        check([j[2] for j in joints] == [0, 3, 3, 4, 5], "golden parts")
        check([j[3] for j in joints] == [1, 0, 0, 0, 0], "golden animated flags")
        check([j[4] for j in joints] == [(0, 95, 0), (-15, 45, 0), (-28, 0, 0), (-4, 0, 1), (15, 45, 0)], "golden offsets")
        check(ends == [(3, (-3.0, 0.0, 0.0))], "golden end sites")
        check([(s[0], s[1], s[3]) for s in seqs] == [("take01", 10, ["M0", "M1", "M2"]), ("take02", 6, [])], "golden sequences")
        check(abs(seqs[0][2] - 100.0) < 1e-9 and abs(seqs[1][2] - 120.0) < 1e-9, "golden rates")
        index = b[secs[2][0]:secs[2][0] + secs[2][1]]
        face = b[secs[4][0]:secs[4][0] + secs[4][1]]
        check(index == b"IDX-golden" + bytes((i * 11) % 256 for i in range(22)), "golden index blob")
        check(face == b"FACE" + bytes(255 - i for i in range(9)), "golden face blob")
        print("golden content matches")


if __name__ == "__main__":
    main()
