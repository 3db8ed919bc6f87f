"""`goalie bench prediction`: the figures exist, are plausible and repeat with the seed."""

from __future__ import annotations

import json
import math

from goalie.bench.prediction import run_prediction_bench
from goalie.cli import main


def test_bench_prediction_figures_and_determinism(settings):
    a = run_prediction_bench(settings, 3, 7)
    b = run_prediction_bench(settings, 3, 7)
    assert a == b
    f, t = a["filter"], a["thesis"]
    assert isinstance(f, dict) and isinstance(t, dict)
    for d in (f, t):
        for k in ("crossing_err_m_1s", "crossing_err_m_0_5s", "time_err_s_median"):
            assert k in d
    assert f["state_dim"] == 4
    assert math.isfinite(f["nees_mean"]) and f["nees_mean"] > 0
    assert f["crossing_err_m_0_5s"] < 0.15
    assert 1 <= a["reacquire_frames"] <= 5


def test_cli_bench_prediction_writes_json(tmp_path, capsys):
    out = tmp_path / "p.json"
    assert main(["bench", "prediction", "--n", "1", "--seed", "3", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert {"filter", "thesis", "reacquire_frames"} <= set(data)


def test_cli_bench_prediction_bad_n(capsys):
    assert main(["bench", "prediction", "--n", "0"]) == 2
    assert "--n" in capsys.readouterr().err
