"""Keypoint tracks taken out of pose-format files: the arms and the hands of MediaPipe Holistic, in
the source's pixels, with a mask where the estimator (or the source) has no point.

A track is a masked array of shape (frames, points, 2): x and y in pixels of its own video (pose-format
stores Holistic's normalised coordinates multiplied by the width and the height). The depth is left
out: Holistic's z of the body is weak and its hand z is relative to the wrist, and the rendered clip
and the source disagree on its scale (docs/evaluation.md, "What is compared").
"""
from dataclasses import dataclass

import numpy as np
import numpy.ma as ma

ARM_POINTS = ("RIGHT_SHOULDER", "RIGHT_ELBOW", "RIGHT_WRIST", "LEFT_SHOULDER", "LEFT_ELBOW", "LEFT_WRIST")
HAND_POINTS = ("WRIST", "THUMB_CMC", "THUMB_MCP", "THUMB_IP", "THUMB_TIP",
               "INDEX_FINGER_MCP", "INDEX_FINGER_PIP", "INDEX_FINGER_DIP", "INDEX_FINGER_TIP",
               "MIDDLE_FINGER_MCP", "MIDDLE_FINGER_PIP", "MIDDLE_FINGER_DIP", "MIDDLE_FINGER_TIP",
               "RING_FINGER_MCP", "RING_FINGER_PIP", "RING_FINGER_DIP", "RING_FINGER_TIP",
               "PINKY_MCP", "PINKY_PIP", "PINKY_DIP", "PINKY_TIP")
HANDS = ("RIGHT", "LEFT")
# Index ranges of the points in a track made by `arms_and_hands`.
ARMS = slice(0, 6)
RIGHT_HAND = slice(6, 27)
LEFT_HAND = slice(27, 48)
POINT_NAMES = ARM_POINTS + tuple(f"RIGHT_{n}" for n in HAND_POINTS) + tuple(f"LEFT_{n}" for n in HAND_POINTS)
# A point counts as seen when its confidence is above this (Holistic writes 0 for a hand it did not
# find and the visibility, 0 to 1, for body points).
MIN_CONFIDENCE = 0.2


@dataclass
class Track:
    points: ma.MaskedArray  # (frames, 48, 2) pixels, masked where not seen
    fps: float
    name: str = ""

    @property
    def frames(self):
        return self.points.shape[0]

    def hand_seen(self, side):
        """Per frame, whether the `side` ("RIGHT" or "LEFT") hand has its points."""
        sl = RIGHT_HAND if side == "RIGHT" else LEFT_HAND
        return ~ma.getmaskarray(self.points[:, sl, 0]).all(axis=1)

    def slice(self, first, last):
        return Track(self.points[first:last], self.fps, self.name)


def _component_index(pose):
    out, first = {}, 0
    for c in pose.header.components:
        out[c.name] = (first, list(c.points))
        first += len(c.points)
    return out


def arms_and_hands(pose, name=""):
    """The 6 arm points of POSE_LANDMARKS and both hands' 21 points of a pose-format Pose."""
    comps = _component_index(pose)
    data = np.asarray(pose.body.data[:, 0, :, :2], dtype=np.float64)
    conf = np.asarray(pose.body.confidence[:, 0, :], dtype=np.float64)
    index = []
    for point in ARM_POINTS:
        first, names = comps["POSE_LANDMARKS"]
        index.append(first + names.index(point))
    for side in HANDS:
        first, names = comps[f"{side}_HAND_LANDMARKS"]
        index.extend(first + names.index(p) for p in HAND_POINTS)
    pts = data[:, index, :]
    seen = conf[:, index] > MIN_CONFIDENCE
    # A hand is all or nothing: Holistic gives all 21 points or none.
    for sl in (RIGHT_HAND, LEFT_HAND):
        whole = seen[:, sl].all(axis=1)
        seen[:, sl] = whole[:, None]
    mask = np.repeat(~seen[:, :, None], 2, axis=2)
    return Track(ma.MaskedArray(pts, mask=mask), float(pose.body.fps), name)


def shoulder_frame(track):
    """(centre (2,), width) of the shoulders over the track: the median of the frames that see both."""
    ls = track.points[:, ARM_POINTS.index("LEFT_SHOULDER")]
    rs = track.points[:, ARM_POINTS.index("RIGHT_SHOULDER")]
    both = ~(ma.getmaskarray(ls).any(axis=1) | ma.getmaskarray(rs).any(axis=1))
    if not both.any():
        raise ValueError(f"{track.name}: no frame shows both shoulders")
    l, r = np.asarray(ls[both]), np.asarray(rs[both])
    centre = np.median((l + r) / 2, axis=0)
    width = float(np.median(np.linalg.norm(l - r, axis=1)))
    if width <= 0:
        raise ValueError(f"{track.name}: the shoulders coincide")
    return centre, width


def normalised(track):
    """The track centred on the shoulders' midpoint and divided by the shoulder width (as
    pose-evaluation's normalisation does), so that signers and avatars of any size and framing
    compare in shoulder widths."""
    centre, width = shoulder_frame(track)
    return Track((track.points - centre) / width, track.fps, track.name)


def hand_shape(track, side="RIGHT"):
    """The hand's 21 points relative to its wrist, divided by the wrist-to-middle-knuckle length of
    that frame: the handshape and its orientation in the picture, without where the hand is."""
    sl = RIGHT_HAND if side == "RIGHT" else LEFT_HAND
    h = track.points[:, sl]
    wrist = h[:, 0:1]
    mcp = h[:, HAND_POINTS.index("MIDDLE_FINGER_MCP")]
    size = ma.sqrt(((mcp - wrist[:, 0]) ** 2).sum(axis=1))
    size = ma.masked_less_equal(size, 0)
    return Track((h - wrist) / size[:, None, None], track.fps, track.name)


def resample(track, fps):
    """The track at another frame rate: the nearest frame at each new instant (keypoints are not
    interpolated across a missing hand)."""
    if abs(track.fps - fps) < 1e-9:
        return track
    n = max(1, int(round(track.frames * fps / track.fps)))
    idx = np.minimum(np.round(np.arange(n) * track.fps / fps).astype(int), track.frames - 1)
    return Track(track.points[idx], fps, track.name)
