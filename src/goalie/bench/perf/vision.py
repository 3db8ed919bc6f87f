"""`vision_ms`: the keeper's whole vision on one rendered 640x480 upper frame and, when the
pipeline reads it (`vision.ball_detector = "cnn"`), the 320x240 lower frame of the same moment
(the ball searched in each; median over repeats and a few views); `vision_upper_ms`: the upper
frame alone; `vision_posefree_ms`: the pipeline with the pose-free ball search (all sizes, as on
image files) on the upper frame; beside `cvtcolor_ms`, one cv2.cvtColor RGB->HSV pass over the
upper frame (the floor any colour-based pipeline pays), measured in the same loop. OpenCV runs
single-threaded while measuring; all figures are the thread's CPU time (`time.thread_time`),
not wall time (a shared machine's waits for a core inflate wall time). `vision_stage_*_ms`:
the mean time per frame of each stage of `vision_ms` (field boundary, balls, posts, IPM image,
corners; the lower camera's field boundary and balls), to set beside `cvtcolor_ms`; one frame
is processed before any is timed. `vision_lower_field_reused`: the fraction of the frames whose
lower-camera field boundary the upper camera's made unnecessary."""

from __future__ import annotations

import statistics
import time

import numpy as np

from goalie.config import Settings

_clock = time.thread_time


def measure(settings: Settings) -> dict[str, float]:
    import cv2

    from goalie.geometry.frames import Pose2D
    from goalie.perception.pipeline import StageTimes, VisionPerception
    from goalie.representations.sensor import CameraFrame, JointAngles, SensorFrame
    from goalie.sim.ground_truth import posture_with_head, random_keeper_view
    from goalie.sim.session import KeeperSession, load_world

    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)  # one core, as the target says
    world = load_world(settings)
    session = KeeperSession(world)
    sim = session.sim
    vp = VisionPerception.from_settings(settings, world.field)
    rng = np.random.default_rng(5)
    posture = session.agent.initial_posture()
    both: list[float] = []
    upper: list[float] = []
    posefree: list[float] = []
    cvt: list[float] = []
    stages = StageTimes()
    try:
        for _ in range(8):
            pose, ball, yaw, pitch = random_keeper_view(world.field, rng)
            sim.reset(ball, pose, posture_with_head(posture, yaw, pitch))
            sim.step(30)
            image = sim.render()
            cam = sim.camera_model()
            lower = sim.render(lower=True)
            lcam = sim.camera_model(lower=True)
            frame = SensorFrame(
                time_s=0.0,
                joints=JointAngles(yaw, pitch),
                camera=CameraFrame(image, cam, 0.0),
                camera_model=cam,
                odometry=Pose2D(0.0, 0.0, 0.0),
                fallen=False,
                lower_camera=CameraFrame(lower, lcam, 0.0, name="lower"),
            )
            if not both:
                # One frame first: the compiled kernels load from their cache on first call.
                vp.step(frame)
                vp.process(image, cam, 0.0)
            for _ in range(6):
                vp.pose_free = False
                vp.stage_times = stages
                t0 = _clock()
                vp.step(frame)
                both.append(_clock() - t0)
                vp.stage_times = None
                t0 = _clock()
                vp.process(image, cam, 0.0)
                upper.append(_clock() - t0)
                if vp.cnn is not None:
                    vp.pose_free = True
                    t0 = _clock()
                    vp.process(image, cam, 0.0)
                    posefree.append(_clock() - t0)
                t0 = _clock()
                cv2.cvtColor(image, cv2.COLOR_RGB2HSV)
                cvt.append(_clock() - t0)
    finally:
        vp.pose_free = False
        vp.stage_times = None
        session.close()
        cv2.setNumThreads(threads)
    floor = statistics.median(cvt)
    out = {
        "vision_ms": 1e3 * statistics.median(both),
        "vision_upper_ms": 1e3 * statistics.median(upper),
        "cvtcolor_ms": 1e3 * floor,
        "vision_over_cvtcolor": statistics.median(both) / floor,
    }
    if vp.reads_lower_camera:
        out["vision_lower_field_reused"] = vp.lower_field_reused / max(1, len(both) + 1)
    for stage, seconds in stages.seconds.items():
        # Mean over the frames of `vision_ms` (a stage some frames skip counts 0 there).
        out[f"vision_stage_{stage}_ms"] = 1e3 * seconds / len(both)
    if posefree:
        out["vision_posefree_ms"] = 1e3 * statistics.median(posefree)
        out["vision_posefree_over_cvtcolor"] = statistics.median(posefree) / floor
    return out
