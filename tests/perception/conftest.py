"""Rendered frames with exact ground truth, shared by the perception tests."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from goalie.geometry.camera import CameraModel
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.perception.pipeline import VisionPerception
from goalie.sim.ground_truth import (
    FrameTruth,
    frame_truth,
    posture_with_head,
    random_keeper_view,
)
from goalie.sim.session import KeeperSession, camera_rig_world


@dataclass
class Scene:
    image: np.ndarray
    camera: CameraModel
    truth: FrameTruth
    pose: Pose2D


class Renderer:
    def __init__(self, settings):
        self.world = camera_rig_world(settings)  # frames at exactly the drawn poses
        self.session = KeeperSession(self.world)
        self.posture = self.session.agent.initial_posture()

    def scene(self, pose: Pose2D, ball: FieldXY, yaw: float, pitch: float) -> Scene:
        sim = self.session.sim
        sim.reset(ball, pose, posture_with_head(self.posture, yaw, pitch))
        sim.step(30)
        img = sim.render()
        cam = sim.camera_model()
        truth = frame_truth(self.world.field, cam, sim.base_pose, tuple(sim.ball_position()))
        return Scene(img, cam, truth, sim.base_pose)


@pytest.fixture(scope="package")
def renderer(settings):
    r = Renderer(settings)
    yield r
    r.session.close()


@pytest.fixture(scope="package")
def random_scenes(renderer):
    """40 random keeper views in the own half (seed 123)."""
    rng = np.random.default_rng(123)
    out = []
    for _ in range(40):
        pose, ball, yaw, pitch = random_keeper_view(renderer.world.field, rng)
        out.append(renderer.scene(pose, ball, yaw, pitch))
    return out


@pytest.fixture(scope="package")
def vision(settings, field):
    return VisionPerception.from_settings(settings, field)
