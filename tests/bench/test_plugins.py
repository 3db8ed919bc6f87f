"""Plug-in policies (`--policy package.module:Class`) and bad names through the CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from goalie.behavior.policies import make_policy
from goalie.behavior.policies.plugin import GuardedPolicy, PolicyLoadError
from tests.behavior.policy_cases import make_inputs

ROOT = Path(__file__).resolve().parents[2]
_MAIN = "import sys; from goalie.cli import main; sys.exit(main(sys.argv[1:]))"


def _bench(*args: str, tmp: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=f"{ROOT / 'src'}{os.pathsep}{ROOT}")
    return subprocess.run(
        # as the `goalie` script does (`-m goalie.cli` would make a second CliError class)
        [sys.executable, "-c", _MAIN, "bench", "shots", "--workers", "1", *args],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
        env=env,
    )


def test_example_policy_through_the_cli(tmp_path):
    out = tmp_path / "r.json"
    p = _bench(
        "--n", "3", "--policy", "stand,examples.my_policy:LastMomentKeeper",
        "--json", str(out), tmp=tmp_path,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    r = json.loads(out.read_text())
    m = r["policies"]["examples.my_policy:LastMomentKeeper"]
    assert m["shots"] == 3 and m["errors"] == 0
    assert "stand" in m["mcnemar_p"]


def test_a_raising_plugin_is_counted_and_the_run_goes_on(tmp_path):
    out = tmp_path / "r.json"
    p = _bench(
        "--n", "2", "--policy", "stand,tests.bench.plugin_cases:Raises",
        "--json", str(out), tmp=tmp_path,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    r = json.loads(out.read_text())
    # every episode in which it was asked (a shot it never sees in play asks nothing)
    errors = r["policies"]["tests.bench.plugin_cases:Raises"]["errors"]
    assert errors >= 1 and r["policies"]["tests.bench.plugin_cases:Raises"]["shots"] == 2
    assert r["policies"]["stand"]["errors"] == 0
    lines = [ln for ln in p.stderr.splitlines() if "tests.bench.plugin_cases:Raises" in ln]
    assert len(lines) == 1 and "boom" in lines[0] and f"{errors} of 2" in lines[0]


@pytest.mark.parametrize(
    ("policy", "words"),
    [
        ("nobody", "unknown defence policy 'nobody'"),
        ("tests.bench.plugin_cases:NoDecide", "does not implement DefencePolicy"),
        ("tests.bench.plugin_cases:NOT_A_CLASS", "is not a class"),
        ("tests.bench.plugin_cases:Missing", "has no 'Missing'"),
        ("no_such_module_x:Policy", "cannot import 'no_such_module_x'"),
        ("tests.bench.plugin_cases:BadInit", "constructing it raised ValueError"),
        ("hulks@own-bodyx", "unknown defence policy"),
        ("stand@own-body", "unknown defence policy"),
    ],
)
def test_bad_policy_is_one_line_naming_it(tmp_path, policy, words):
    p = _bench("--n", "1", "--policy", policy, tmp=tmp_path)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0] and "Traceback" not in p.stderr
    assert policy.split(":")[0] in lines[0]


def test_unknown_suite_is_one_line(tmp_path):
    p = _bench("--n", "1", "--suite", "nowhere", tmp=tmp_path)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "unknown suite 'nowhere'" in lines[0]


def test_guard_turns_exceptions_and_garbage_into_none(settings, field):
    sys.path.insert(0, str(ROOT))
    try:
        for cls, why in (("Raises", "raised RuntimeError"), ("Garbage", "unknown action"),
                         ("ReturnsNone", "not a DefenceDecision")):  # fmt: skip
            pol = make_policy(f"tests.bench.plugin_cases:{cls}", settings, field)
            assert isinstance(pol, GuardedPolicy)
            pol.reset()
            d = pol.decide(make_inputs(settings, field, 1.0, 0.3, -1.5, 0.0))
            assert d.action == "none"
            assert len(pol.episode_errors) == 1 and why in pol.episode_errors[0]
            pol.reset()
            assert pol.episode_errors == []
        with pytest.raises(PolicyLoadError, match=r"expected package\.module:Class"):
            make_policy(":X", settings, field)
    finally:
        sys.path.remove(str(ROOT))
