"""The scores: dynamic-time-warping mean joint error with masking, detection rate, jerk.

DTW-MJE follows pose-evaluation's nDTW-MJE (Jiang et al. 2025, after Ham2Pose): both sequences are
normalised by the shoulders (keypoints.normalised), the cost of matching two frames is the mean over
the points of the Euclidean distance, a point the reference lacks is left out of that mean, and a
point the hypothesis lacks where the reference has it counts as if it were at the origin (the
zero-fill of pose-evaluation's default, so a lost hand costs its distance from the shoulders'
centre). The score is the DTW path's total cost divided by its length: the mean error per matched
pair of frames, in shoulder widths, independent of the clips' lengths (docs/evaluation.md).
"""
import numpy as np
import numpy.ma as ma


def frame_costs(hyp, ref):
    """(len(hyp), len(ref)) matrix of per-pair mean joint errors; hyp and ref are masked arrays
    (frames, points, dims)."""
    h = ma.getdata(hyp).astype(np.float64)
    hm = ma.getmaskarray(hyp).any(axis=2)
    r = ma.getdata(ref).astype(np.float64)
    rm = ma.getmaskarray(ref).any(axis=2)
    h = np.where(hm[:, :, None], 0.0, h)  # zero-fill what the hypothesis misses
    d = np.linalg.norm(h[:, None, :, :] - r[None, :, :, :], axis=3)  # (H, R, P)
    keep = ~rm[None, :, :]
    count = keep.sum(axis=2)
    total = np.where(keep, d, 0.0).sum(axis=2)
    return np.where(count > 0, total / np.maximum(count, 1), 0.0)


def dtw(cost):
    """(mean cost along the optimal path, path as a list of (i, j)) for a cost matrix, with the
    steps (1, 0), (0, 1) and (1, 1), both ends anchored."""
    n, m = cost.shape
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    for i in range(1, n + 1):
        row, prev, c = acc[i], acc[i - 1], cost[i - 1]
        for j in range(1, m + 1):
            best = prev[j - 1]
            if prev[j] < best:
                best = prev[j]
            if row[j - 1] < best:
                best = row[j - 1]
            row[j] = c[j - 1] + best
    path, i, j = [], n, m
    while i > 0 and j > 0:
        path.append((i - 1, j - 1))
        steps = ((acc[i - 1, j - 1], i - 1, j - 1), (acc[i - 1, j], i - 1, j), (acc[i, j - 1], i, j - 1))
        _, i, j = min(steps, key=lambda s: s[0])
    path.reverse()
    return float(acc[n, m] / len(path)), path


def dtw_mje(hyp, ref):
    """DTW mean joint error of hypothesis `hyp` against reference `ref` (masked point arrays)."""
    if hyp.shape[0] == 0 or ref.shape[0] == 0:
        raise ValueError("dtw_mje: an empty sequence")
    return dtw(frame_costs(hyp, ref))[0]


def detection_rate(seen_hyp, seen_ref):
    """Share of the frames where the reference has the hand in which the hypothesis has it too;
    None where the reference never has it."""
    seen_ref = np.asarray(seen_ref, bool)
    if not seen_ref.any():
        return None
    return float(np.asarray(seen_hyp, bool)[seen_ref].mean())


def rms_jerk(points, fps):
    """Root mean square of the third time derivative of each point (shoulder widths per s^3), over
    the runs of four consecutive frames that all have the point."""
    p = ma.getdata(points).astype(np.float64)
    m = ma.getmaskarray(points).any(axis=2)
    if p.shape[0] < 4:
        return None
    j = (p[3:] - 3 * p[2:-1] + 3 * p[1:-2] - p[:-3]) * fps ** 3
    ok = ~(m[3:] | m[2:-1] | m[1:-2] | m[:-3])
    if not ok.any():
        return None
    sq = (j ** 2).sum(axis=2)[ok]
    return float(np.sqrt(sq.mean()))
