"""The lower head camera's image (the simulator renders only the upper one on this branch):
an offscreen renderer of the lower camera's size, kept per simulator, for the lower-camera
training frames, `goalie bench vision --lower` and the tests."""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

from goalie.geometry.frames import FieldXY, Pose2D
from goalie.representations.motion import BodyCommand
from goalie.sim.ground_truth import RenderedView, frame_truth, posture_with_head
from goalie.sim.simulator import Simulator

_RENDERERS: dict[int, tuple[Simulator, mujoco.Renderer]] = {}


def render_lower(sim: Simulator) -> NDArray[np.uint8]:
    """The lower camera's image, RGB uint8 (lower height, lower width, 3)."""
    key = id(sim)
    hit = _RENDERERS.get(key)
    if hit is None or hit[0] is not sim:
        k = sim.lower_intrinsics
        hit = (sim, mujoco.Renderer(sim.model, k.height, k.width))
        _RENDERERS[key] = hit
    renderer = hit[1]
    renderer.update_scene(sim.data, camera=sim.model.camera("lower_cam").id)
    return np.asarray(renderer.render()).copy()


def close_lower(sim: Simulator) -> None:
    """Free the lower camera's renderer of `sim`."""
    hit = _RENDERERS.pop(id(sim), None)
    if hit is not None:
        hit[1].close()


def random_lower_view(
    sim: Simulator, posture: BodyCommand, rng: np.random.Generator, settle_steps: int = 30
) -> RenderedView:
    """A random keeper pose in the own half with the ball 0.1 to 1.3 m in front of its feet
    and the head turned and pitched down at random (the lower camera, tilted 39.7 deg, sees
    the ground from about 0.25 to 1.35 m at pitch 0 and 0.1 to 0.6 m at 0.3 rad); the lower
    camera's image and its truth."""
    hl, hw = sim.field.half_length, sim.field.half_width
    x = rng.uniform(-hl + 0.3, -1.0)
    y = rng.uniform(-hw + 0.5, hw - 0.5)
    th = rng.uniform(-math.pi, math.pi)
    yaw = rng.uniform(-0.6, 0.6)
    pitch = rng.uniform(0.0, 0.5)
    d = rng.uniform(0.1, 1.3)
    a = th + yaw + rng.uniform(-0.35, 0.35)
    ball = FieldXY(x + d * math.cos(a), y + d * math.sin(a))
    pose = Pose2D(x, y, th)
    sim.reset(ball, pose, posture_with_head(posture, yaw, pitch))
    sim.step(settle_steps)
    img = render_lower(sim)
    cam = sim.camera_model(lower=True)
    truth = frame_truth(sim.field, cam, sim.base_pose, tuple(sim.ball_position()))
    return RenderedView(img, cam, pose, truth)
