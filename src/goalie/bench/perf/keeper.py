"""`keeper_step_us`, `motion_tick_us`: one keeper behaviour step (state machine, policy 'ours')
on a synthetic shot, and one motion-engine tick through a dive (median, microseconds)."""

from __future__ import annotations

import math
import statistics
import time

from goalie.config import Settings


def measure(settings: Settings) -> dict[str, float]:
    from goalie.behavior.keeper import Keeper, KeeperInputs, KeeperParams
    from goalie.behavior.policies import make_policy
    from goalie.geometry.field import FieldDimensions, FieldGeometry
    from goalie.geometry.frames import Pose2D, RobotXY
    from goalie.geometry.kinematics import NaoDimensions
    from goalie.modeling.shot_prediction import ShotPredictionParams, ShotPredictor
    from goalie.motion.engine import MotionEngine, MotionParams
    from goalie.motion.reach import load_motion_reaches
    from goalie.representations.behavior import HeadRequest, MotionRequest
    from goalie.representations.modeling import BallModel, RobotPoseEstimate
    from goalie.representations.motion import MotionStatus
    from goalie.representations.perception import Percepts

    field = FieldGeometry(settings.load(FieldDimensions, "field"))
    nao = settings.load(NaoDimensions, "robot")
    kp = settings.load(KeeperParams, Keeper.NAME)
    keeper = Keeper(kp, field, nao, make_policy("ours", settings, field))
    pred = ShotPredictor(settings.load(ShotPredictionParams, ShotPredictor.NAME), field)
    reaches = load_motion_reaches(settings)
    me = Pose2D(-4.15, 0.0, 0.0)
    pose = RobotPoseEstimate(me, ((1e-3, 0, 0), (0, 1e-3, 0), (0, 0, 1e-3)), True)
    cov = tuple(tuple(0.01 if i == j else 0.0 for j in range(4)) for i in range(4))
    stand = MotionStatus("stand", 1.0, True, False)
    times = []
    for k in range(600):
        t = k / 30.0
        x = 3.0 - 1.5 * (t % 2.0)
        rel = RobotXY(x, 0.2 + 0.05 * math.sin(k))
        ball = BallModel(rel, (-1.5, 0.0), cov, me.to_field(rel), (-1.5, 0.0), t, True)
        inp = KeeperInputs(
            t, ball, pose, pred.step(ball, pose), Percepts(t), stand, motions=reaches
        )
        t0 = time.perf_counter()
        keeper.step(inp)
        times.append(time.perf_counter() - t0)
    eng = MotionEngine(settings.load(MotionParams, MotionEngine.NAME), nao)
    ticks = []
    for k in range(600):
        eng.set_request(MotionRequest("dive_left" if k < 300 else "get_up"), HeadRequest(0, 0.3))
        t0 = time.perf_counter()
        eng.tick(1 / 150)
        ticks.append(time.perf_counter() - t0)
    return {
        "keeper_step_us": 1e6 * statistics.median(times),
        "motion_tick_us": 1e6 * statistics.median(ticks),
    }
