"""What the rules ask of our robot in a game situation: pure functions of the `GameState` the
GameController gives (both protocols: SPL v18 and HSL v19 set-play names).

- the penalty shoot-out: we keep goal only when the controller names our player goalkeeper and
  the other team kicks; we take the kick when our team kicks (the controller marks every other
  robot of the kicking team a substitute, so an unpenalised robot of that team is the striker);
- set plays: while the other team takes one, the keeper keeps the legal distance from the ball
  and never plays it; for their penalty kick it stands on its goal line (the penalty keeper), for
  their goal kick (at the far end) it stays in its goal;
- HSL's `stopped` (emergency stop, set plays without a ready phase): every robot stands still;
- a timeout: robots are picked up and stand."""

from __future__ import annotations

from typing import Literal

from goalie.representations.game import GameState

ShootoutRole = Literal["keeper", "striker", "none"]

PENALTY_KICK = "penalty_kick"
GOAL_KICK = "goal_kick"


def in_shootout(g: GameState) -> bool:
    return g.game_phase == "penalty_shootout"


def shootout_role(g: GameState) -> ShootoutRole:
    """Our part in this shoot-out kick: 'keeper' (named goalkeeper, the other team kicks),
    'striker' (our team kicks) or 'none' (a kicking team not announced, or we are not the named
    goalkeeper of the defending team)."""
    if not in_shootout(g) or g.penalized or g.kicking_team is None:
        return "none"
    if g.kicking_team == g.team_number:
        return "striker"
    return "keeper" if g.we_are_goalkeeper else "none"


def opponent_set_play(g: GameState) -> str | None:
    """The set play the other team takes now ('goal_kick', 'penalty_kick', ...), or None."""
    if g.set_play == "none" or in_shootout(g):
        return None
    if g.kicking_team is not None and g.kicking_team == g.team_number:
        return None
    return g.set_play


def stands_in_goal_for(set_play: str | None) -> bool:
    """The other team's set play keeps the keeper in its goal (never coming out for the ball)."""
    return set_play in (PENALTY_KICK, GOAL_KICK)


def stopped(g: GameState) -> bool:
    """HSL: play is stopped; every robot stands still."""
    return g.stopped


def in_timeout(g: GameState) -> bool:
    return g.game_phase == "timeout"
