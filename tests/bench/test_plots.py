"""The top-down trajectory plot draws every outcome the referee can give."""

from __future__ import annotations

from pathlib import Path
from typing import get_args

import cv2

from goalie.bench.plots import OUTCOME_COLOURS, plot_trajectories
from goalie.config import Settings
from goalie.geometry.field import FieldDimensions, FieldGeometry
from goalie.sim.referee import Outcome


def test_every_referee_outcome_has_a_colour() -> None:
    assert set(get_args(Outcome)) <= set(OUTCOME_COLOURS)


def test_our_kick_is_plotted_beside_the_shots(tmp_path: Path) -> None:
    field = FieldGeometry(Settings().load(FieldDimensions, "field"))
    ball = [(0.0, -2.0, 0.0), (0.5, -4.5, 0.2)]
    keeper = [(0.0, -4.4, 0.0), (0.5, -4.4, 0.1)]
    kick = [(0.0, -4.0, 0.0), (1.0, 4.6, 0.1)]
    out = tmp_path / "trajectories.png"
    plot_trajectories(field, [("save", ball, keeper), ("scored", kick, keeper)], out)
    image = cv2.imread(str(out))
    assert image is not None and image.shape[0] > 400 and image.shape[1] > 400
    # the kick's track is drawn in its own colour (BGR of #9467bd)
    purple = (image[:, :, 0] > 170) & (image[:, :, 0] < 210) & (image[:, :, 1] < 125)
    assert purple.sum() > 50
