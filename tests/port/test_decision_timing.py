"""The robot port's estimate of its decision latency and frame period."""

import pytest

from goalie.port.decision_timing import DecisionTiming


def test_latency_is_the_frames_age_plus_the_computation_plus_half_a_pickup():
    t = DecisionTiming(0.012, window=10, quantile=0.8)
    assert t.latency_s(1.0, 1.07) == pytest.approx(0.07 + 0.006)  # no computation seen yet
    for k, compute in enumerate([0.05] * 8 + [0.09, 0.09]):
        exposure = 1.0 + 0.1 * k
        t.cycle_done(exposure, exposure + 0.07, exposure + 0.07 + compute)
    # the 80th percentile of eight 0.05 and two 0.09
    assert t.latency_s(3.0, 3.07) == pytest.approx(0.07 + 0.058 + 0.006)
    assert t.period_s() == pytest.approx(0.1)


def test_a_placement_restarts_the_period_and_old_frames_do_not_count():
    t = DecisionTiming(0.012)
    assert t.period_s() == 0.0
    t.cycle_done(1.0, 1.05, 1.1)
    t.cycle_done(1.2, 1.25, 1.3)
    t.reset_period()
    t.cycle_done(5.0, 5.05, 5.1)  # not 3.8 s after the last
    t.cycle_done(4.9, 4.95, 5.0)  # older than the last: no interval
    assert t.period_s() == pytest.approx(0.2)
    assert t.latency_s(2.0, 1.5) == pytest.approx(0.05 + 0.006)  # a clock behind: age 0


@pytest.mark.parametrize("kwargs", [{"quantile": 1.5}, {"window": 0}, {"pickup_cycle_s": -1.0}])
def test_bad_settings_are_rejected(kwargs):
    args = {"pickup_cycle_s": 0.012, **kwargs}
    with pytest.raises(ValueError):
        DecisionTiming(**args)
