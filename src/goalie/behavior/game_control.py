"""The root of the keeper's behaviour: the game as the GameController tells it (both protocols),
and the options of the shoot-out.

``GameControl`` (root), first true of its common transitions wins:

    penalized                      -> penalized        stand, head still
    stopped (HSL)                  -> stopped          stand still (feet), head tracks the ball
    game phase timeout             -> timeout          stand, head still
    shoot-out, playing, keeper     -> penalty_keeper   PenaltyKeeper (below)
    shoot-out, playing, striker    -> penalty_striker  PenaltyStriker (below)
    shoot-out otherwise            -> shootout_wait    stand still, head tracks the ball
    initial / standby              -> initial          stand
    ready                          -> ready            walk to the start position (the goal line
                                                       for the other team's penalty kick)
    set                            -> set              stand, head tracks the ball
    finished                       -> finished         stand
    playing, their penalty kick    -> penalty_keeper
    playing                        -> playing          Keeper; during the other team's set play
                                                       it keeps the legal distance and never
                                                       plays the ball, and for their goal kick it
                                                       stays in its goal

``PenaltyKeeper``: wait (feet still on the line until the striker touches the ball) --shot-->
saving --down--> down (stays down: B-Human does not get up in a shoot-out) | --standing--> after.

``PenaltyStriker``: approach (walk to the kick pose behind the ball) --aligned--> kick
--kickDone--> done."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from goalie.behavior import game_rules as rules
from goalie.behavior import penalty_striker as striker
from goalie.behavior.framework import Activation, Option, State, Timing, Transition
from goalie.behavior.penalty_keeper import ball_touched
from goalie.behavior.positioning import home_position
from goalie.geometry.frames import FieldXY, Pose2D, wrap_angle
from goalie.representations.behavior import (
    DEFENCE_MOTIONS,
    HeadRequest,
    MotionRequest,
    WalkRequest,
)
from goalie.representations.game import GameState

if TYPE_CHECKING:
    from goalie.behavior.keeper.context import KeeperContext

Pred = Transition["KeeperContext"]
Act = Activation["KeeperContext"]


# --- the penalty keeper --------------------------------------------------------------------------


def penalty_line_pose(c: KeeperContext) -> Pose2D:
    """The legal start pose: on the goal line's centre, facing the field."""
    return Pose2D(c.field.own_goal_line_x + c.penalty.line_offset_m, 0.0, 0.0)


def _penalty_spot(c: KeeperContext) -> FieldXY:
    return c.field.penalty_mark(own=True)


def penalty_shot(c: KeeperContext, _: Timing) -> bool:
    """The striker touched the ball and the defence policy wants a save now (before the touch
    the rules keep the keeper's feet still, whatever the policy says)."""
    b = c.ball
    if c.fallen or not b.valid:
        return False
    speed = math.hypot(*b.field_velocity)
    if not ball_touched(c.penalty, b.field_position, speed, _penalty_spot(c)):
        return False
    d = c.decision()
    if d.action not in DEFENCE_MOTIONS:
        return False
    c.save_motion = d.action
    c.last_save_s = c.t
    return True


def _motion_down(c: KeeperContext, t: Timing) -> bool:
    m = c.inp.motion
    return t.state_time_s > 0.1 and m.done and c.fallen


def _motion_standing(c: KeeperContext, t: Timing) -> bool:
    m = c.inp.motion
    return t.state_time_s > 0.1 and m.done and not c.fallen


def act_penalty_wait(c: KeeperContext, a: Act) -> None:
    # Feet still: no walking, whatever the pose, until the ball is touched.
    c.stand()
    if c.ball.valid:
        c.track_ball()
    else:
        c.scan_for_ball()
    a.skill("wait_on_line")


def act_saving(c: KeeperContext, a: Act) -> None:
    """The chosen save motion, head on the ball (the penalty keeper's and the keeper's Saving)."""
    c.motion = MotionRequest(c.save_motion)
    if c.ball.valid:
        c.track_ball()
    a.skill(c.save_motion)


def act_penalty_down(c: KeeperContext, a: Act) -> None:
    c.motion = MotionRequest(c.save_motion)
    a.skill("stay_down")


def penalty_keeper_option() -> Option[KeeperContext]:
    return Option(
        "PenaltyKeeper",
        [
            State("wait", act_penalty_wait, (Pred("shotIncoming", penalty_shot, "saving"),)),
            State(
                "saving",
                act_saving,
                (
                    Pred("down", _motion_down, "down"),
                    Pred("standing", _motion_standing, "after"),
                ),
            ),
            State("down", act_penalty_down, target=True),
            State("after", _still_action("stand", track=True), target=True),
        ],
        initial="wait",
    )


# --- the penalty striker -------------------------------------------------------------------------


def striker_kick_pose(c: KeeperContext) -> Pose2D:
    f = c.field
    b = c.ball_for_kick() or f.penalty_mark(own=False)
    aim = striker.aim_point(c.striker, f.half_length, f.goal_post_y)
    return striker.kick_pose(b, aim, c.params.kick_ball_x_m, c.params.kick_ball_y_m)


def _striker_aligned(c: KeeperContext, t: Timing) -> bool:
    if t.option_time_s >= c.striker.kick_timeout_s:
        return True
    return striker.aligned(c.striker, c.me, striker_kick_pose(c))


def _kick_done(c: KeeperContext, t: Timing) -> bool:
    return t.state_time_s > 0.2 and c.inp.motion.done


