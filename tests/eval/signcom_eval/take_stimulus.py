"""The paper's playback-against-composition stimulus (SignCom section 5): the first signs of a
recorded take of the sample corpus played from that take's own occurrences at the times they were
recorded, against the same glosses taken from the other takes and chained one after the other.

Both are scenario scripts (docs/script.md) over the sample pack, with the same fades and the same
idle layer, so that only the choice of occurrences (and the timing that comes with them) differs.
The player plays occurrences, not whole takes: the recorded transitions between the signs are
replaced by the fades in both (docs/evaluation.md, "Stimuli").
"""
import json
import subprocess
import xml.etree.ElementTree as ET

FADE = "fade=0.12,0.12"


def eaf_glosses(eaf, tier="RH-gloss"):
    """(start ms, end ms, gloss) of the annotations of `tier` in an ELAN file, in time order."""
    root = ET.parse(eaf).getroot()
    slots = {s.get("TIME_SLOT_ID"): int(s.get("TIME_VALUE")) for s in root.iter("TIME_SLOT")}
    for t in root.iter("TIER"):
        if t.get("TIER_ID") == tier:
            anns = [(slots[a.get("TIME_SLOT_REF1")], slots[a.get("TIME_SLOT_REF2")],
                     a.find("ANNOTATION_VALUE").text.strip()) for a in t.iter("ALIGNABLE_ANNOTATION")]
            return sorted(anns)
    raise ValueError(f"{eaf}: no tier {tier}")


def instances(dbtool, pack, gloss):
    """The pack's MotionIDs of `gloss` in instance order (script GLOSS#k is the k-th): dicts with
    sequence, frame_in, frame_out."""
    r = subprocess.run([str(dbtool), "query", str(pack), "--gloss", gloss, "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"signcom-dbtool query --gloss {gloss} failed: {r.stderr}")
    return json.loads(r.stdout)["results"]


def scripts(dbtool, pack, eaf, take, signs=6, rate=100.0):
    """(playback script, composed script, glosses) for the first `signs` annotations of `take`."""
    anns = eaf_glosses(eaf)[:signs]
    t0 = anns[0][0] / 1000.0
    playback = ["at 0 idle parts=All seed=11", "blender name=hands priority=2 {"]
    composed = ["at 0 idle parts=All seed=11", "blender name=hands priority=2 {"]
    prev_end = None
    for start, end, gloss in anns:
        found = instances(dbtool, pack, gloss)
        mid = (start + end) / 2000.0 * rate
        own = [k for k, m in enumerate(found) if m["sequence"] == take and m["frame_in"] <= mid < m["frame_out"]]
        if not own:
            raise RuntimeError(f"{eaf}: {gloss} at {start} ms has no MotionID in {take}")
        for k in own:
            playback.append(f"  at {0.4 + start / 1000.0 - t0:.3f} play {gloss}#{k} {FADE}")
        others = [m for m in found if m["sequence"] != take]
        pick = others[0] if others else found[own[0]]
        ks = [k for k, m in enumerate(found) if m["sequence"] == pick["sequence"] and m["frame_in"] == pick["frame_in"]]
        gap = 0.4 if prev_end is None else max(-0.12, (start - prev_end) / 1000.0)
        for i, k in enumerate(ks):
            lead = (f"at {gap:.3f}" if prev_end is None else f"after {gap:.3f}") if i == 0 else "at +0"
            composed.append(f"  {lead} play {gloss}#{k} {FADE}")
        prev_end = end
    playback.append("}")
    composed.append("}")
    return "\n".join(playback) + "\n", "\n".join(composed) + "\n", [g for _, _, g in anns]
