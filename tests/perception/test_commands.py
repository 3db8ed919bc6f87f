"""`goalie vision` and `goalie bench vision` end to end (small, rendered inputs only)."""

from __future__ import annotations

import json

import cv2

from goalie.cli import main


def test_goalie_vision_writes_overlay_and_json(tmp_path, random_scenes):
    paths = []
    for i, s in enumerate(random_scenes[:2]):
        p = tmp_path / f"img{i}.png"
        cv2.imwrite(str(p), s.image[:, :, ::-1])
        paths.append(str(p))
    out = tmp_path / "out"
    assert main(["vision", *paths, "--out", str(out), "--head-pitch", "0.3"]) == 0
    for i in range(2):
        ov = cv2.imread(str(out / f"img{i}_overlay.png"))
        assert ov is not None and ov.shape == (480, 640, 3)
        d = json.loads((out / f"img{i}_percepts.json").read_text())
        assert set(d) >= {"balls", "landmarks", "boundary_polygon", "rejected"}


def test_goalie_vision_unreadable_image_exit_2(tmp_path):
    bad = tmp_path / "x.png"
    bad.write_bytes(b"not a png")
    assert main(["vision", str(bad), "--out", str(tmp_path)]) == 2


def test_bench_vision_rendered_json(tmp_path):
    out = tmp_path / "v.json"
    assert main(["bench", "vision", "--frames", "4", "--seed", "3", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    for key in ("ball", "corners", "posts", "field_boundary"):
        assert set(d[key]) >= {"precision", "recall", "median_px", "p95_px", "median_m"}
    assert "type_accuracy" in d["corners"]
    assert d["frames"] == 4


def test_rendered_sessions_perceive_through_vision(settings):
    from goalie.perception.pipeline import VisionPerception
    from goalie.sim.oracle import OraclePerception
    from goalie.sim.session import KeeperSession, load_world
    from goalie.sim.shots import random_shots

    world = load_world(settings)
    session = KeeperSession(world)
    try:
        shot = random_shots(world.field, 1, seed=2)[0]
        r = session.run(shot, render=True)
        assert isinstance(session.agent.perception, VisionPerception)
        assert r.frames_rendered > 0
        # The pipeline processed the frames. Only a dive may point the camera at the black
        # sky above the hall (counted as image_black); nothing else is a bad image.
        bad = {k: v for k, v in session.vision.rejected.items() if k.startswith("image_")}
        assert set(bad) <= {"image_black"}
        dives = [t for t, m in r.motions if m.startswith("dive")]
        end_s = r.ball_track[-1][0]
        frames_after_dive = (end_s - dives[0]) * 30.0 + 1 if dives else 0.0
        assert sum(bad.values()) <= frames_after_dive
        session.run(shot, render=False)
        assert isinstance(session.agent.perception, OraclePerception)
    finally:
        session.close()


def test_agent_perception_oracle_keeps_the_oracle_on_rendered_frames():
    from goalie.config import Settings
    from goalie.sim.oracle import OraclePerception
    from goalie.sim.session import KeeperSession, load_world
    from goalie.sim.shots import random_shots

    s = Settings()
    s.add_override('agent.perception="oracle"')
    world = load_world(s)
    session = KeeperSession(world)
    try:
        shot = random_shots(world.field, 1, seed=2)[0]
        r = session.run(shot, render=True)
        assert isinstance(session.agent.perception, OraclePerception)
        assert r.frames_rendered > 0 and session.vision is None
    finally:
        session.close()


def test_goalie_vision_truncated_image_and_missing_model_exit_2(
    tmp_path, random_scenes, capsys, monkeypatch
):
    ok, data = cv2.imencode(".png", random_scenes[0].image[:, :, ::-1])
    assert ok
    cut = tmp_path / "cut.png"
    cut.write_bytes(data.tobytes()[: len(data) // 3])
    assert main(["vision", str(cut), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cut.png" in err[0]
    # The cnn detector with its model file gone: one line naming it, exit 2.
    from goalie.perception import ball_cnn

    monkeypatch.setattr(ball_cnn, "load", lambda path=None: ball_cnn.BallCnn(tmp_path / "m.onnx"))
    good = tmp_path / "good.png"
    cv2.imwrite(str(good), random_scenes[0].image[:, :, ::-1])
    args = ["vision", str(good), "--out", str(tmp_path), "--set", 'vision.ball_detector="cnn"']
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "m.onnx" in err[0]


def test_bench_vision_lower_frames_json(tmp_path):
    out = tmp_path / "v.json"
    args = ["bench", "vision", "--frames", "2", "--lower-frames", "3", "--seed", "3"]
    assert main([*args, "--set", 'vision.ball_detector="cnn"', "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["lower_frames"] == 3 and d["frames"] == 2
    assert set(d["ball_lower"]) >= {"precision", "recall", "tp", "fn"}