def act_striker_approach(c: KeeperContext, a: Act) -> None:
    if c.fallen:
        c.motion = MotionRequest("get_up")
        a.skill("get_up")
        return
    vx, vy, om = striker.approach_command(c.striker, c.me, striker_kick_pose(c))
    c.motion = MotionRequest("walk", WalkRequest(vx, vy, om))
    if c.ball.valid:
        c.track_ball()
    else:
        c.scan_for_ball()
    a.skill("walk_to_ball")


def act_striker_kick(c: KeeperContext, a: Act) -> None:
    c.motion = MotionRequest("kick")
    c.head = HeadRequest(0.0, c.robot.head_pitch_max_rad)
    c.head_skill = "look_down"
    a.skill("kick")


def penalty_striker_option() -> Option[KeeperContext]:
    return Option(
        "PenaltyStriker",
        [
            State(
                "approach",
                act_striker_approach,
                (Pred("aligned", _striker_aligned, "kick"),),
            ),
            State("kick", act_striker_kick, (Pred("kickDone", _kick_done, "done"),)),
            State("done", _still_action("watch_ball", track=True), target=True),
        ],
        initial="approach",
    )


# --- game states ---------------------------------------------------------------------------------


def _still_action(skill: str, track: bool) -> Callable[[KeeperContext, Act], None]:
    def action(c: KeeperContext, a: Act) -> None:
        if c.fallen:
            c.motion = MotionRequest("get_up")
            a.skill("get_up")
        else:
            c.stand()
            a.skill(skill)
        if track:
            c.look_around()
        else:
            c.head = HeadRequest(0.0, 0.3)
            c.head_skill = "look_ahead"

    return action


def act_stopped(c: KeeperContext, a: Act) -> None:
    # HSL stop: no motion at all, not even getting up (the referee may be handling the robot).
    c.stand()
    if c.ball.valid:
        c.track_ball()
    a.skill("stand_still")


def act_ready(c: KeeperContext, a: Act) -> None:
    if c.fallen:
        c.motion = MotionRequest("get_up")
        a.skill("get_up")
        return
    g = c.inp.game
    if rules.opponent_set_play(g) == rules.PENALTY_KICK:
        tgt = penalty_line_pose(c)
        skill = "walk_to_goal_line"
    else:
        h = home_position(c.field, c.params.home_offset_m)
        tgt = Pose2D(h.x, h.y, 0.0)
        skill = "walk_to_start"
    if (
        c.me.position.dist(tgt.position) > c.params.in_position_m
        or abs(wrap_angle(c.me.theta)) > 0.2
    ):
        c.walk_to(tgt)
        a.skill(skill)
    else:
        c.stand()
        a.skill("stand")
    if c.localized:
        c.look_around()
    else:
        c.scan_for_landmarks()


def root_state(g: GameState) -> str:
    """The GameControl state the game asks for (exactly one: the engine skips a common
    transition into the active state and would take the next true one)."""
    if g.penalized:
        return "penalized"
    if rules.stopped(g):
        return "stopped"
    if rules.in_timeout(g):
        return "timeout"
    if rules.in_shootout(g):
        role = rules.shootout_role(g)
        if g.state == "playing" and role == "keeper":
            return "penalty_keeper"
        if g.state == "playing" and role == "striker":
            return "penalty_striker"
        return "shootout_wait"
    if g.state in ("initial", "standby"):
        return "initial"
    if g.state == "playing" and rules.opponent_set_play(g) == rules.PENALTY_KICK:
        return "penalty_keeper"
    return g.state


def _to(name: str) -> Callable[[KeeperContext, Timing], bool]:
    return lambda c, _t: root_state(c.inp.game) == name


def game_control_option(
    keeper: Option[KeeperContext],
    penalty: Option[KeeperContext],
    strike: Option[KeeperContext],
) -> Option[KeeperContext]:
    def act_playing(c: KeeperContext, a: Act) -> None:
        sp = rules.opponent_set_play(c.inp.game)
        if sp is not None:
            c.keep_off_ball_m = c.set_play_distance_m
            c.stay_home = rules.stands_in_goal_for(sp)
        a.call(keeper)

    def act_penalty(c: KeeperContext, a: Act) -> None:
        a.call(penalty)

    def act_strike(c: KeeperContext, a: Act) -> None:
        a.call(strike)

    return Option(
        "GameControl",
        [
            State("initial", _still_action("stand", track=False)),
            State("ready", act_ready),
            State("set", _still_action("stand", track=True)),
            State("playing", act_playing),
            State("finished", _still_action("stand", track=False)),
            State("penalized", _still_action("stand", track=False)),
            State("stopped", act_stopped),
            State("timeout", _still_action("stand", track=False)),
            State("penalty_keeper", act_penalty),
            State("penalty_striker", act_strike),
            State("shootout_wait", act_stopped),
        ],
        initial="playing",
        common=tuple(
            Pred(name, _to(target), target)
            for name, target in (
                ("penalized", "penalized"),
                ("stopped", "stopped"),
                ("timeout", "timeout"),
                ("penaltyKeeper", "penalty_keeper"),
                ("shootoutStriker", "penalty_striker"),
                ("shootoutWaiting", "shootout_wait"),
                ("initial", "initial"),
                ("ready", "ready"),
                ("set", "set"),
                ("finished", "finished"),
                ("playing", "playing"),
            )
        ),
    )
