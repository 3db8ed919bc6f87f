"""The perceptron shared by the ball classifier and the ball verifier, and its training."""

import numpy as np

from goalie.perception import mlp


def _rings(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Points inside a circle (label 1, a third of them) against a ring around it: not linearly
    separable, so the hidden layer has to work."""
    rng = np.random.default_rng(seed)
    r = np.concatenate([rng.uniform(0, 1, n // 3), rng.uniform(1.6, 2.6, n - n // 3)])
    a = rng.uniform(0, 2 * np.pi, n)
    x = np.column_stack([r * np.cos(a) + 5.0, 100.0 * r * np.sin(a)])  # unequal feature scales
    y = (r < 1.3).astype(float)
    return x, y


def test_full_batch_and_minibatch_training_separate_the_classes() -> None:
    x, y = _rings(600, 0)
    xt, yt = _rings(300, 1)
    for batch in (None, 128):
        w = mlp.train(x, y, 3, hidden=16, epochs=400, lr=0.01, weight_decay=1e-4, batch=batch)
        p = mlp.forward(w, xt)
        assert p.shape == (300,) and np.all((p >= 0) & (p <= 1))
        assert float(((p >= 0.5) == (yt == 1)).mean()) > 0.95
    # the standardisation is part of the weights
    np.testing.assert_allclose(w["mean"], x.mean(axis=0))


def test_training_is_deterministic_for_a_seed_and_weighs_the_classes() -> None:
    x, y = _rings(300, 2)
    a = mlp.train(x, y, 7, hidden=8, epochs=50, lr=0.01, weight_decay=1e-4, batch=64)
    b = mlp.train(x, y, 7, hidden=8, epochs=50, lr=0.01, weight_decay=1e-4, batch=64)
    c = mlp.train(x, y, 8, hidden=8, epochs=50, lr=0.01, weight_decay=1e-4, batch=64)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not np.array_equal(a["w1"], c["w1"])
    # positives weighing less moves the outputs towards "no ball"
    lo = mlp.train(x, y, 7, 8, 200, lr=0.01, weight_decay=1e-4, positive_weight=0.2)
    hi = mlp.train(x, y, 7, 8, 200, lr=0.01, weight_decay=1e-4, positive_weight=1.0)
    assert mlp.forward(lo, x).mean() < mlp.forward(hi, x).mean()
