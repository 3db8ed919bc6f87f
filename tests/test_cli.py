import json
import subprocess
import sys

from goalie.cli import main


def _run(*args):
    return subprocess.run(
        [sys.executable, "-m", "goalie.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_bad_set_is_one_line_and_exit_2():
    p = _run("sim", "--shots", "1", "--no-render", "--set", "sim.nope=1")
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "unknown key 'nope'" in lines[0]
    assert "Traceback" not in p.stderr


def test_unknown_option_exit_2():
    p = _run("sim", "--frobnicate")
    assert p.returncode == 2 and "Traceback" not in p.stderr


def test_sim_writes_json(tmp_path):
    out = tmp_path / "s.json"
    rc = main(["sim", "--shots", "3", "--seed", "5", "--no-render", "--json", str(out)])
    assert rc == 0
    d = json.loads(out.read_text())
    assert d["shots"] == 3
    # the benchmark's definitions: saves are kept-out on-target shots; threats add own goals
    assert d["saves"] <= d["on_target"] <= 3
    assert d["threats"] == d["on_target"] + d["own_goals"]
    assert d["save_rate"] == (d["saves"] / d["threats"] if d["threats"] else 0.0)


def test_missing_gl_backend_is_one_line_and_exit_2():
    import os

    env = dict(os.environ, MUJOCO_GL="no-such-backend")
    p = subprocess.run(
        [sys.executable, "-m", "goalie.cli", "sim", "--shots", "1"],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "libosmesa6" in p.stderr
