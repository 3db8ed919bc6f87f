"""Camera pixel layouts: the NAO's cameras deliver YUYV (YUV422, FACTS-NAO §3), image files
and the clean renderer give RGB. The vision converts at its entry with these, once per frame."""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.perception.cvtypes import u8

# BT.601 video range (Y 16-235, U/V 16-240), the convention of UVC cameras' YUYV.
_RGB_TO_YUV601 = np.array(
    [[0.257, 0.504, 0.098], [-0.148, -0.291, 0.439], [0.439, -0.368, -0.071]], np.float32
)
_YUV601_OFFSET = np.array([16.0, 128.0, 128.0], np.float32)
_RGB_TO_YUV601.flags.writeable = False
_YUV601_OFFSET.flags.writeable = False


def yuyv_to_rgb(yuyv: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """H x W x 2 packed YUYV (Y0 U Y1 V per pixel pair) -> H x W x 3 RGB. W must be even."""
    if yuyv.ndim != 3 or yuyv.shape[2] != 2 or yuyv.shape[1] % 2:
        raise ValueError(f"YUYV image must be H x W x 2 with an even W, not {yuyv.shape}")
    return u8(cv2.cvtColor(yuyv, cv2.COLOR_YUV2RGB_YUYV))


def rgb_to_yuyv(rgb: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """H x W x 3 RGB -> H x W x 2 packed YUYV, as a NAO camera would deliver the same scene:
    full-resolution luma, chroma averaged over each horizontal pixel pair (BT.601, the same
    video-range matrix that OpenCV's YUYV decoder inverts). W must be even."""
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.shape[1] % 2:
        raise ValueError(f"RGB image must be H x W x 3 with an even W, not {rgb.shape}")
    # cv2.transform: the 3x3 matrix and offset per pixel in one pass (numpy's matmul over a
    # frame was most of a realistic frame's cost).
    m = np.hstack([_RGB_TO_YUV601, _YUV601_OFFSET[:, None]])
    yuv = cv2.transform(np.ascontiguousarray(rgb, np.uint8).astype(np.float32), m)
    h, w = rgb.shape[:2]
    out = np.empty((h, w // 2, 4), np.float32)
    out[:, :, 0] = yuv[:, 0::2, 0]
    out[:, :, 2] = yuv[:, 1::2, 0]
    # Chroma averaged over each pixel pair.
    np.add(yuv[:, 0::2, 1], yuv[:, 1::2, 1], out=out[:, :, 1])
    np.add(yuv[:, 0::2, 2], yuv[:, 1::2, 2], out=out[:, :, 3])
    out[:, :, 1::2] *= 0.5
    # Rounded to nearest (half to even, as np.rint) and saturated, in one OpenCV pass.
    return u8(cv2.convertScaleAbs(out.reshape(h, w * 2)).reshape(h, w, 2))
