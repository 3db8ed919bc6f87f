"""Self-localization: augmented Monte-Carlo localization from field landmarks and odometry
(thesis §4.2). `MonteCarloLocalization` is the module; the maths is in `models`, the map in
`landmark_map`, the percept checks in `observations`."""

from goalie.modeling.localization.mcl import MonteCarloLocalization
from goalie.modeling.localization.params import (
    LocalizationDebug,
    LocalizationInputs,
    LocalizationParams,
)

__all__ = [
    "LocalizationDebug",
    "LocalizationInputs",
    "LocalizationParams",
    "MonteCarloLocalization",
]
