"""The NAO's cameras in the realistic world (FACTS-NAO §3): what the robot gets, not what
the renderer draws.

Per frame, on the rendered RGB image: exposure gain from a lagging auto exposure, white
balance with a residual error that drifts, motion blur along the image motion during the
exposure, the rolling shutter's skew (rows read top to bottom over the read-out time while the
head turns), sensor noise, then YUYV (YUV422) chroma subsampling. Both cameras: upper
640 x 480 and lower 320 x 240 (FACTS §2). The frame carries the camera pose the robot would
estimate (goalie.sim.pose_estimate) at the exposure, and its exposure time."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal, TypeVar, cast

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraModel
from goalie.geometry.transforms import Transform3
from goalie.perception.image_format import rgb_to_yuyv
from goalie.sim.pose_estimate import (
    PoseErrors,
    draw_errors,
    estimated_camera_world,
    world_to_robot,
)
from goalie.sim.realism import EpisodeWorld, WorldParams

if TYPE_CHECKING:
    from goalie.representations.sensor import CameraFrame
    from goalie.sim.simulator import Simulator

F32 = NDArray[np.float32]
Image = TypeVar("Image", NDArray[np.uint8], NDArray[np.float32])
_MJCAM_FROM_OPTICAL = np.diag([1.0, -1.0, -1.0])


def _f32(a: object) -> F32:
    """OpenCV's result typed as the float image it is."""
    assert isinstance(a, np.ndarray)
    return a


@dataclass
class SensorState:
    """One camera's slowly varying state through an episode."""

    gain: float = 1.0
    """Exposure gain (auto exposure), relative."""
    wb: tuple[float, float, float] = (1.0, 1.0, 1.0)
    """White-balance gains, per channel."""
    last_rot: NDArray[np.float64] | None = None
    """The camera's true world rotation at the previous frame (for its angular velocity)."""
    last_t: float = math.nan
    frames: int = 0


def skew_and_blur(
    image: Image,
    omega_cam: tuple[float, float],
    fx: float,
    fy: float,
    readout_s: float,
    exposure_s: float,
) -> Image:
    """Rolling-shutter skew and motion blur of an image (8-bit or float) for a camera turning at
    `omega_cam` = (about its optical x, about its optical y), rad/s.

    A static point at the image centre moves at (du/dt, dv/dt) = (-fx w_y, fy w_x) px/s. The
    frame is stamped at its centre row; row r is read (r - h/2) / h * readout later, so its
    content is shifted by that much motion (an affine shear and stretch). The blur is a line
    kernel of the motion during the exposure."""
    h, w = image.shape[:2]
    du = -fx * omega_cam[1]
    dv = fy * omega_cam[0]
    out = image
    a = du * readout_s / h
    b = dv * readout_s / h
    if abs(a) * h / 2 > 0.3 or abs(b) * h / 2 > 0.3:
        # Output row y shows the scene as it was at that row's read-out: source = y shifted
        # back by the motion of (y - h/2) / h * readout seconds.
        m = np.array([[1.0, -a, a * h / 2], [0.0, 1.0 - b, b * h / 2]], np.float64)
        out = cast(Image, cv2.warpAffine(
            out, m, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
            borderMode=cv2.BORDER_REPLICATE,
        ))  # fmt: skip
    # The blur: a box over the motion's extent along each image axis (separable, so cheap;
    # a diagonal motion gets a rectangle rather than a line).
    kx = round(abs(du * exposure_s))
    ky = round(abs(dv * exposure_s))
    if kx > 1 or ky > 1:
        out = cast(Image, cv2.blur(out, (max(1, min(kx, 41)), max(1, min(ky, 41)))))
    return out


def auto_exposure(gain: float, mean_luma: float, target: float, rate: float) -> float:
    """The next frame's exposure gain: a fraction `rate` of the (log) brightness error
    corrected, as camera firmware does over a few frames; bounded to 0.25..4."""
    err = math.log(max(target, 1e-3) / max(mean_luma, 1e-3))
    return float(min(4.0, max(0.25, gain * math.exp(rate * err))))


