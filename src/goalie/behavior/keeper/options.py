"""The keeper's options: `Keeper` (the thesis's state machine plus what a game needs) and its
sub-option `ClearBall`. Each call builds fresh options, so every `Keeper` owns its state."""

from __future__ import annotations

from goalie.behavior.framework import Option, State, Transition
from goalie.behavior.game_control import act_saving
from goalie.behavior.keeper import actions as act
from goalie.behavior.keeper import conditions as cond
from goalie.behavior.keeper.context import KeeperContext

Pred = Transition[KeeperContext]


def clear_ball_option() -> Option[KeeperContext]:
    """ClearBall (called by ClearingBall): approach -> kick -> kicked (target)."""
    return Option(
        "ClearBall",
        [
            State(
                "approach", act.act_approach_kick, (Pred("aligned", cond.aligned_for_kick, "kick"),)
            ),
            State("kick", act.act_kick, (Pred("kickDone", cond.kick_done, "kicked"),)),
            State(
                "kicked",
                act.act_kicked,
                (Pred("ballStillHere", cond.ball_still_here, "approach"),),
                target=True,
            ),
        ],
        initial="approach",
    )


def keeper_option(clear_ball: Option[KeeperContext]) -> Option[KeeperContext]:
    """The Keeper option (playing); ClearingBall calls `clear_ball`."""
    fall = Pred("fallen", cond.fallen, "GettingUp")
    save = Pred("shotIncoming", cond.shot_incoming, "Saving")
    return Option(
        "Keeper",
        [
            State(
                "SeekingGoal",
                act.act_seeking_goal,
                (fall, Pred("goalFound", cond.goal_found, "Positioning")),
            ),
            State(
                "Positioning",
                act.act_positioning,
                (
                    fall,
                    save,
                    Pred("inPosition", cond.in_position, "SeekingBall"),
                    Pred("goalLost", cond.goal_lost, "SeekingGoal"),
                ),
            ),
            State(
                "SeekingBall",
                act.act_seeking_ball,
                (
                    fall,
                    Pred("ballFound", cond.ball_found, "Defending"),
                    Pred("displaced", cond.displaced, "Positioning"),
                ),
            ),
            State(
                "Defending",
                act.act_defending,
                (
                    fall,
                    save,
                    Pred("ballAtFeet", cond.ball_at_feet, "ClearingBall"),
                    Pred("ballNear", cond.ball_near, "MovingToTheBall"),
                    Pred("ballLost", cond.ball_lost, "SeekingBall"),
                    Pred("goalLost", cond.goal_lost, "SeekingGoal"),
                    Pred("displaced", cond.displaced, "Positioning"),
                ),
            ),
            State(
                "MovingToTheBall",
                act.act_moving_to_ball,
                (
                    fall,
                    save,
                    Pred("theirSetPlay", cond.their_set_play, "Positioning"),
                    Pred("ballNear", cond.ball_near_to_kick, "ClearingBall"),
                    Pred("ballLost", cond.ball_lost, "SeekingBall"),
                    Pred("ballEscaped", cond.ball_escaped, "Positioning"),
                ),
            ),
            State(
                "ClearingBall",
                act.clearing(clear_ball),
                (
                    fall,
                    Pred("theirSetPlay", cond.their_set_play, "Positioning"),
                    Pred("ballCleared", cond.ball_cleared, "SeekingGoal"),
                    Pred("clearTimeout", cond.clear_timeout, "SeekingGoal"),
                ),
            ),
            State(
                "Saving",
                act_saving,
                (
                    Pred("savedDown", cond.saved_down, "Holding"),
                    Pred("savedStanding", cond.saved_standing, "Defending"),
                ),
            ),
            State("Holding", act.act_holding, (Pred("holdOver", cond.hold_over, "GettingUp"),)),
            State(
                "GettingUp",
                act.act_getting_up,
                (
                    Pred("upAndBallAtFeet", cond.up_and_ball_at_feet, "ClearingBall"),
                    Pred("upright", cond.upright, "SeekingGoal"),
                ),
            ),
        ],
        initial="SeekingGoal",
    )
