"""The penalty keeper's rules (shoot-out, and the other team's penalty kick in a game): its legal
start pose and when it may move, with its parameters in `config/penalty_keeper.toml`.

Rules: the keeper stands with its feet on the goal line and must not move them before the
striker touches the ball (the HSL referee penalises a keeper that leaves its line before the
ball has moved 5 cm; SPL likewise). So: stand still on the line, head tracking the ball, until
the ball has left its spot; from then on the keeper's defence policy decides, as on any shot,
with `DefenceInputs.penalty_shootout` set (B-Human's and HULKs' penalty keepers are those
policies' shoot-out rules, FACTS §5). The rules decide when a motion is legal, the policy which
one: so a benchmark of the shoot-out compares policies, not this file."""

from __future__ import annotations

from dataclasses import dataclass

from goalie.geometry.frames import FieldXY


@dataclass(frozen=True)
class PenaltyKeeperParams:
    """Config `penalty_keeper.toml`. Metres, m/s."""

    line_offset_m: float
    """The start pose's distance in front of the goal line's centre (0: feet on the line)."""
    touch_move_m: float
    """The ball moved this far from its spot: the striker touched it (HSL referee: 5 cm)."""
    touch_speed_m_s: float
    """... or rolls at least this fast."""


def ball_touched(
    params: PenaltyKeeperParams, ball: FieldXY, speed_m_s: float, spot: FieldXY
) -> bool:
    """The striker has touched the ball: it left its spot or rolls."""
    return ball.dist(spot) > params.touch_move_m or speed_m_s >= params.touch_speed_m_s
