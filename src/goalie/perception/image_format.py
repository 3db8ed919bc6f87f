"""Camera pixel layouts: the NAO's cameras deliver YUYV (YUV422, FACTS-NAO §3), image files
and the clean renderer give RGB. The vision converts at its entry with these, once per frame."""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.perception.cvtypes import u8


def yuyv_to_rgb(yuyv: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """H x W x 2 packed YUYV (Y0 U Y1 V per pixel pair) -> H x W x 3 RGB. W must be even."""
    if yuyv.ndim != 3 or yuyv.shape[2] != 2 or yuyv.shape[1] % 2:
        raise ValueError(f"YUYV image must be H x W x 2 with an even W, not {yuyv.shape}")
    return u8(cv2.cvtColor(yuyv, cv2.COLOR_YUV2RGB_YUYV))


def rgb_to_yuyv(rgb: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """H x W x 3 RGB -> H x W x 2 packed YUYV, as a NAO camera would deliver the same scene:
    full-resolution luma, chroma averaged over each horizontal pixel pair (BT.601 video range,
    the convention that OpenCV's YUYV decoder inverts; Y 16-235, U and V 16-240).
    W must be even."""
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.shape[1] % 2 or rgb.dtype != np.uint8:
        raise ValueError(
            f"RGB image must be uint8 H x W x 3 with an even W, not {rgb.dtype} {rgb.shape}"
        )
    return u8(cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2YUV_YUYV))
