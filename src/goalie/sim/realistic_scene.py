"""The realistic world at run time: each episode's draw applied to the MuJoCo model (light,
clutter, spectators, robots), the robots moved every motion tick, and the shooter's approach
and kick timed to the shot."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from goalie.sim import robots as rb
from goalie.sim.realism import (
    JERSEYS,
    MAX_FIELD_ROBOTS,
    N_CLUTTER,
    N_SPECTATORS,
    EpisodeWorld,
    WorldParams,
    draw_episode_world,
)

if TYPE_CHECKING:
    import mujoco

_HIDDEN = np.array([0.0, 0.0, -5.0])


class RealisticScene:
    """Owns the realistic world's movable parts of one MuJoCo model."""

    def __init__(
        self,
        model: mujoco.MjModel,
        params: WorldParams,
        n_robots: int,
        field_half: tuple[float, float],
        carpet_half: tuple[float, float],
        goal_half_y: float,
        ball_radius_m: float,
        update_period_s: float = 0.0,
    ) -> None:
        self.model = model
        self.params = params
        self.n_robots = n_robots
        self.field_half = field_half
        self.carpet_half = carpet_half
        self.goal_half_y = goal_half_y
        self.ball_radius_m = ball_radius_m
        self.update_period_s = update_period_s
        """Moving robots are placed at most this often (the motion rate: a walker moves about
        a millimetre in that time), however finely the physics is stepped."""
        self._updated_t = -math.inf
        m = model
        self._light = m.light("hall").id
        self._clutter = [m.geom(f"clutter_{i}").id for i in range(N_CLUTTER)]
        self._legs = [
            (m.geom(f"spectator_{i}_0").id, m.geom(f"spectator_{i}_1").id)
            for i in range(N_SPECTATORS)
        ]

        def slots(prefix: str) -> list[int]:
            return [int(m.body_mocapid[m.body(prefix + n).id]) for n in rb.PART_NAMES]

        self._shooter = slots("shooter_")
        self._robots = [slots(f"robot{i}_") for i in range(MAX_FIELD_ROBOTS)]
        self._jersey = [m.geom(f"robot{i}_jersey").id for i in range(MAX_FIELD_ROBOTS)]
        self.world: EpisodeWorld | None = None
        self._placed: dict[int, rb.RobotState | None] = {}
        """The state each robot slot (shooter: -1) was last placed in: standing, fallen and
        finished robots keep theirs and are not placed again (placing one costs more than
        a physics step)."""
        self._shot: tuple[float, float, float, float, float] | None = None
        """(ball x, ball y, direction x, direction y, kick time s) of the current shot."""

    def begin_episode(
        self,
        rng: np.random.Generator,
        data: mujoco.MjData,
        ball_xy: tuple[float, float],
        keeper_xy: tuple[float, float] | None,
        shot: tuple[float, float, float] | None,
    ) -> EpisodeWorld:
        """Draw this episode's world from `rng` and apply it. `shot`: (direction x, direction y,
        kick time s) of the ball at `ball_xy`, for the shooter; None: no shooter."""
        clear = [(ball_xy[0], ball_xy[1], 0.35)]
        if keeper_xy is not None:
            clear.append((keeper_xy[0], keeper_xy[1], 0.6))
        if shot is not None:
            dx, dy, kick_t = shot
            sx, sy, _ = rb.shooter_start(ball_xy[0], ball_xy[1], dx, dy, kick_t)
            clear.append((sx, sy, 0.35))
            # The ball's path towards the goal stays open for the first metre (the shot must be
            # a shot), robots farther along may block it.
            for k in (0.5, 1.0):
                clear.append((ball_xy[0] + k * dx, ball_xy[1] + k * dy, 0.3))
            self._shot = (ball_xy[0], ball_xy[1], dx, dy, kick_t)
        else:
            self._shot = None
        w = draw_episode_world(
            self.params,
            self.n_robots,
            rng,
            self.field_half,
            self.carpet_half,
            self.goal_half_y,
            tuple(clear),
        )
        self.world = w
        self._placed = {}
        m = self.model
        m.light_diffuse[self._light] = w.light_rgb
        m.light_ambient[self._light] = (0.0, 0.0, 0.0)
        m.light_dir[self._light] = w.light_dir
        m.vis.headlight.ambient[:] = w.ambient_rgb
        m.vis.headlight.diffuse[:] = [0.1 * c for c in w.light_rgb]
        m.vis.headlight.specular[:] = [0.0, 0.0, 0.0]
        for g, c in zip(self._clutter, w.clutter, strict=True):
            m.geom_pos[g] = c[0:3]
            m.geom_size[g] = c[3:6]
            m.geom_rgba[g] = (*c[6:9], 1.0)
        for (g0, g1), s in zip(self._legs, w.spectators, strict=True):
            x, y = s[0], s[1]
            for g, off in ((g0, -0.1), (g1, 0.1)):
                m.geom_pos[g] = (x + off, y, 0.45)
                m.geom_rgba[g] = (*s[2:5], 1.0)
        for i in range(MAX_FIELD_ROBOTS):
            if i < len(w.robots):
                m.geom_rgba[self._jersey[i]] = [
                    float(v) for v in JERSEYS[w.robots[i].jersey].split()
                ]
        self.update(data, 0.0)
        import mujoco

        mujoco.mj_forward(m, data)
        return w

    def update(self, data: mujoco.MjData, t: float) -> None:
        """Move the robots to where they are at episode time `t` (s)."""
        self._updated_t = t
        w = self.world
        if w is None:
            return
        for i, slot in enumerate(self._robots):
            self._put(
                data,
                i,
                slot,
                rb.field_robot_state(w.robots[i].start, t) if i < len(w.robots) else None,
            )
        if self._shot is None:
            self._put(data, -1, self._shooter, None)
        else:
            bx, by, dx, dy, kt = self._shot
            self._put(data, -1, self._shooter, rb.shooter_state(t, kt, bx, by, dx, dy))

    def moving(self, t: float) -> bool:
        """Whether any robot moves at `t` (else `update` can be skipped)."""
        w = self.world
        if w is None:
            return False
        if any(r.start.activity == "walk" for r in w.robots):
            return True
        return self._shot is not None and t <= self._shot[4] + 1.2 * rb.KICK_SWING_S

    def data_reset(self) -> None:
        """The MjData was reset (every robot hidden again): the next `update` places all."""
        self._placed = {}
        self._updated_t = -math.inf

    def due(self, t: float) -> bool:
        """Whether `update_period_s` has passed since the last `update` (or time went back)."""
        return not (0.0 <= t - self._updated_t < self.update_period_s - 1e-9)

    def _put(
        self, data: mujoco.MjData, key: int, slot: list[int], state: rb.RobotState | None
    ) -> None:
        """Place the robot of `slot` in `state` (None: hidden) unless it already is."""
        if key in self._placed and self._placed[key] == state:
            return
        self._placed[key] = state
        if state is None:
            self._hide(data, slot)
        else:
            self._place(data, slot, state)

    @staticmethod
    def _place(data: mujoco.MjData, slot: list[int], state: rb.RobotState) -> None:
        for mid, (p, q) in zip(slot, rb.robot_parts(state), strict=True):
            data.mocap_pos[mid] = p
            data.mocap_quat[mid] = q

    @staticmethod
    def _hide(data: mujoco.MjData, slot: list[int]) -> None:
        for mid in slot:
            data.mocap_pos[mid] = _HIDDEN


def robot_obstacles(w: EpisodeWorld | None, t: float) -> list[tuple[float, float, float, float]]:
    """Upright cylinders (x, y, radius, height) approximating the field robots at `t`, for the
    vision truth's occlusion test (a fallen robot: a low one)."""
    out: list[tuple[float, float, float, float]] = []
    if w is None:
        return out
    for r in w.robots:
        s = rb.field_robot_state(r.start, t)
        if s.activity == "fallen":
            # Lying along its heading, centre about 0.25 m from the base.
            c, si = math.cos(s.theta), math.sin(s.theta)
            for k in (0.1, 0.25, 0.4):
                out.append((s.x - k * c, s.y - k * si, 0.08, 0.12))
        else:
            out.append((s.x, s.y, 0.09, 0.55))
    return out
