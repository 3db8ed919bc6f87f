"""The closed-loop penalty cover table (behavior/policies/penalty_cover.py) and its use by
`ours` on a penalty kick."""

from __future__ import annotations

import math

import pytest

from goalie.behavior.policies.penalty_cover import (
    CoverRows,
    PenaltyCover,
    cover_probability,
    lead_to_cover,
    load_penalty_cover,
    parse_cover,
)
from goalie.config.loader import ConfigError

DIVE = CoverRows(
    lead_s=(0.3, 0.4, 0.5),
    edges_m=(-0.1, 0.1, 0.3, 0.6),
    p=((1.0, 0.0, 0.0), (1.0, 0.5, 0.2), (1.0, 1.0, 1.0)),
    symmetric=False,
)
PLANT = CoverRows(
    lead_s=(0.3, 0.5), edges_m=(0.0, 0.1, 0.3), p=((1.0, 0.4), (1.0, 0.4)), symmetric=True
)


def _mass(lo: float, hi: float, mu: float, s: float) -> float:
    return 0.5 * (
        math.erf((hi - mu) / (s * math.sqrt(2))) - math.erf((lo - mu) / (s * math.sqrt(2)))
    )


def test_cover_interpolates_the_lead_and_weighs_the_bins():
    # lead 0.45: half way between the 0.4 and 0.5 rows
    assert DIVE.at(0.45, 1) == pytest.approx(0.75)
    assert DIVE.at(0.1, 2) == 0.0 and DIVE.at(9.0, 2) == 1.0  # held beyond the grid
    mu, s = 0.2, 0.1
    want = (
        _mass(-0.1, 0.1, mu, s) * 1.0 + _mass(0.1, 0.3, mu, s) * 0.75 + _mass(0.3, 0.6, mu, s) * 0.6
    )
    assert cover_probability(DIVE, mu, s, 0.45) == pytest.approx(want, abs=1e-9)
    # a sure crossing inside one bin gives that bin's share
    assert cover_probability(DIVE, 0.2, 1e-4, 0.4) == pytest.approx(0.5, abs=1e-6)


def test_symmetric_cover_counts_both_sides():
    left = cover_probability(PLANT, 0.2, 0.01, 0.4)
    right = cover_probability(PLANT, -0.2, 0.01, 0.4)
    assert left == pytest.approx(0.4, abs=1e-6) and right == pytest.approx(left, abs=1e-9)
    # beyond the last edge nothing is kept out
    assert cover_probability(PLANT, 0.5, 0.01, 0.4) == pytest.approx(0.0, abs=1e-6)
    assert cover_probability(PLANT, math.nan, 0.1, 0.4) == 0.0


def test_lead_to_cover_is_the_first_lead_at_half():
    assert lead_to_cover(DIVE, 0.2) == 0.4
    assert lead_to_cover(DIVE, 0.4) == 0.5
    assert lead_to_cover(PLANT, -0.2) == 0.3  # never half: the lead of its best share


def test_rows_for_maps_the_dives_sides():
    pc = PenaltyCover({"dive": DIVE, "plant": PLANT})
    assert pc.rows_for("dive_left") == (DIVE, 1.0)
    assert pc.rows_for("dive_right") == (DIVE, -1.0)
    assert pc.rows_for("plant") == (PLANT, 1.0)
    assert pc.rows_for("sidestep") is None and pc.rows_for("stand") is None


@pytest.mark.parametrize(
    "bad",
    [
        {},
        {"kinds": {"plant": {"lead_s": [0.3], "edges_m": [0, 1], "p": [[1]], "symmetric": 1}}},
        {
            "kinds": {
                "plant": {"lead_s": [0.3, 0.2], "edges_m": [0, 1], "p": [[1], [1]], "symmetric": 1}
            }
        },
        {
            "kinds": {
                "plant": {"lead_s": [0.2, 0.3], "edges_m": [0, 1], "p": [[1], [2]], "symmetric": 1}
            }
        },
        {"kinds": {"plant": {"lead_s": [0.2, 0.3], "edges_m": [0, 1], "p": [[1]], "symmetric": 1}}},
        {"kinds": {"plant": {"lead_s": [0.2, 0.3]}}},
    ],
)
def test_parse_cover_rejects_broken_tables(bad):
    with pytest.raises(ConfigError, match="penalty cover"):
        parse_cover(bad)


