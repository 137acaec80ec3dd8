"""Per-clip scores and the calibration that gives them a scale (docs/evaluation.md)."""
import numpy as np
import numpy.ma as ma
from pose_format import Pose

from . import keypoints as K
from . import metrics as M

HANDS = np.r_[K.RIGHT_HAND, K.LEFT_HAND]
WRISTS = [K.ARM_POINTS.index("RIGHT_WRIST"), K.ARM_POINTS.index("LEFT_WRIST")]
# The calibration's time shift: 4 frames at 25 fps (160 ms), about a fifth of a letter.
SHIFT_FRAMES = 4


def read_track(path, name=""):
    with open(path, "rb") as f:
        return K.arms_and_hands(Pose.read(f.read()), name or str(path))


def clip_window(track, span, fps):
    """(first, last) frames of the rendered clip that show the sign `span`."""
    first = max(0, int(round(span.start_s * fps)))
    last = min(track.frames, int(round(span.end_s * fps)))
    return first, max(first + 1, last)


def source_window(src, span):
    """(first, last) frames of the source that the player played for `span`."""
    first = max(0, min(src.frames - 1, int(round(span.source_in_s * src.fps))))
    last = min(src.frames, int(round(span.source_out_s * src.fps)) + 1)
    return first, max(first + 1, last)


def parts(points):
    """The parts scored: the arms and hands together, the hands, the arms."""
    return {"arms_hands": points, "hands": points[:, HANDS], "arms": points[:, K.ARMS]}


def shifted(points, k):
    """The sequence `k` frames later, its first frame held (a copy that lags by k frames)."""
    if k <= 0:
        return points
    return ma.concatenate([points[:1].repeat(k, axis=0), points[:-k]], axis=0)


def _median_length(points, i, j):
    d = points[:, i] - points[:, j]
    v = ma.sqrt((d ** 2).sum(axis=1))
    return float(ma.median(v)) if v.count() else None


def reproportioned(ref, like):
    """The reference (normalised points) with the 2D bone lengths of `like` (the rendered clip's):
    each upper arm and forearm scaled to the rendered one's median length, keeping its direction, and
    each hand scaled about its wrist to the rendered hand's size and moved with the arm's wrist. What
    a signer with the avatar's proportions would look like doing exactly the source's motion."""
    out = ref.copy()
    for side, hand in (("RIGHT", K.RIGHT_HAND), ("LEFT", K.LEFT_HAND)):
        s, e, w = (K.ARM_POINTS.index(f"{side}_{n}") for n in ("SHOULDER", "ELBOW", "WRIST"))
        ratios = []
        for i, j in ((s, e), (e, w)):
            lr, lh = _median_length(ref, i, j), _median_length(like, i, j)
            ratios.append(lh / lr if lr and lh else 1.0)
        out[:, e] = ref[:, s] + (ref[:, e] - ref[:, s]) * ratios[0]
        out[:, w] = out[:, e] + (ref[:, w] - ref[:, e]) * ratios[1]
        h0, h9 = hand.start, hand.start + K.HAND_POINTS.index("MIDDLE_FINGER_MCP")
        lr, lh = _median_length(ref, h0, h9), _median_length(like, h0, h9)
        k = lh / lr if lr and lh else 1.0
        moved = ref[:, h0] + (out[:, w] - ref[:, w])
        out[:, hand] = moved[:, None] + (ref[:, hand] - ref[:, h0:h0 + 1]) * k
    return out


