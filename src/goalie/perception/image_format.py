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
    yuv = rgb.astype(np.float32) @ _RGB_TO_YUV601.T + _YUV601_OFFSET
    h, w = rgb.shape[:2]
    pairs = yuv.reshape(h, w // 2, 2, 3)
    chroma = pairs[:, :, :, 1:].mean(axis=2)  # h x w/2 x (U, V)
    out = np.empty((h, w // 2, 4), np.float32)
    out[:, :, 0] = pairs[:, :, 0, 0]
    out[:, :, 1] = chroma[:, :, 0]
    out[:, :, 2] = pairs[:, :, 1, 0]
    out[:, :, 3] = chroma[:, :, 1]
    return np.clip(np.rint(out), 0, 255).astype(np.uint8).reshape(h, w, 2)