def test_the_dynamic_body_ships_a_table_and_the_kinematic_none():
    pc = load_penalty_cover("dynamic")
    assert pc is not None and {"dive", "plant", "stand"} <= set(pc.kinds)
    assert load_penalty_cover("kinematic") is None
    # the measured dive keeps out most balls 0.2-0.4 m to its side with a lead of 0.5 s and
    # few with 0.25 s; a dive away from the ball none of them
    dive = pc.kinds["dive"]
    assert cover_probability(dive, 0.3, 0.02, 0.5) > 0.8
    assert cover_probability(dive, 0.3, 0.02, 0.25) < 0.4
    assert cover_probability(dive, -0.3, 0.02, 0.5) < 0.05


def _penalty_then(pol, settings, field, rolling_mu=None, **shot):
    """`pol` sees a ball rest on the penalty mark (or elsewhere: `rolling_mu` None and
    `shot['elsewhere']`), then rolling with the prediction's fields replaced; the decision."""
    import dataclasses

    from tests.behavior.policy_cases import KEEPER, make_inputs

    elsewhere = shot.pop("elsewhere", False)
    mark = field.penalty_mark(own=True)
    x0, y0 = (2.5, 1.5) if elsewhere else (mark.x - KEEPER.x, mark.y - KEEPER.y)
    rest = make_inputs(settings, field, x0, y0, 0.0, 0.0, time_s=10.0)
    pol.decide(dataclasses.replace(rest, ball=dataclasses.replace(rest.ball, resting=True)))
    roll = make_inputs(settings, field, x0 - 0.07, y0 + 0.02, -2.0, 0.5, time_s=10.0 + 1 / 30)
    return pol.decide(dataclasses.replace(roll, shot=dataclasses.replace(roll.shot, **shot)))


def _ours(settings, field, cover=None, **over):
    import dataclasses

    from goalie.behavior.policies import make_policy
    from goalie.behavior.policies.ours import OursPolicy

    pol = make_policy("ours", settings, field)
    return OursPolicy(dataclasses.replace(pol.params, **over), field, cover)


def test_ours_on_target_odds_lift_a_penalty_kicks_wide_first_estimate(settings, field):
    # p_goal 0.15 on the first rolling cycle of a penalty kick: no threat without a prior;
    # with odds 9 it is 9 x 0.15 / (9 x 0.15 + 0.85) = 0.61, a threat; a kick from elsewhere
    # keeps 0.15.
    low = {"goal_probability": 0.15, "keeper_crossing_y_m": 0.4, "keeper_crossing_std_m": 0.2}
    d = _penalty_then(_ours(settings, field, penalty_on_target_odds=1.0), settings, field, **low)
    assert "no threat" in d.reason, d.reason
    d = _penalty_then(_ours(settings, field, penalty_on_target_odds=9.0), settings, field, **low)
    assert "no threat" not in d.reason, d.reason
    far = _ours(settings, field, penalty_on_target_odds=9.0)
    d = _penalty_then(far, settings, field, elsewhere=True, **low)
    assert not far.penalty_kick and "no threat" in d.reason, d.reason


def test_ours_closed_loop_cover_values_a_penalty_kick_only(settings, field):
    # A table in which the plant keeps out every ball at every lead: on a penalty kick with
    # `penalty_closed_loop` its value is the goal probability (no ground cost on a penalty);
    # off, or on a kick from elsewhere, it is the reach table's.
    everything = CoverRows((0.0, 1.0), (0.0, 0.85), ((1.0,), (1.0,)), symmetric=True)
    pc = PenaltyCover({"plant": everything})
    shot = {"goal_probability": 0.9, "keeper_crossing_y_m": 0.5, "keeper_crossing_std_m": 0.05}
    on = _ours(settings, field, pc, penalty_closed_loop=1.0, penalty_on_target_odds=1.0)
    _penalty_then(on, settings, field, **shot)
    assert on.penalty_kick and on.candidates["plant"] == pytest.approx(0.9, abs=1e-3)
    off = _ours(settings, field, pc, penalty_closed_loop=0.0)
    _penalty_then(off, settings, field, **shot)
    assert off.candidates["plant"] < 0.2
    elsewhere = _ours(settings, field, pc, penalty_closed_loop=1.0)
    _penalty_then(elsewhere, settings, field, elsewhere=True, **shot)
    assert not elsewhere.penalty_kick and elsewhere.candidates["plant"] < 0.2
