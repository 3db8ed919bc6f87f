"""The small perceptron behind the ball classifier and the ball verifier: standardised features,
one ReLU hidden layer, a sigmoid output, in numpy; and its training (Adam on the class-weighted
cross-entropy with weight decay), which both training scripts use.

Weights: a dict with `mean`, `std` (the feature standardisation), `w1` (F, H), `b1` (H,),
`w2` (H,), `b2` (1,)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]


def forward(w: dict[str, F64], x: F64) -> F64:
    """p(ball) for rows of `x` (N, F)."""
    z = (x - w["mean"]) / w["std"]
    h = np.maximum(0.0, z @ w["w1"] + w["b1"])
    o = h @ w["w2"] + w["b2"][0]
    return np.asarray(1.0 / (1.0 + np.exp(-np.clip(o, -30.0, 30.0))), np.float64)


def train(
    x: F64,
    y: F64,
    seed: int,
    hidden: int,
    epochs: int,
    lr: float,
    weight_decay: float,
    positive_weight: float = 1.0,
    batch: int | None = None,
) -> dict[str, F64]:
    """Fit the weights to features `x` (N, F) and labels `y` (N,) in {0, 1}. Positives weigh
    `positive_weight` times (negatives / positives), so the classes count about equally at 1.
    `batch`: minibatch size (the samples shuffled each epoch); None: one full-batch step per
    epoch. Deterministic for a seed."""
    rng = np.random.default_rng(seed)
    mean = x.mean(axis=0)
    std = x.std(axis=0) + 1e-3
    z = (x - mean) / std
    w1 = rng.normal(0, 1 / math.sqrt(z.shape[1]), (z.shape[1], hidden))
    b1 = np.zeros(hidden)
    w2 = rng.normal(0, 1 / math.sqrt(hidden), hidden)
    b2 = np.zeros(1)
    params = [w1, b1, w2, b2]
    m = [np.zeros_like(q) for q in params]
    v = [np.zeros_like(q) for q in params]
    pos_w = positive_weight * (len(y) - y.sum()) / max(1.0, y.sum())
    sw_all = np.where(y == 1, pos_w, 1.0)
    sw_all /= sw_all.mean()
    t = 0
    for _ep in range(epochs):
        if batch is None:
            steps = [np.arange(len(y))]
        else:
            order = rng.permutation(len(y))
            steps = [order[s : s + batch] for s in range(0, len(y), batch)]
        for idx in steps:
            t += 1
            zb, yb, sw = z[idx], y[idx], sw_all[idx]
            h_pre = zb @ w1 + b1
            h = np.maximum(0.0, h_pre)
            o = h @ w2 + b2[0]
            pr = 1 / (1 + np.exp(-np.clip(o, -30, 30)))
            g_o = (pr - yb) * sw / len(yb)
            g_w2 = h.T @ g_o + weight_decay * w2
            g_b2 = np.array([g_o.sum()])
            g_h = np.outer(g_o, w2) * (h_pre > 0)
            g_w1 = zb.T @ g_h + weight_decay * w1
            g_b1 = g_h.sum(axis=0)
            for i, g in enumerate([g_w1, g_b1, g_w2, g_b2]):
                m[i] = 0.9 * m[i] + 0.1 * g
                v[i] = 0.999 * v[i] + 0.001 * g * g
                params[i] -= lr * (m[i] / (1 - 0.9**t)) / (np.sqrt(v[i] / (1 - 0.999**t)) + 1e-8)
    return {
        "mean": mean,
        "std": std,
        "w1": params[0],
        "b1": params[1],
        "w2": params[2],
        "b2": params[3],
    }
