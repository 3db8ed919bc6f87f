"""The save-rate benchmark end to end: backends agree, outputs exist, the HTML replay runs."""

import json
import shutil

import pytest

from goalie.bench.runner import SettingsSpec
from goalie.bench.shots import run_benchmark, write_outputs


def _key(run):
    return {
        p: [(r.summary.outcome, r.summary.touched, tuple(r.ball_track[-1])) for r in rs]
        for p, rs in run.by_policy.items()
    }


@pytest.fixture(scope="module")
def small_run():
    return run_benchmark(SettingsSpec(), "standard", 6, 5, "features", ["ours", "stand"], workers=1)


def test_same_seed_same_results_on_every_backend(small_run):
    two = run_benchmark(SettingsSpec(), "standard", 6, 5, "features", ["ours", "stand"], workers=2)
    assert _key(two) == _key(small_run)
    assert two.result == small_run.result
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        viaray = run_benchmark(
            SettingsSpec(), "standard", 6, 5, "features", ["ours", "stand"], ray_address="local"
        )
    finally:
        ray.shutdown()
    assert _key(viaray) == _key(small_run)
    assert viaray.result == small_run.result


def test_result_document(small_run):
    r = small_run.result
    assert set(r) == {"suite", "tier", "world", "n", "seed", "policies"}
    assert r["world"] == "clean"
    m = r["policies"]["stand"]
    for k in (
        "shots",
        "on_target",
        "saves",
        "save_rate",
        "save_rate_ci",
        "oracle_ratio",
        "false_dives",
        "false_dive_rate",
        "mean_reaction_s",
    ):
        assert k in m
    assert m["shots"] == 6
    # The keeper that never moves never dives.
    assert m["false_dives"] == 0
    n_goal_baseline = sum(b.summary.outcome == "goal" for b in small_run.baseline)
    assert m["on_target"] == n_goal_baseline


def test_outputs_and_html_replay_in_chromium(small_run, tmp_path):
    html = tmp_path / "report.html"
    files = write_outputs(small_run, tmp_path / "out", html, episode_plots=2)
    for name in ("report.md", "save_rate.png", "heatmap_origin.png", "heatmap_crossing.png"):
        assert (tmp_path / "out" / name).stat().st_size > 500
    assert html in files
    text = html.read_text()
    assert "http://" not in text and "https://" not in text  # self-contained, no network
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.skip("Debian chromium not installed")
    from playwright.sync_api import sync_playwright

    errors: list[str] = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(
            executable_path=chromium,
            args=["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking"],
        )
        page = browser.new_page()
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(html.as_uri())
        page.wait_for_timeout(300)
        f0 = int(page.inner_text("#frame"))
        page.wait_for_timeout(600)
        f1 = int(page.inner_text("#frame"))
        n_options = page.locator("#episode option").count()
        browser.close()
    assert errors == []
    assert f1 != f0  # the replay advances
    assert n_options >= 1
    json.dumps(small_run.result)
