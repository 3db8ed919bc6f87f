"""`goalie tune`: search ranges, bad input, failed trials, seeds kept apart, the TOML it writes."""

from __future__ import annotations

import tomllib

import pytest

from goalie.bench import tune as T
from goalie.bench.metrics import EpisodeSummary
from goalie.bench.runner import SettingsSpec
from goalie.config import Settings
from goalie.sim.session import load_world

pytest.importorskip("optuna")


def test_ranges_inside_the_valid_range_pass():
    r = T.parse_ranges(["early_s=0.05:0.2"])
    assert r["early_s"] == (0.05, 0.2)
    assert set(T.SEARCH_SPACE) <= set(r)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("early_s=0.2:0.2", "empty"),
        ("early_s=0.3:0.1", "empty"),
        ("early_s=0:5", "outside its valid range"),
        ("info_shrink=-1:0.5", "outside its valid range"),
        ("nope=0:1", "unknown parameter 'nope'"),
        ("early_s", "NAME=LO:HI"),
        ("early_s=a:b", "numbers"),
    ],
)
def test_bad_ranges_are_one_clear_error(text, message):
    with pytest.raises(T.TuneError, match=message):
        T.parse_ranges([text])


def test_seed_ranges_are_disjoint():
    assert T.REPORT_SEEDS.stop <= T.TUNING_SEEDS.start
    assert T.DEFAULT_TUNING_SEED in T.TUNING_SEEDS


def _fake(task: T.TrialTask) -> T.TrialResult:
    """No simulation: saves grow with min_gain; a trial with a large early_s raises."""
    p = dict(task.params)
    if p["early_s"] > 0.15:
        raise RuntimeError("boom")
    saves = round(p["min_gain"] * 10 * len(task.shots))
    out = [
        EpisodeSummary(i, "ours", "save" if i < saves else "goal", False, 1.0, ())
        for i in range(len(task.shots))
    ]
    return T.TrialResult(task.number, out)


def test_failed_trials_are_counted_and_the_search_goes_on():
    res = T.tune(SettingsSpec(), "penalty", 8, 3, evaluate=_fake)
    r = res.report
    assert len(r["trials"]) == 8
    failed = [t for t in r["trials"] if t["state"] == "failed"]
    assert r["failed"] == len(failed) and failed, "some trials raise by construction"
    assert all(t["error"] == "RuntimeError: boom" for t in failed)
    done = [t for t in r["trials"] if t["state"] == "complete"]
    assert r["best"]["score"] == max(t["score"] for t in done)
    assert res.params["min_gain"] == r["best"]["params"]["min_gain"]
    assert r["tuning_seed"] in T.TUNING_SEEDS and r["report_seeds"] == [0, 1000]


def test_budget_zero_and_report_seeds_are_refused():
    with pytest.raises(T.TuneError, match="budget"):
        T.tune(SettingsSpec(), "penalty", 0, 3, evaluate=_fake)
    with pytest.raises(T.TuneError, match="tuning seed 7 outside"):
        T.tune(SettingsSpec(), "penalty", 2, 3, seed=7, evaluate=_fake)


def test_a_suite_with_no_on_target_shot_is_refused():
    with pytest.raises(T.TuneError, match="no on-target shot"):
        T.tune(SettingsSpec(), "no-threat", 2, 4, evaluate=_fake)


def test_the_written_toml_loads_as_the_policy_parameters(tmp_path):
    from goalie.behavior.policies.ours import OursParams
    from goalie.config.loader import parse_dataclass

    res = T.tune(SettingsSpec(), "penalty", 3, 3, evaluate=_fake)
    files = T.write_toml(res, tmp_path / "tuned.toml")
    data = tomllib.loads(files[0].read_text())
    p = parse_dataclass(OursParams, data, "tuned.toml")
    assert p.min_gain == pytest.approx(res.report["best"]["params"]["min_gain"])
    assert "tuning seed 1000000" in files[0].read_text()
    assert files[1].name == "tuned.report.json"