def score_clip(est, src, span, fps, sources, est_noise=None):
    """The scores of one rendered sign.

    est: the Holistic track of the rendered clip; src: its source's track; span: the sign in the plan;
    sources: gloss -> normalised source track (the whole lexicon, for retrieval); est_noise: the
    track estimated from the same frames moved by a pixel (the estimator's noise floor), or None.
    """
    a, b = clip_window(est, span, fps)
    s0, s1 = source_window(src, span)
    ne, ns = K.normalised(est), K.normalised(src)
    hyp, ref = ne.points[a:b], ns.points[s0:s1]
    out = {"gloss": span.gloss, "clip_frames": [a, b], "source_frames": [s0, s1], "fps_source": src.fps}
    ph, pr = parts(hyp), parts(ref)
    for name in ph:
        out[f"dtw_{name}"] = M.dtw_mje(ph[name], pr[name])
    # The error the avatar's proportions alone make, and what is left beyond them.
    pp = parts(reproportioned(ref, hyp))
    for name in ("hands", "arms"):
        out[f"proportions_{name}"] = M.dtw_mje(pp[name], pr[name])
        out[f"beyond_proportions_{name}"] = M.dtw_mje(ph[name], pp[name])
    # Retrieval: the distance to every sign of the lexicon, the whole source file of each.
    dist = {g: M.dtw_mje(hyp, t.points) for g, t in sources.items()}
    ranked = sorted(dist, key=dist.get)
    out["retrieved"] = ranked[0]
    out["rank"] = ranked.index(span.gloss) + 1 if span.gloss in dist else None
    out["distances"] = dist
    # Hand detection, frame by frame against the source frame shown at that instant.
    for side in K.HANDS:
        seen_src = src.hand_seen(side)
        ks = np.arange(a, b)
        idx = np.clip(np.round([span.source_time(k / fps) * src.fps for k in ks]).astype(int), 0, src.frames - 1)
        out[f"detect_{side.lower()}"] = M.detection_rate(est.hand_seen(side)[ks], seen_src[idx])
        out[f"source_has_{side.lower()}"] = int(seen_src[idx].sum())
    # Join jerk of the wrists, rendered against the source's own.
    jr, js = M.rms_jerk(hyp[:, WRISTS], fps), M.rms_jerk(ref[:, WRISTS], src.fps)
    out["jerk_rendered"], out["jerk_source"] = jr, js
    out["jerk_ratio"] = jr / js if jr is not None and js else None
    if est_noise is not None:
        pn = parts(K.normalised(est_noise).points[a:b])
        for name in ph:
            out[f"noise_{name}"] = M.dtw_mje(pn[name], ph[name])
    return out


# Letter recognition compares the held part of each letter: the middle 60 % of its frames, the
# ends being the transitions from and to rest (the signer's own in the source, the player's fades in
# the render). docs/evaluation.md, "What is compared", has the variants measured.
HELD_SHARE = 0.6


def held(points, share=HELD_SHARE):
    n = points.shape[0]
    a = int(n * (1 - share) / 2)
    return points[a:max(a + 1, int(n * (1 + share) / 2))]


def letter_shapes(sources):
    """gloss -> the held handshape of each real letter's source (wrist-relative, hand-size normalised)."""
    return {g: held(K.hand_shape(t).points) for g, t in sources.items()}


def score_letter(est, span, fps, shapes):
    """Handshape recognition: the rendered right hand's held handshape against every real letter's
    (letter_shapes); returns (recognised letter, distances)."""
    a, b = clip_window(est, span, fps)
    hyp = held(K.hand_shape(est.slice(a, b)).points)
    dist = {g: M.dtw_mje(hyp, p) for g, p in shapes.items()}
    return min(dist, key=dist.get), dist


def calibration(sources, letter_sources):
    """The scale of the figures, from the sources alone: a source against itself, against a copy of
    itself SHIFT_FRAMES later, and against every other sign (arms and hands, shoulder widths); and
    the same for the handshapes of the letters."""
    out = {"self": [], "shifted": [], "other": [], "shape_shifted": [], "shape_other": []}
    glosses = list(sources)
    for g in glosses:
        p = sources[g].points
        out["self"].append(M.dtw_mje(p, p))
        out["shifted"].append(M.dtw_mje(shifted(p, SHIFT_FRAMES), p))
        out["other"].extend(M.dtw_mje(sources[h].points, p) for h in glosses if h != g)
    for g in letter_sources:
        p = letter_sources[g]
        out["shape_shifted"].append(M.dtw_mje(shifted(p, SHIFT_FRAMES), p))
        out["shape_other"].extend(M.dtw_mje(letter_sources[h], p) for h in letter_sources if h != g)
    return {k: summary(v) for k, v in out.items()}


def summary(values):
    v = np.asarray([x for x in values if x is not None], float)
    if v.size == 0:
        return None
    return {"median": float(np.median(v)), "min": float(v.min()), "max": float(v.max()),
            "p5": float(np.percentile(v, 5)), "count": int(v.size)}
