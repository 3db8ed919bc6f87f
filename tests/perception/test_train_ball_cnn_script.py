"""scripts/train_ball_cnn.py: how candidate spots become samples (the training itself needs
PyTorch and the frame cache, and is run by hand: docs/benchmark.md, the learned detector)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from tests.scripts import load_script


@pytest.fixture(scope="module")
def tb():
    return load_script("train_ball_cnn")


class ConstantMiner:
    """A stand-in for the mining model: the same p(ball) for every patch."""

    def __init__(self, p: float) -> None:
        self.p = p
        self.calls = 0

    def predict(self, patches: np.ndarray) -> SimpleNamespace:
        self.calls += 1
        return SimpleNamespace(p_ball=np.full(len(patches), self.p, np.float32))


SPOTS = [(40.0, 40.0, 5.0), (100.0, 60.0, 6.0), (70.0, 90.0, 4.0)]


def _label(tb, miner, src: int, neg_keep: float, balls=()):
    s = tb.Samples(miner, hard_copies=3)
    img = np.full((120, 160, 3), 90, np.uint8)
    rng = np.random.default_rng(0)
    tb.label_spots(s, img, list(SPOTS), list(balls), [], [], src, rng, neg_keep, 0)
    return s


def test_hard_negatives_are_kept_before_thinning(tb):
    # Every background spot is thinned away (neg_keep 0) unless the mining model takes it for
    # a ball: then it is kept and added again hard_copies times.
    s = _label(tb, ConstantMiner(0.9), 0, 0.0)
    assert len(s.y) == len(SPOTS) * (1 + 3)
    assert set(s.y) == {0}
    assert all(s.hard)
    assert s.n_hard == len(SPOTS)


def test_easy_negatives_are_thinned_and_validation_is_not_mined(tb):
    assert len(_label(tb, ConstantMiner(0.1), 0, 0.0).y) == 0
    # The validation split is never mined: its samples are what the detector is judged on.
    miner = ConstantMiner(0.9)
    s = _label(tb, miner, tb.VAL, 0.0)
    assert len(s.y) == 0 and miner.calls == 0
    assert len(_label(tb, None, 0, 1.0).y) == len(SPOTS)


def test_a_spot_on_a_ball_is_a_ball_not_a_hard_negative(tb):
    # The first spot sits on a ball of radius 5: a ball sample with its regression target,
    # never mined however the model scores it.
    s = _label(tb, ConstantMiner(0.9), 0, 0.0, balls=[(36.0, 36.0, 46.0, 46.0)])
    assert s.y[0] == 1
    assert s.reg[0] == pytest.approx((0.2, 0.2, 0.0))
    assert s.y.count(1) == 1
    assert s.y.count(0) == 2 * (1 + 3)


def test_sources_of_the_validation_split(tb):
    assert tb.SOURCES[tb.CLEAN] == "clean_upper" and tb.SOURCES[tb.CLEAN + 1] == "clean_lower"
    assert len(tb.SOURCES) < tb.VAL


def test_several_mining_models_count_the_most_fooled(tb):
    both = tb.MaxMiner([ConstantMiner(0.1), ConstantMiner(0.8)])
    patches = np.zeros((3, 32, 32, 3), np.uint8)
    assert both.predict(patches).p_ball == pytest.approx([0.8, 0.8, 0.8])
    # Hard for one of them is hard: kept and copied.
    s = _label(tb, both, 0, 0.0)
    assert len(s.y) == len(SPOTS) * (1 + 3)
