"""Image patches around ball candidates, for the learned classifiers."""

from __future__ import annotations

import math

import cv2
import numpy as np
from numpy.typing import NDArray


def square_crop(
    image: NDArray[np.uint8], u: float, v: float, half_px: float, min_inside: float
) -> NDArray[np.uint8] | None:
    """The square of half side `half_px` around pixel (u, v), its part outside the image filled
    by replicating the border. None when less than `min_inside` of its area (0..1) lies in the
    image, or when less than 2 x 2 pixels do."""
    h, w = image.shape[:2]
    x0, x1 = math.floor(u - half_px), math.ceil(u + half_px) + 1
    y0, y1 = math.floor(v - half_px), math.ceil(v + half_px) + 1
    cx0, cy0, cx1, cy1 = max(0, x0), max(0, y0), min(w, x1), min(h, y1)
    if cx1 - cx0 < 2 or cy1 - cy0 < 2:
        return None
    if (cx1 - cx0) * (cy1 - cy0) < min_inside * (x1 - x0) * (y1 - y0):
        return None
    crop = np.ascontiguousarray(image[cy0:cy1, cx0:cx1])
    if (cx0, cy0, cx1, cy1) == (x0, y0, x1, y1):
        return crop
    pad = cv2.copyMakeBorder(crop, cy0 - y0, y1 - cy1, cx0 - x0, x1 - cx1, cv2.BORDER_REPLICATE)
    return np.asarray(pad, np.uint8)