class NaoCameras:
    """The upper and lower cameras of the keeper in the realistic world."""

    def __init__(self, sim: Simulator, params: WorldParams) -> None:
        self.sim = sim
        self.params = params
        m = sim.model
        # the kinematic keeper's links, or the dynamic NAO's (its URDF names)
        head, neck = ("Head", "Neck") if sim.params.body == "dynamic" else ("head", "neck")
        self._head = m.body(head).id
        self._neck = m.body(neck).id
        self._torso = m.body("torso").id
        self.states = {"upper": SensorState(), "lower": SensorState()}
        self.world: EpisodeWorld | None = None
        self.rng = np.random.default_rng(0)
        self._sensor_rng = {"upper": self.rng, "lower": self.rng}
        self._noise: F32 | None = None
        self.last_errors = PoseErrors(0.0, 0.0, 0.0, 0.0)

    def begin_episode(self, world: EpisodeWorld, rng: np.random.Generator) -> None:
        self.world = world
        self.rng = rng
        # Each sensor's noise and drift from a stream of its own: a camera that is not
        # captured (nobody reads it) leaves the other's images as they were.
        up, lo = rng.spawn(2)
        self._sensor_rng = {"upper": up, "lower": lo}
        h = self.sim.params.render_height
        w = self.sim.params.render_width
        # A bank of noise at the episode's level, the same on the three channels, cropped at
        # a random offset each frame (one draw per episode, not per frame: a 640 x 480 normal
        # draw costs more than the rest of the frame).
        bank = rng.standard_normal((h + 64, w + 64)).astype(np.float32)
        self._noise = (
            np.repeat((world.noise_std * bank)[:, :, None], 3, axis=2)
            if world.noise_std > 0
            else None
        )
        for name in self.states:
            self.states[name] = SensorState(gain=1.0, wb=world.wb_gain)
        self.last_errors = self.errors()

    def errors(self) -> PoseErrors:
        w = self.world
        bias = w.imu_bias_rad if w is not None else (0.0, 0.0)
        p = self.params
        return draw_errors(self.rng, p.encoder_noise_rad, bias, p.imu_tilt_noise_rad)

    def camera_model(self, lower: bool, err: PoseErrors) -> CameraModel:
        """The camera model the robot would compute now (its estimated pose)."""
        sim = self.sim
        d = sim.data
        c = sim._lower_cam if lower else sim._cam
        rot = np.array(d.cam_xmat[c]).reshape(3, 3) @ _MJCAM_FROM_OPTICAL
        pos = np.array(d.cam_xpos[c])
        head_r = np.array(d.xmat[self._head]).reshape(3, 3)
        neck_r = np.array(d.xmat[self._neck]).reshape(3, 3)
        torso_r = np.array(d.xmat[self._torso]).reshape(3, 3)
        r, p = estimated_camera_world(
            rot,
            pos,
            np.array(d.xpos[self._head]),
            head_r[:, 1],
            np.array(d.xpos[self._neck]),
            neck_r[:, 2],
            np.array(d.xpos[self._torso]),
            torso_r,
            err,
        )
        b = sim.base_pose
        rr, pr = world_to_robot(r, p, b.x, b.y, b.theta)
        k = sim.lower_intrinsics if lower else sim.intrinsics
        return CameraModel(k, Transform3(rr, pr))

    def capture_both(self, lower: bool = True) -> tuple[CameraFrame, CameraFrame | None]:
        """Both cameras now (one draw of the pose errors for the instant); the lower one only
        when `lower` (rendering it costs as much as the upper one)."""
        self.last_errors = self.errors()
        return self.capture(False), (self.capture(True) if lower else None)

    def capture(self, lower: bool, omega: tuple[float, float] | None = None) -> CameraFrame:
        """Render one camera now and deliver it as the NAO would: YUYV, stamped now (its
        exposure), with the estimated camera pose (errors of `last_errors`). `omega`: the
        camera's angular velocity (about its optical x and y, rad/s) instead of the one since
        the previous frame (for single views)."""
        from goalie.representations.sensor import CameraFrame

        sim = self.sim
        p = self.params
        w = self.world
        name: Literal["upper", "lower"] = "lower" if lower else "upper"
        st = self.states[name]
        rng = self._sensor_rng[name]
        rgb = sim.render(lower=lower)
        t = sim.time
        d = sim.data
        c = sim._lower_cam if lower else sim._cam
        rot = np.array(d.cam_xmat[c]).reshape(3, 3) @ _MJCAM_FROM_OPTICAL
        omega_since = (0.0, 0.0)
        if st.last_rot is not None and t > st.last_t:
            # Relative rotation in the camera's own frame over the frame interval.
            rel = st.last_rot.T @ rot
            dt = t - st.last_t
            omega_since = (
                float(rel[2, 1] - rel[1, 2]) / (2 * dt),
                float(rel[0, 2] - rel[2, 0]) / (2 * dt),
            )
        st.last_rot, st.last_t = rot, t
        omega = omega_since if omega is None else (float(omega[0]), float(omega[1]))
        k = sim.lower_intrinsics if lower else sim.intrinsics
        if w is not None:
            readout = p.readout_lower_s if lower else p.readout_upper_s
            # Optics and motion on the 8-bit render, where OpenCV is fastest; they and the gain
            # are linear, so their order does not matter (up to rounding, far below the noise).
            # Slight optical softness (lens, demosaicing) in place of the renderer's
            # anti-aliasing, which the realistic world does without.
            soft = np.asarray(cv2.GaussianBlur(rgb, (3, 3), 0.6), np.uint8)
            soft = skew_and_blur(soft, omega, k.fx, k.fy, readout, w.exposure_s)
            g = st.gain
            gains = (g * st.wb[0], g * st.wb[1], g * st.wb[2], 0.0)
            img = _f32(cv2.multiply(soft, gains, dtype=cv2.CV_32F))
            if self._noise is not None:
                hh, ww = img.shape[:2]
                oy = int(rng.integers(0, self._noise.shape[0] - hh + 1))
                ox = int(rng.integers(0, self._noise.shape[1] - ww + 1))
                cv2.add(img, self._noise[oy : oy + hh, ox : ox + ww], dst=img)
            sample = img[::16, ::16]
            luma = float((sample @ np.array([0.299, 0.587, 0.114], np.float32)).mean()) / 255.0
            # The first frame of an episode starts converged (the camera ran before it).
            rate = 1.0 if st.frames == 0 else p.auto_exposure_rate
            st.gain = auto_exposure(st.gain, luma, p.auto_exposure_target, rate)
            st.frames += 1
            drift = p.white_balance_drift * rng.standard_normal(3)
            st.wb = (
                float(np.clip(st.wb[0] + drift[0], 0.7, 1.3)),
                float(np.clip(st.wb[1] + drift[1], 0.7, 1.3)),
                float(np.clip(st.wb[2] + drift[2], 0.7, 1.3)),
            )
            # The sensor saturates: rounded to 8 bits and clipped to 0..255 in one pass (the
            # negatives first, which the absolute value of that pass would mirror).
            np.maximum(img, 0.0, out=img)
            out = np.asarray(cv2.convertScaleAbs(img), np.uint8)
        else:
            out = np.asarray(rgb, np.uint8)
        err = self.last_errors
        cam = self.camera_model(lower, err)
        return CameraFrame(rgb_to_yuyv(out), cam, t, encoding="yuyv", name=name)
