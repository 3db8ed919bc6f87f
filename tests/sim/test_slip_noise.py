"""The walk slip's buffered normals: the same values as drawing three at a time."""

import numpy as np

from goalie.sim.simulator import SlipNoise


def test_same_sequence_as_three_at_a_time_across_block_edges() -> None:
    noise = SlipNoise(np.random.default_rng(11), block=10)  # 10 is not a multiple of 3
    ref = np.random.default_rng(11)
    for _ in range(50):
        assert noise.draw3() == tuple(ref.standard_normal(3).tolist())
