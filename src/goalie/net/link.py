"""The robot's network link, cycle by cycle: GameController in, return packets out at 1 Hz,
team messages both ways. The robot port (the simulator's episode loop, `goalie run`) calls
`begin_cycle` before building the `SensorFrame` (its `game_state` and `teammates`) and
`end_cycle` after the agent's cycle."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from typing import TYPE_CHECKING

from goalie.geometry.frames import RobotXY
from goalie.net.codec import ReturnData, encode_return
from goalie.net.params import GameControllerParams
from goalie.net.receiver import GameControllerReceiver
from goalie.net.team_comm import TeamComm
from goalie.net.team_message import TeamMessage
from goalie.representations.behavior import BehaviorOutput
from goalie.representations.game import GameState
from goalie.representations.team import IntentName, Teammate

if TYPE_CHECKING:
    from goalie.agent import CycleRecord
    from goalie.representations.sensor import SensorFrame


def keeper_intent(out: BehaviorOutput) -> IntentName:
    """What the keeper's motion request says it is about to do."""
    k = out.motion.kind
    if k in ("dive_left", "dive_right", "squat", "plant"):
        return k
    if k in ("walk", "sidestep"):
        return "position"
    if k == "kick":
        return "play_ball"
    return "hold"


def return_packet(
    team_number: int, player_number: int, frame: SensorFrame, rec: CycleRecord
) -> ReturnData:
    """The return packet of this cycle (encode_return sanitises it)."""
    pose = rec.pose.pose
    ball = rec.ball
    seen = math.isfinite(ball.time_last_seen_s)
    age = frame.time_s - ball.time_last_seen_s if seen else -1.0
    rel = ball.position if seen else RobotXY(0.0, 0.0)
    return ReturnData(
        player_number=player_number,
        team_number=team_number,
        fallen=1 if frame.fallen else 0,
        pose_x_mm=pose.x * 1000.0,
        pose_y_mm=pose.y * 1000.0,
        pose_theta_rad=pose.theta,
        ball_age_s=age,
        ball_x_mm=rel.x * 1000.0,
        ball_y_mm=rel.y * 1000.0,
    )


def team_message(
    team_number: int, player_number: int, frame: SensorFrame, rec: CycleRecord, penalized: bool
) -> TeamMessage:
    """The keeper's team message of this cycle."""
    pose = rec.pose.pose
    ball = rec.ball
    seen = math.isfinite(ball.time_last_seen_s)
    w = rec.behavior.motion.walk
    moving = rec.behavior.motion.kind in ("walk", "sidestep")
    target = pose.to_field(RobotXY(w.vx, w.vy)) if moving else pose.position
    return TeamMessage(
        team_number=team_number,
        player_number=player_number,
        role="keeper",
        intent=keeper_intent(rec.behavior),
        sequence=0,
        pose=pose,
        pose_confident=rec.pose.confident,
        fallen=frame.fallen,
        penalized=penalized,
        ball_position=ball.field_position if seen else None,
        ball_velocity=ball.field_velocity,
        ball_age_s=frame.time_s - ball.time_last_seen_s if seen else math.inf,
        intent_target=target,
    )


class GameLink:
    """Receiver, return sender and team communication of one robot.

    `clock` gives the time for the network (timeouts, rates); None: the cycle's time."""

    def __init__(
        self,
        params: GameControllerParams,
        team_number: int | None = None,
        player_number: int | None = None,
        clock: Callable[[], float] | None = None,
        team_comm: bool | None = None,
    ) -> None:
        self.params = params
        self.team_number = params.team_number if team_number is None else team_number
        self.player_number = params.player_number if player_number is None else player_number
        self.clock = clock
        self.receiver = GameControllerReceiver(params, self.team_number, self.player_number)
        use_team = params.team.enabled if team_comm is None else team_comm
        self.team: TeamComm | None = None
        if use_team:
            try:
                self.team = TeamComm(
                    params.team,
                    params.bind_address,
                    self.team_number,
                    self.player_number,
                    params.max_datagrams_per_poll,
                    params.listen_broadcast,
                )
            except OSError:
                self.receiver.close()
                raise
        self.last_return_s = -math.inf
        self.returns_sent = 0
        self.game: GameState = self.receiver.tracker.fallback
        self._accepted_seen = 0

    @property
    def rejected(self) -> Counter[str]:
        """Every dropped datagram by reason ('gc.*' controller, 'team.*' team messages)."""
        c: Counter[str] = Counter()
        for k, v in self.receiver.tracker.rejected.items():
            c[f"gc.{k}"] += v
        if self.team is not None:
            for k, v in self.team.rejected.items():
                c[f"team.{k}"] += v
        return c

    def _now(self, cycle_time_s: float) -> float:
        return self.clock() if self.clock is not None else cycle_time_s

    def begin_episode(self) -> None:
        """A new episode starts (the port's clock may restart); nothing to do on a real clock."""
        if self.clock is None:
            self.reset()

    def reset(self) -> None:
        self.receiver.tracker.reset()
        if self.team is not None:
            self.team.budget.forget()
            self.team.teammates.clear()
            self.team.last_sent_s = -math.inf
        self.last_return_s = -math.inf

    def begin_cycle(
        self, time_s: float, poll: bool = True
    ) -> tuple[GameState, tuple[Teammate, ...]]:
        """Read the sockets (unless `poll` is False): the game state and teammates for this
        cycle's `SensorFrame`."""
        now = self._now(time_s)
        self.game = self.receiver.poll(now) if poll else self.receiver.tracker.current(now)
        tr = self.receiver.tracker
        if self.team is not None:
            if tr.accepted != self._accepted_seen and tr.packet is not None:
                self.team.budget.update(tr.packet, self.team_number, self.params.team)
            if not tr.heard:
                self.team.budget.forget()
            self._accepted_seen = tr.accepted
            mates = self.team.receive(now)
        else:
            mates = ()
        return self.game, mates

    def end_cycle(self, frame: SensorFrame, rec: CycleRecord) -> None:
        """Send what is due: the return packet (1 Hz) and our team message (budget)."""
        now = self._now(frame.time_s)
        if now - self.last_return_s >= self.params.return_period_s or now < self.last_return_s:
            data = encode_return(return_packet(self.team_number, self.player_number, frame, rec))
            if self.receiver.send_to_controller(data):
                self.last_return_s = now
                self.returns_sent += 1
        if self.team is not None:
            g = self.game
            playing = g.from_controller and g.state == "playing" and not g.penalized
            if self.team.may_send(now, playing):
                self.team.send(
                    now,
                    team_message(self.team_number, self.player_number, frame, rec, g.penalized),
                )

    def close(self) -> None:
        self.receiver.close()
        if self.team is not None:
            self.team.close()