def test_one_real_trial_runs_the_keeper():
    shots = tuple(T.make_suite("penalty", load_world(Settings()).field, 2, 1_000_000, 0.3))
    r = T.run_trial(T.TrialTask(0, SettingsSpec(), (("min_gain", 0.05),), shots))
    assert r.error is None and len(r.summaries) == 2
    assert all(s.outcome in ("goal", "save", "miss", "timeout") for s in r.summaries)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--budget", "0"), "budget"),
        (("--param", "early_s=0.3:0.1"), "empty"),
        (("--param", "early_s=0:5"), "outside"),
        (("--suite", "no-threat", "--n", "4", "--budget", "1", "--workers", "1"), "no on-target"),
        (("--policy", "hulks"), "'ours' only"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(args, message, tmp_path, capsys):
    from goalie.cli import main

    assert main(["tune", *args, "--out", str(tmp_path / "t.toml")]) == 2
    err = capsys.readouterr().err
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("goalie: error")]
    assert len(lines) == 1 and message in lines[0], err
    assert not (tmp_path / "t.toml").exists()


def test_trials_run_as_ray_tasks():
    ray = pytest.importorskip("ray")
    import sys

    # The fake evaluator lives in this test module, which Ray's workers cannot import.
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    from goalie.bench.ray_local import init_local_ray, node_addresses

    init_local_ray(2)  # loopback only, as every local run
    try:
        assert node_addresses() == ["127.0.0.1"]
        via_ray = T.tune(SettingsSpec(), "penalty", 4, 3, ray_address="local", evaluate=_fake)
    finally:
        ray.shutdown()
    inline = T.tune(SettingsSpec(), "penalty", 4, 3, evaluate=_fake)
    strip = [{k: v for k, v in t.items() if k != "wall_s"} for t in via_ray.report["trials"]]
    assert strip == [{k: v for k, v in t.items() if k != "wall_s"} for t in inline.report["trials"]]


def test_the_penalty_space_holds_only_penalty_parameters(capsys, tmp_path):
    from goalie.cli import main

    assert all(k.startswith("penalty_") for k in T.parse_ranges([], T.PENALTY_SPACE))
    assert main(["tune", "--space", "nope", "--out", str(tmp_path / "t.toml")]) == 2
    assert "unknown --space 'nope'" in capsys.readouterr().err


def test_lookahead_steps_are_searched_as_whole_numbers(tmp_path):
    # A fractional look-ahead would fail every trial (OursParams refuses it); the search
    # proposes whole numbers only, and the written file loads as the policy's parameters.
    from goalie.behavior.policies.ours import OursParams
    from goalie.config.loader import parse_dataclass

    space = {"penalty_lookahead_steps": (1.0, 5.0), "early_s": (0.0, 0.1), "min_gain": (0.0, 0.2)}
    res = T.tune(SettingsSpec(), "penalty", 6, 3, space=space, evaluate=_fake)
    steps = [t["params"]["penalty_lookahead_steps"] for t in res.report["trials"]]
    assert len(steps) == 6 and all(s == round(s) and 1 <= s <= 5 for s in steps), steps
    files = T.write_toml(res, tmp_path / "tuned.toml")
    p = parse_dataclass(OursParams, tomllib.loads(files[0].read_text()), "tuned.toml")
    assert p.penalty_lookahead_steps == round(p.penalty_lookahead_steps)


def test_every_whole_number_parameter_is_searched_as_one(tmp_path):
    # The penalty space's switches and counts (the truncated prior, the time nodes) come out
    # of the search as whole numbers, which OursParams requires.
    space = {
        "penalty_prior_truncate": (0.0, 1.0),
        "penalty_time_nodes": (3.0, 11.0),
        "early_s": (0.0, 0.1),
        "min_gain": (0.0, 0.2),
    }
    res = T.tune(SettingsSpec(), "penalty", 6, 3, space=space, evaluate=_fake)
    for t in res.report["trials"]:
        for k in ("penalty_prior_truncate", "penalty_time_nodes"):
            assert t["params"][k] == round(t["params"][k]), t
    assert {t["params"]["penalty_prior_truncate"] for t in res.report["trials"]} <= {0.0, 1.0}


def test_a_search_connects_to_ray_once_and_shuts_it_down(monkeypatch):
    # Two batches of two trials on one local cluster (each batch used to start and stop its
    # own, with its workers' keeper sessions); none is left running after the search.
    ray = pytest.importorskip("ray")
    import sys

    from goalie.bench import ray_local

    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    started = []
    real = ray_local.init_local_ray

    def counting(num_cpus, env_vars=None):
        started.append(num_cpus)
        return real(num_cpus, env_vars)

    monkeypatch.setattr(ray_local, "init_local_ray", counting)
    assert not ray.is_initialized()
    res = T.tune(SettingsSpec(), "penalty", 4, 3, workers=2, ray_address="local", evaluate=_fake)
    assert len(res.report["trials"]) == 4
    assert started == [2]
    assert not ray.is_initialized()
