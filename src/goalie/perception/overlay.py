"""Debug overlays of the vision results (computed only when asked for)."""

from __future__ import annotations

from types import MappingProxyType

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.representations.perception import Percepts

U8 = NDArray[np.uint8]

_TYPE_COLOUR = MappingProxyType({"L": (255, 60, 60), "T": (60, 160, 255), "X": (255, 0, 255)})


def draw_overlay(image: U8, percepts: Percepts) -> U8:
    """RGB image with the field boundary (yellow), corners (coloured, with the type letter),
    posts (cyan) and the ball (red circle)."""
    out = np.ascontiguousarray(image.copy())
    if percepts.boundary is not None and percepts.boundary.polygon:
        poly = np.round(np.array(percepts.boundary.polygon)).astype(np.int32)
        cv2.polylines(out, [poly], True, (255, 255, 0), 1, cv2.LINE_AA)
    for lm in percepts.landmarks:
        if lm.pixel is None or not np.all(np.isfinite(lm.pixel)):
            continue
        u, v = round(lm.pixel[0]), round(lm.pixel[1])
        if lm.kind == "post":
            cv2.drawMarker(out, (u, v), (0, 255, 255), cv2.MARKER_TRIANGLE_UP, 14, 2)
            label = {"left": "PL", "right": "PR"}.get(lm.side, "P")
            cv2.putText(
                out, label, (u + 6, v + 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 255, 255), 1
            )
            continue
        col = _TYPE_COLOUR.get(lm.kind, (255, 255, 255))
        cv2.circle(out, (u, v), 5, col, 2)
        cv2.putText(out, lm.kind, (u + 6, v - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.6, col, 2)
    for b in percepts.balls:
        if b.pixel is None:
            continue
        r = round(b.radius_px or 8)
        cv2.circle(out, (round(b.pixel[0]), round(b.pixel[1])), max(r, 3), (255, 0, 0), 2)
    return out
