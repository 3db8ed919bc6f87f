"""The save-rate benchmark end to end: backends agree, outputs exist, the HTML replay runs."""

import json
import shutil
import sys
import threading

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
    from goalie.bench.ray_local import init_local_ray, node_addresses

    init_local_ray(2)
    try:
        # The local cluster stays on loopback (not the machine's interface address).
        assert node_addresses() == ["127.0.0.1"]
        assert ray.get_runtime_context().gcs_address.startswith("127.0.0.1:")
        viaray = run_benchmark(
            SettingsSpec(), "standard", 6, 5, "features", ["ours", "stand"], ray_address="local"
        )
    finally:
        ray.shutdown()
    assert _key(viaray) == _key(small_run)
    assert viaray.result == small_run.result


def test_result_document(small_run):
    r = small_run.result
    assert set(r) == {
        "suite",
        "tier",
        "world",
        "body",
        "decision_latency_s",
        "overrides",
        "profiles",
        "n",
        "seed",
        "bound",
        "significance",
        "on_target",
        "policies",
    }
    assert r["world"] == "clean" and r["body"] == "dynamic"
    assert r["decision_latency_s"] == 0.04 and r["overrides"] == []
    assert r["bound"] is None and r["significance"] == 0.01
    assert set(r["policies"]["ours"]["mcnemar_p"]) == {"stand"}
    pol = r["policies"]
    assert pol["ours"]["mcnemar_p"]["stand"] == pol["stand"]["mcnemar_p"]["ours"]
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
    assert m["on_target"] == n_goal_baseline == sum(r["on_target"])
    # Per-shot outcomes, by shot index, agree with the episodes and the counts.
    for p, rs in small_run.by_policy.items():
        outs = r["policies"][p]["outcomes"]
        assert outs == [e.summary.outcome for e in sorted(rs, key=lambda e: e.summary.index)]
        kept = sum(t and o in ("save", "miss") for o, t in zip(outs, r["on_target"], strict=True))
        assert kept == r["policies"][p]["saves"]


def test_bench_pair_compares_two_files_on_the_same_shots(small_run, tmp_path, capsys):
    from goalie.cli import main

    a = tmp_path / "a.json"
    a.write_text(json.dumps(small_run.result))
    assert (
        main(["bench", "pair", f"{a}:ours", f"{a}:stand", "--json", str(tmp_path / "c.json")]) == 0
    )
    c = json.loads((tmp_path / "c.json").read_text())
    pol = small_run.result["policies"]
    assert c["a"]["saves"] == pol["ours"]["saves"] and c["b"]["saves"] == pol["stand"]["saves"]
    assert c["mcnemar_p"] == pytest.approx(pol["ours"]["mcnemar_p"]["stand"])
    assert "McNemar p" in capsys.readouterr().out
    other = dict(small_run.result, seed=6)
    b = tmp_path / "b.json"
    b.write_text(json.dumps(other))
    assert main(["bench", "pair", str(a), str(b)]) == 2
    assert "different shots: seed 5 vs 6" in capsys.readouterr().err
    old = {k: v for k, v in small_run.result.items() if k != "on_target"}
    b.write_text(json.dumps(old))
    assert main(["bench", "pair", str(a), str(b)]) == 2
    assert "no per-shot outcomes" in capsys.readouterr().err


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
        tables = page.locator("table")
        first_rows = tables.nth(0).locator("tr")
        head = [c.strip() for c in first_rows.nth(0).locator("th").all_inner_texts()]
        body = [
            [c.strip() for c in first_rows.nth(i).locator("td").all_inner_texts()]
            for i in range(1, first_rows.count())
        ]
        paired = tables.nth(1).locator("tr").nth(1).locator("td").all_inner_texts()
        browser.close()
    assert errors == []
    assert f1 != f0  # the replay advances
    assert n_options >= 1
    # The page's table is the Markdown report's, column for column (one definition).
    md = (tmp_path / "out" / "report.md").read_text().splitlines()
    md_rows = [[c.strip() for c in ln.strip("|").split("|")] for ln in md if ln.startswith("| ")]
    assert head == md_rows[0]
    assert "threats" in head and "timeouts" in head and "wrong side" in head
    assert body == md_rows[1:3]  # ours, stand
    p = small_run.result["policies"]["ours"]["mcnemar_p"]["stand"]
    assert paired[1].strip().lstrip("+−=").replace("*", "") == f"{p:.2g}"
    json.dumps(small_run.result)


def test_sim_summary_is_the_benchmarks_definition(small_run):
    """`goalie sim` (session.summarize) and `bench shots` score the same episodes alike."""
    from goalie.bench.suites import make_suite
    from goalie.sim.session import baseline_outcomes, load_world, run_shots, summarize

    world = load_world(SettingsSpec().build())
    shots = make_suite("standard", world.field, 6, 5, world.sim_params.ball_deceleration_m_s2)
    world = load_world(SettingsSpec().build(['agent.policy="ours"']))
    s = summarize(run_shots(world, shots, render=False), baseline_outcomes(world, shots))
    m = small_run.result["policies"]["ours"]
    for k in ("shots", "on_target", "threats", "saves", "goals", "own_goals", "timeouts"):
        assert s[k] == m[k], k
    assert s["save_rate"] == m["save_rate"]


def test_spawned_workers_give_the_same_results(small_run, monkeypatch):
    # the fallback where forking is not safe (pixels, another thread in the parent)
    from goalie.bench import runner

    monkeypatch.setattr(runner, "_can_fork", lambda tasks: False)
    two = run_benchmark(SettingsSpec(), "standard", 6, 5, "features", ["ours", "stand"], workers=2)
    assert _key(two) == _key(small_run)


def test_messages_hold_every_task_once_no_keeper_last():
    from goalie.bench.runner import EpisodeTask, _can_fork, _chunks
    from goalie.sim.shots import ShotSpec

    shot = ShotSpec.__new__(ShotSpec)  # the chunks never look at the shot
    tasks = [EpisodeTask(SettingsSpec(), None, "features", shot, i) for i in range(300)]
    tasks += [EpisodeTask(SettingsSpec(), "ours", "features", shot, i) for i in range(300)]
    msgs = _chunks(tasks, 2)
    flat = [i for m in msgs for i, _ in m]
    assert sorted(flat) == list(range(600))
    assert [tasks[i].policy for i in flat[:300]] == ["ours"] * 300  # keepers first
    assert max(len(m) for m in msgs) == 4  # 600 tasks on 2 workers: 4 a message
    assert [len(m) for m in msgs[-4:]] == [1, 1, 1, 1]  # the end one by one
    assert _can_fork(tasks[:2]) == (sys.platform == "linux" and threading.active_count() == 1)
    pixels = [EpisodeTask(SettingsSpec(), "ours", "pixels", shot, 0)]
    assert not _can_fork(pixels)
