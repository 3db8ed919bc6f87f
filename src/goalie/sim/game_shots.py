"""What the simulated opponents do in a game driven by a GameController (`goalie run`): they
shoot only while the game is in PLAYING, take their set plays from the set play's spot, and the
shoot-out kicks when the controller says so; in every other state the ball rests far away
(an idle episode) and the keeper obeys the game.

`plan_kind` maps the game state to the kind of episode; `plan_shot` builds its `ShotSpec`. An
episode is withdrawn before its kick when the game changes to another kind (`goalie run`)."""

from __future__ import annotations

import math

import numpy as np

from goalie.behavior import game_rules as rules
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.representations.game import GameState
from goalie.sim.shots import DEFAULT_KEEPER_START, ShotSpec, random_shots

IDLE_REST_S = 3.0
"""An idle episode lasts this long (plus the referee's rest time) before the game is looked at
again; it ends sooner when the game changes."""
STRIKER_REST_S = 30.0
"""Our shoot-out kick: the ball rests on the opponent's penalty mark this long (SPL: 30 s per
kick) while our striker walks to it and shoots."""

KINDS = (
    "idle",
    "shot",
    "penalty_kick",
    "corner_kick",
    "kick_in",
    "free_kick",
    "shootout_kick",
    "our_shootout_kick",
)


def plan_kind(g: GameState) -> str:
    """The episode the opponents play in game state `g`."""
    if g.state != "playing" or g.stopped or g.penalized or g.game_phase == "timeout":
        return "idle"
    if rules.in_shootout(g):
        role = rules.shootout_role(g)
        if role == "keeper":
            return "shootout_kick"
        if role == "striker":
            return "our_shootout_kick"
        return "idle"
    sp = rules.opponent_set_play(g)
    if sp is None:
        return "shot"
    if sp == rules.PENALTY_KICK:
        return "penalty_kick"
    if sp == rules.GOAL_KICK:
        return "idle"  # at the far end
    if sp == "corner_kick":
        return "corner_kick"
    if sp in ("kick_in", "throw_in"):
        return "kick_in"
    return "free_kick"


def _goal_target(field: FieldGeometry, rng: np.random.Generator, inside: float = 0.9) -> FieldXY:
    return FieldXY(field.own_goal_line_x, float(rng.uniform(-inside, inside)) * field.goal_post_y)


def plan_shot(
    kind: str,
    field: FieldGeometry,
    rng: np.random.Generator,
    seed: int,
    keeper: Pose2D = DEFAULT_KEEPER_START,
) -> ShotSpec:
    """The episode of `kind`; `keeper` is where the keeper stands now (idle episodes and set
    plays start it there, so it does not jump)."""
    gx, hw = field.own_goal_line_x, field.half_width
    if kind == "idle":
        far = FieldXY(field.half_length - 1.5, hw - 0.5)
        return ShotSpec(far, FieldXY(far.x + 1.0, far.y), 0.0, IDLE_REST_S, seed, keeper)
    if kind == "shot":
        s = random_shots(field, 1, seed)[0]
        return ShotSpec(s.origin, s.target, s.speed_m_s, s.rest_s, seed, keeper)
    if kind in ("penalty_kick", "shootout_kick"):
        line = Pose2D(gx, 0.0, 0.0)  # the penalty keeper's start pose: feet on the goal line
        mark = field.penalty_mark(own=True)
        return ShotSpec(
            mark, _goal_target(field, rng), float(rng.uniform(1.5, 2.5)), 2.0, seed, line
        )
    if kind == "corner_kick":
        side = 1.0 if rng.random() < 0.5 else -1.0
        origin = FieldXY(gx + 0.05, side * (hw - 0.05))
        target = FieldXY(gx + 0.3, side * float(rng.uniform(0.0, field.goal_post_y)))
        return ShotSpec(origin, target, float(rng.uniform(2.0, 3.0)), 2.0, seed, keeper)
    if kind == "kick_in":
        side = 1.0 if rng.random() < 0.5 else -1.0
        origin = FieldXY(float(rng.uniform(gx + 1.0, -1.0)), side * hw)
        return ShotSpec(
            origin, _goal_target(field, rng), float(rng.uniform(2.0, 3.0)), 2.0, seed, keeper
        )
    if kind == "free_kick":
        d = float(rng.uniform(2.0, 4.0))
        a = float(rng.uniform(-0.6, 0.6))
        origin = FieldXY(gx + d * math.cos(a), d * math.sin(a))
        return ShotSpec(
            origin, _goal_target(field, rng), float(rng.uniform(1.5, 2.5)), 2.0, seed, keeper
        )
    if kind == "our_shootout_kick":
        mark = field.penalty_mark(own=False)
        striker = Pose2D(mark.x - 1.0, 0.0, 0.0)
        return ShotSpec(
            mark, FieldXY(mark.x + 1.0, 0.0), 0.0, STRIKER_REST_S, seed, striker, ours=True
        )
    raise ValueError(f"unknown episode kind {kind!r}")


def describe(g: GameState) -> str:
    """One line of the game state for the log."""
    parts: list[str] = [g.state]
    if g.game_phase != "normal":
        parts.append(g.game_phase)
    if g.set_play != "none":
        who = "ours" if g.our_kick else "theirs"
        parts.append(f"{g.set_play} ({who})")
    elif (g.kicking_team is not None and g.state in ("ready", "set")) or rules.in_shootout(g):
        parts.append("our kick" if g.our_kick else f"kick: team {g.kicking_team}")
    if g.stopped:
        parts.append("stopped")
    if g.penalized:
        parts.append(f"penalized ({g.penalty}, {g.secs_till_unpenalised} s)")
    if not g.from_controller:
        parts.append("no controller")
    return ", ".join(parts)


def game_key(g: GameState) -> tuple[object, ...]:
    """What a state change is (the log's one line per change)."""
    return (
        g.state,
        g.game_phase,
        g.set_play,
        g.kicking_team,
        g.penalty,
        g.stopped,
        g.goalkeeper_number,
    )
