"""The probe balls of `goalie bench motions` (goalie.bench.blocking): exact distances to the
body's shapes, the table's reading of their grids, and what a seeded dive blocks."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from goalie.bench.blocking import (
    PROBE_SPEEDS_MPS,
    PROBE_TC_S,
    PROBE_Y_M,
    block_reach,
    longest_run,
    run_block_extent,
    sphere_gaps,
)
from goalie.bench.motions import MotionWorld
from goalie.config import Settings
from goalie.motion.reach import load_reach_table

XML = """<mujoco><worldbody>
  <geom name="s" type="sphere" size="0.1" pos="0 0 0"/>
  <geom name="c" type="capsule" size="0.05 0.2" pos="2 0 0" euler="90 0 0"/>
  <geom name="b" type="box" size="0.1 0.2 0.3" pos="-2 0 0" euler="0 0 90"/>
</worldbody></mujoco>"""


def test_sphere_gaps_are_the_exact_distances() -> None:
    m = mujoco.MjModel.from_xml_string(XML)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    r = 0.05
    pts = np.array(
        [
            [0.5, 0.0, 0.0],  # sphere: 0.5 - 0.1 - r
            [2.3, 0.0, 0.0],  # capsule (axis along y after the rotation): 0.3 - 0.05 - r
            [2.0, 0.0, 0.5],  # past the capsule's end (half length 0.2 along y)? no: above
            [2.0, 0.6, 0.0],  # beyond its end cap: 0.6 - 0.2 - 0.05 - r
            [-2.0, 0.5, 0.0],  # box turned 90 deg about z: its x half size 0.1 now along y
            [-2.0, 0.0, 0.0],  # inside the box: negative
        ]
    )
    one = [m.geom(n).id for n in ("s",)]
    assert sphere_gaps(m, d, one, pts[:1], r)[0] == pytest.approx(0.35)
    cap = [m.geom("c").id]
    g = sphere_gaps(m, d, cap, pts[1:4], r)
    assert g == pytest.approx([0.2, 0.4, 0.3])
    box = [m.geom("b").id]
    g = sphere_gaps(m, d, box, pts[4:], r)
    assert g[0] == pytest.approx(0.5 - 0.1 - r)
    assert g[1] < 0.0
    allg = sphere_gaps(m, d, [*one, *cap, *box], pts, r)
    assert allg[0] == pytest.approx(0.35) and allg[3] == pytest.approx(0.3)


def test_longest_run() -> None:
    assert longest_run(np.array([True, True, False, True, True, True, False])) == (3, 6)
    assert longest_run(np.array([False, False])) == (0, 0)
    assert longest_run(np.array([True, True])) == (0, 2)


def _grid(blocked_to_m: float, inner_m: float = 0.0, sides: int = 1) -> np.ndarray:
    g = np.zeros((len(PROBE_TC_S), len(PROBE_Y_M), sides, len(PROBE_SPEEDS_MPS)), dtype=bool)
    inside = (blocked_to_m >= PROBE_Y_M - 1e-9) & (inner_m <= PROBE_Y_M + 1e-9)
    g[:, inside] = True
    return g


def test_block_reach_needs_most_runs_and_every_side() -> None:
    r = 0.05
    # nine runs block to 0.4 m, one only to 0.2 m: 90 % of the runs block to 0.4
    grids = [_grid(0.4)] * 9 + [_grid(0.2)]
    reach, inner = block_reach(grids, r)
    assert reach[0] == pytest.approx(0.4 - r) and inner == 0.0
    # eight of ten: only to 0.2
    reach, _ = block_reach([_grid(0.4)] * 8 + [_grid(0.2)] * 2, r)
    assert reach[0] == pytest.approx(0.2 - r)
    # a symmetric motion whose one side blocks less: that side's reach
    g = _grid(0.45, sides=2)
    g[:, PROBE_Y_M > 0.15, 1, :] = False
    reach, _ = block_reach([g], r)
    assert reach[0] == pytest.approx(0.15 - r)
    # a dive lying beside its feet: the inner edge is kept (ball radius added back)
    late = _grid(0.1)
    late[PROBE_TC_S >= 0.6] = _grid(0.7, inner_m=0.125)[PROBE_TC_S >= 0.6]
    # and a row on the way down that blocks only far out does not set it
    late[PROBE_TC_S == 0.55] = _grid(0.7, inner_m=0.45)[PROBE_TC_S == 0.55]
    reach, inner = block_reach([late], r)
    assert reach[-1] == pytest.approx(0.65) and inner == pytest.approx(0.125 + r)
    assert run_block_extent(late, 0.8, r) == pytest.approx(0.65)
    assert run_block_extent(late, 0.0, r) == pytest.approx(0.05)


def test_a_seeded_dive_blocks_what_the_committed_table_says(settings: Settings) -> None:
    """One seeded dive under physics against the table scripts/reach_tables.py wrote from 100
    runs (the 90 % rule): the table's reach is no more than this run blocks, to a probe step
    and a little run-to-run spread; and the dive meets issue 15's target, a ball 0.6 m out
    (ball radius excluded) blocked at 0.5 s, as a probe ball rolled at the body says."""
    w = MotionWorld(settings)
    run = w.run("dive_left", np.random.default_rng(11))
    assert run.blocks is not None and run.success
    table, _ = load_reach_table("dynamic")
    dive = table["dive_left"]
    r = w.ball_d / 2
    for tc in (0.3, 0.4, 0.5, 0.8, 1.2):
        got = run_block_extent(run.blocks, tc, r)
        assert dive.reach_at(tc) <= got + 0.08, tc
        assert got <= dive.reach_at(tc) + 0.15, tc
    assert run_block_extent(run.blocks, 0.5, r) >= 0.6
    assert run_block_extent(run.blocks, 0.2, r) < 0.2  # still standing then
    assert math.isfinite(run.time_to_ground_s) and run.time_to_ground_s < 0.45
