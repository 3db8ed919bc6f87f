"""`ours`: the defence decision by crossing point *and* time, committing as soon as waiting no
longer helps (issue 5, item 4; issue 20).

The shot prediction gives where the ball passes the keeper's y axis, y ~ N(mu, sigma^2), and
when, T ~ N(t_k, t_std^2). A motion started `d` seconds from now (plus `start_latency_s` and the
robot's own decision latency, `DefenceInputs.decision_latency_s`) covers the ball with
probability P(y within its reach at T - d), averaged over T (Gauss-Hermite nodes) with the
motions' real reach over time; its value is that probability times the probability of a goal,
minus `ground_cost_per_s` for every second it leaves the keeper on the ground (thesis §5.2).

Waiting: one look-ahead of `wait_s` (a cycle; the robot's frame period where that is longer).
Waiting shrinks the crossing's uncertainty (the part above `min_std_m` falls to `info_shrink`
of its variance), and the mean moves by what the
new data will say, mu' ~ N(mu, sigma^2 - sigma'^2); but every motion then has `wait_s` less
time. The policy waits while the expected value of the best motion chosen *after* waiting,
E[max_m V(m | mu', sigma', T - wait_s)], is at least the best value now minus `defer_margin`,
and commits otherwise (the preposterior rule: commit when the information to come is worth less
than the time it costs). With `lookahead_steps` k > 1 the same is judged for waiting 1 .. k
look-aheads (variance above the floor x `info_shrink`^j after j): the policy waits while any of
them is worth as much, since one cycle of data after a kick says little and three say a lot.

Just after a kick the ball model switches from resting to rolling and its first velocities are
poor. The policy can inflate both standard deviations by 1 + `early_inflation` on the first
rolling cycle, falling linearly to 1 over `early_s` (shipped: 0, not at all: measured over 100
shots per suite at the NAO's latency, the first estimates' errors are 0.57-0.73 of their
predicted stds; keeper-analysis.md section 9), and floors the time's at `min_time_std_s`.
The coverage is averaged over the arrival time at `time_nodes` Gauss-Hermite nodes
(`penalty_time_nodes` on a penalty kick).

Penalty kicks (the ball starts from rest on the penalty mark, the keeper on its line): the same
rule, with the crossing's estimate conditioned on the goal mouth widened by
`penalty_prior_margin_m` (a penalty is aimed at the goal, so an estimate beyond the posts is
noise: with `penalty_prior_truncate` the truncated normal's mean and std, else the mean clamped),
the goal probability at least `penalty_goal_probability` for the first
`penalty_goal_probability_s` of the track (keeper-analysis.md section 13), its own
`penalty_defer_margin`, and its own ground cost (after a penalty kick nothing follows that a
keeper on the ground would miss, so a plant or dive is not worse than a squat that reaches less),
and its own look-ahead depth, variance shrink and early inflation (`penalty_*`). A penalty
kick's goal probability is updated by the prior odds `penalty_on_target_odds` that it is on
target; with `penalty_closed_loop` its block motions are valued by the body's closed-loop
penalty cover (`penalty_cover`) instead of their reach tables (keeper-analysis.md section 14).

Falling motions need a threatening shot (goal probability at least `min_goal_probability_fall`)
and the keeper inside its penalty area (only there may it dive). Walking motions start at once
and aim at the crossing point."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType

import numpy as np

from goalie.behavior.defence_policy import DefenceInputs
from goalie.behavior.policies.common import ACTION_OF_MOTION, WALKING, coverage_probability
from goalie.behavior.policies.penalty_cover import (
    PenaltyCover,
    cover_probability,
    lead_to_cover,
)
from goalie.config.loader import ConfigError
from goalie.geometry.field import FieldGeometry
from goalie.representations.behavior import DefenceDecision
from goalie.representations.motion import MotionReach

PARAM_BOUNDS: Mapping[str, tuple[float, float]] = MappingProxyType(
    {
        "min_goal_probability": (0.0, 1.0),
        "min_goal_probability_fall": (0.0, 1.0),
        "ground_cost_per_s": (0.0, 1.0),
        "wait_s": (0.005, 0.5),
        "defer_margin": (-0.5, 0.5),
        "penalty_defer_margin": (-0.5, 0.5),
        "penalty_ground_cost_per_s": (0.0, 1.0),
        "penalty_min_time_std_s": (0.0, 1.0),
        "min_std_m": (0.001, 1.0),
        "min_time_std_s": (0.0, 1.0),
        "early_inflation": (0.0, 10.0),
        "early_s": (0.0, 1.0),
        "info_shrink": (0.0, 1.0),
        "start_latency_s": (0.0, 0.5),
        "max_time_s": (0.1, 10.0),
        "min_gain": (0.0, 1.0),
        "ball_radius_m": (0.0, 0.2),
        "max_ball_age_s": (0.0, 5.0),
        "penalty_prior_margin_m": (0.0, 2.0),
        "penalty_mark_radius_m": (0.0, 2.0),
        "deadline_z": (-3.0, 3.0),
        "penalty_deadline_z": (-3.0, 3.0),
        "deadline_max_time_std_s": (0.0, 10.0),
        "deadline_min_value": (0.0, 1.0),
        "lookahead_steps": (1.0, 10.0),
        "penalty_lookahead_steps": (1.0, 10.0),
        "penalty_info_shrink": (0.0, 1.0),
        "penalty_early_inflation": (0.0, 10.0),
        "time_nodes": (1.0, 15.0),
        "penalty_time_nodes": (1.0, 15.0),
        "penalty_prior_truncate": (0.0, 1.0),
        "penalty_deadline_max_time_std_s": (0.0, 10.0),
        "penalty_goal_probability": (0.0, 1.0),
        "penalty_goal_probability_s": (0.0, 10.0),
        "penalty_closed_loop": (0.0, 1.0),
        "penalty_on_target_odds": (1.0, 1000.0),
    }
)
"""Valid range of every parameter (inclusive); config/policy_ours.toml and `goalie tune`'s
search ranges must stay inside."""


_WHOLE = ("lookahead_steps", "time_nodes", "prior_truncate", "closed_loop")
"""Parameters (by the end of their name) that must be whole numbers."""


def gauss_nodes(n: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Gauss-Hermite nodes (in standard deviations) and weights (summing to 1) of N(0, 1)."""
    z, w = np.polynomial.hermite_e.hermegauss(n)
    return tuple(float(v) for v in z), tuple(float(v) for v in w / math.sqrt(2 * math.pi))


_MU_NODES = tuple(float(z) for z in np.polynomial.hermite_e.hermegauss(5)[0])
_MU_WEIGHTS = tuple(
    float(w) for w in np.polynomial.hermite_e.hermegauss(5)[1] / math.sqrt(2 * math.pi)
)


@dataclass(frozen=True)
class OursParams:
    """config/policy_ours.toml."""

    min_goal_probability: float
    """Below this probability of a goal, do nothing."""
    min_goal_probability_fall: float
    """A falling motion needs at least this probability of a goal."""
    ground_cost_per_s: float
    """Cost, in goals, of one second on the ground."""
    wait_s: float
    """The look-ahead: how much later the policy could decide instead (one cycle), s."""
    defer_margin: float
    """Wait while the expected value after waiting is at least the best now minus this."""
    penalty_defer_margin: float
    """`defer_margin` for a penalty kick."""
    penalty_ground_cost_per_s: float
    """`ground_cost_per_s` for a penalty kick (after a penalty, lying down costs nothing)."""
    penalty_min_time_std_s: float
    """`min_time_std_s` for a penalty kick, seconds."""
    min_std_m: float
    """Floor of the crossing point's standard deviation, metres."""
    min_time_std_s: float
    """Floor of the crossing time's standard deviation, seconds."""
    early_inflation: float
    """Both standard deviations are multiplied by 1 + this on the first rolling cycle."""
    early_s: float
    """... falling linearly to 1 over this many seconds of rolling."""
    info_shrink: float
    """Fraction of the crossing variance above `min_std_m` left after waiting `wait_s`."""
    start_latency_s: float
    """A motion chosen now starts this much later (motion engine tick), seconds."""
    max_time_s: float
    """A ball farther away in time than this is not defended yet, seconds."""
    min_gain: float
    """A motion must beat standing by this much value to be chosen."""
    ball_radius_m: float
    max_ball_age_s: float
    """The ball must have been seen within this time, seconds."""
    penalty_prior_margin_m: float
    """On a penalty kick the crossing's mean is clamped to the goal mouth widened by this, m."""
    penalty_mark_radius_m: float
    """A shot is a penalty kick when the ball started rolling this close to the penalty mark, m."""
    deadline_z: float
    """Commit at once when the arrival time's lower bound, t_k - this x its std, minus the start
    latency and one look-ahead, is less than the best motion needs to reach the crossing (inf:
    never by this rule; the look-ahead rule alone decides)."""
    penalty_deadline_z: float
    """`deadline_z` for a penalty kick."""
    deadline_max_time_std_s: float
    """The deadline's lower bound uses the arrival time's std up to this, seconds: a fresh
    track's time std is large, and its lower bound alone would commit on the first frames."""
    deadline_min_value: float
    """The deadline commits only to a motion worth at least this now (goal probability times
    coverage, minus the ground cost)."""
    lookahead_steps: float = 1.0
    """Waiting is judged `wait_s`, 2 x `wait_s`, ... up to this many look-aheads ahead (a whole
    number): the policy waits while deciding after any of them is worth at least the best now
    minus the margin. One look-ahead alone misses that the crossing's std halves over three
    cycles after a kick, so a plant bought on the first estimate looks as good as waiting."""
    penalty_lookahead_steps: float = 1.0
    """`lookahead_steps` for a penalty kick."""
    penalty_info_shrink: float = 0.6
    """`info_shrink` for a penalty kick."""
    penalty_early_inflation: float = 1.0
    """`early_inflation` for a penalty kick."""
    time_nodes: float = 3.0
    """Gauss-Hermite nodes over the arrival time (a whole number). The dive's reach jumps from
    0.21 m to 0.61 m within 0.05 s; three nodes spread about +-1.7 standard deviations (0.1-0.3 s
    on the first estimates) see that step only when the middle node crosses it, so a cycle of
    waiting looks free until it suddenly costs two thirds of the dive's cover."""
    penalty_time_nodes: float = 3.0
    """`time_nodes` for a penalty kick."""
    penalty_prior_truncate: float = 0.0
    """On a penalty kick, 1: the crossing's estimate N(mu, sigma^2) is conditioned on the goal
    mouth widened by `penalty_prior_margin_m` (the truncated normal's mean and std); 0: only its
    mean is clamped to that window (a whole number)."""
    penalty_deadline_max_time_std_s: float = math.inf
    """`deadline_max_time_std_s` for a penalty kick (inf: as it comes)."""
    penalty_goal_probability: float = 0.0
    """On a penalty kick the goal probability is taken as at least this (the kick is aimed at
    the goal; the prediction's first estimates, uncertain in speed and direction, say 0.1-0.5
    for shots that score, and a low value forbids the dive and makes standing look as good)."""
    penalty_goal_probability_s: float = 0.0
    """... for this long after the ball is first seen rolling, seconds (later estimates' goal
    probability is right, and a floor then dives for penalties that miss)."""
    penalty_on_target_odds: float = 1.0
    """On a penalty kick, the prior odds that the kick is on target (1: none): the goal
    probability p becomes k p / (k p + 1 - p). A first estimate pointing beyond a post with a
    wide spread says p 0.1-0.2 for shots that score (keeper-analysis.md section 14); one that
    misses by far stays low."""
    penalty_closed_loop: float = 0.0
    """On a penalty kick, 1: the block motions' cover is the body's closed-loop penalty table
    (`penalty_cover`: the share kept out per lead and crossing, re-simulated) where the policy
    has one, instead of the reach tables; 0: the reach tables (a whole number)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            lo, hi = PARAM_BOUNDS[f.name]
            v = getattr(self, f.name)
            if math.isinf(v) and f.name.endswith(("deadline_z", "max_time_std_s")):
                continue  # inf: the rule is off
            if not lo <= v <= hi:  # NaN fails too
                raise ConfigError(f"policy_ours: key '{f.name}' = {v} outside [{lo}, {hi}]")
            if f.name.endswith(_WHOLE) and v != round(v):
                raise ConfigError(f"policy_ours: key '{f.name}' = {v} is not a whole number")


def _covered(
    m: MotionReach,
    mu: float,
    s: float,
    tk: float,
    ts: float,
    delay: float,
    r: float,
    nodes: tuple[tuple[float, ...], tuple[float, ...]] = gauss_nodes(3),
    table: PenaltyCover | None = None,
    lead_shift: float = 0.0,
) -> float:
    """P(the motion started `delay` s from now covers y ~ N(mu, s^2) arriving at
    T ~ N(tk, ts^2)), averaged over T at the Gauss-Hermite `nodes`; from the closed-loop
    `table` where it holds the motion (its lead counts from the request reaching the motion
    engine: `lead_shift` s more than the motion's own time), else from the motion's reach."""
    rows = table.rows_for(m.name) if table is not None else None
    p = 0.0
    for z, w in zip(*nodes, strict=True):
        t = max(tk + ts * z, 0.0) - delay
        if rows is not None:
            p += w * cover_probability(rows[0], rows[1] * mu, s, max(t, 0.0) + lead_shift)
        else:
            p += w * coverage_probability(m, mu, s, max(t, 0.0), r)
    return p


def _norm_cdf(z: float) -> float:
    return 0.5 * math.erfc(-z / math.sqrt(2.0))


def _norm_pdf(z: float) -> float:
    return math.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi)


def truncated_normal(mu: float, s: float, lo: float, hi: float) -> tuple[float, float]:
    """Mean and standard deviation of N(mu, s^2) conditioned on [lo, hi] (lo < hi). Where the
    window holds almost none of its mass, the nearer edge with no spread."""
    if s <= 0.0:
        return min(max(mu, lo), hi), 0.0
    a, b = (lo - mu) / s, (hi - mu) / s
    mass = _norm_cdf(b) - _norm_cdf(a)
    if mass < 1e-9:
        return (lo if mu < lo else hi), 0.0
    pa, pb = _norm_pdf(a), _norm_pdf(b)
    d = (pa - pb) / mass
    var = 1.0 + (a * pa - b * pb) / mass - d * d
    return mu + s * d, s * math.sqrt(max(var, 0.0))


def time_to_reach(m: MotionReach, y_abs_m: float, ball_radius_m: float) -> float:
    """Seconds after its start until the motion first reaches a ball centre `y_abs_m` to its
    side (the ball radius widens the reach); its time to full reach if it never gets there."""
    ts, rs = m.times_s, m.lateral_reach_m
    need = y_abs_m - ball_radius_m
    if rs[0] >= need:
        return ts[0]
    for i in range(1, len(ts)):
        if rs[i] >= need:
            f = (need - rs[i - 1]) / (rs[i] - rs[i - 1])
            return ts[i - 1] + f * (ts[i] - ts[i - 1])
    top = max(rs)
    return next(t for t, r in zip(ts, rs, strict=True) if r >= top)


class OursPolicy:
    name = "ours"

    def __init__(
        self,
        params: OursParams,
        field: FieldGeometry | None = None,
        penalty_cover: PenaltyCover | None = None,
    ) -> None:
        self.params = params
        self.field = field
        self.penalty_cover = penalty_cover
        """The body's closed-loop penalty cover (`penalty_closed_loop`); None: none."""
        self._t_nodes = gauss_nodes(round(params.time_nodes))
        self._penalty_t_nodes = gauss_nodes(round(params.penalty_time_nodes))
        self._rolling_since: float | None = None
        self._rest_field_xy: tuple[float, float] | None = None
        self._penalty = False
        self.candidates: dict[str, float] = {}
        """The last decision's value of each allowed motion now (goal probability x cover minus
        the ground cost; 'later': the best value after waiting), for traces."""

    @property
    def penalty_kick(self) -> bool:
        """The ball now rolling started from rest on the own penalty mark."""
        return self._penalty

    def reset(self) -> None:
        self._rolling_since = None
        self._rest_field_xy = None
        self._penalty = False

    def _track(self, inputs: DefenceInputs, rolling: bool) -> float:
        """Seconds since the ball started rolling (this cycle: 0); remembers whether it started
        from the penalty mark."""
        p, b = self.params, inputs.ball
        if not rolling:
            self._rolling_since = None
            self._penalty = False
            if b.valid and b.resting:
                self._rest_field_xy = (b.field_position.x, b.field_position.y)
            return math.inf
        if self._rolling_since is None:
            self._rolling_since = inputs.time_s
            self._penalty = False
            if self.field is not None and self._rest_field_xy is not None:
                mark = self.field.penalty_mark(own=True)
                rx, ry = self._rest_field_xy
                self._penalty = math.hypot(rx - mark.x, ry - mark.y) <= p.penalty_mark_radius_m
        return inputs.time_s - self._rolling_since

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        p = self.params
        self.candidates = {}
        ball, shot = inputs.ball, inputs.shot
        fresh = ball.valid and inputs.time_s - ball.time_last_seen_s <= p.max_ball_age_s
        mu, t_k = shot.keeper_crossing_y_m, shot.time_to_keeper_s
        crossing = fresh and math.isfinite(mu) and math.isfinite(t_k) and not ball.resting
        age = self._track(inputs, crossing)
        if not fresh:
            return DefenceDecision("none", reason="ours: no ball")
        penalty = self._penalty and self.field is not None
        g = shot.goal_probability
        if penalty and p.penalty_on_target_odds != 1.0:
            k = p.penalty_on_target_odds
            g = k * g / (k * g + 1.0 - g) if g > 0.0 else 0.0
        if penalty and age <= p.penalty_goal_probability_s:
            # a penalty kick is aimed at the goal; its first estimates' speed and direction are
            # so uncertain that the prediction says 0.1-0.5 for shots that score
            g = max(g, p.penalty_goal_probability)
        if g < p.min_goal_probability or not crossing:
            return DefenceDecision("none", reason=f"ours: no threat (p_goal {g:.2f})")
        if t_k > p.max_time_s:
            return DefenceDecision("none", reason=f"ours: ball {t_k:.2f} s away")
        infl = 1.0
        if p.early_s > 0.0:
            early = p.penalty_early_inflation if penalty else p.early_inflation
            infl += early * max(0.0, 1.0 - age / p.early_s)
        sigma = max(shot.keeper_crossing_std_m * infl, p.min_std_m)
        t_std = shot.time_to_keeper_std_s if math.isfinite(shot.time_to_keeper_std_s) else 0.0
        margin, ground_cost, t_floor = p.defer_margin, p.ground_cost_per_s, p.min_time_std_s
        deadline_z, t_cap = p.deadline_z, p.deadline_max_time_std_s
        steps, shrink = round(p.lookahead_steps), p.info_shrink
        t_nodes = self._t_nodes
        table: PenaltyCover | None = None
        if penalty and self.field is not None:
            if p.penalty_closed_loop:
                table = self.penalty_cover
            t_nodes = self._penalty_t_nodes
            margin, ground_cost = p.penalty_defer_margin, p.penalty_ground_cost_per_s
            deadline_z = p.penalty_deadline_z
            steps, shrink = round(p.penalty_lookahead_steps), p.penalty_info_shrink
            t_floor = p.penalty_min_time_std_s
            lim = self.field.dims.goal_inner_width_m / 2.0 + p.penalty_prior_margin_m
            if p.penalty_prior_truncate:
                mu, sigma = truncated_normal(mu, sigma, -lim, lim)
                sigma = max(sigma, p.min_std_m)
            else:
                mu = min(max(mu, -lim), lim)
            t_cap = p.penalty_deadline_max_time_std_s
        t_std = max(t_std * infl, t_floor)
        # The robot's own delay (frame delivery, computation, pick-up) comes before the motion's.
        r, lat = p.ball_radius_m, p.start_latency_s + inputs.decision_latency_s
        wait = max(p.wait_s, inputs.frame_period_s)
        allowed = [
            m
            for m in inputs.motions
            if m.name in ACTION_OF_MOTION
            and not (
                m.falls and (g < p.min_goal_probability_fall or not inputs.in_own_penalty_area)
            )
        ]
        blocks = [m for m in allowed if m.name not in WALKING]

        def value(m: MotionReach, mu_: float, s_: float, delay: float) -> float:
            cover = _covered(
                m, mu_, s_, t_k, t_std, delay + lat, r, t_nodes, table, p.start_latency_s
            )
            return g * cover - ground_cost * m.ground_time_s

        now = {m.name: value(m, mu, sigma, 0.0) for m in allowed}
        self.candidates = dict(now)
        stand_v = now.get("stand", 0.0)
        best = max(allowed, key=lambda m: now[m.name], default=None)
        if best is None or best.name == "stand" or now[best.name] <= stand_v + p.min_gain:
            return DefenceDecision("none", reason=f"ours: standing covers (v {stand_v:.2f})")
        action = ACTION_OF_MOTION[best.name]
        why = f"ours: {best.name} v {now[best.name]:.2f}, p_goal {g:.2f}, t {t_k:.2f} s"
        if best.name in WALKING:
            return DefenceDecision(action, target_y_m=mu, reason=why)
        # Out of time: a later start would leave the best motion too little time to get there
        # (the arrival's lower bound), so what waiting would tell comes too late to use.
        if math.isfinite(deadline_z) and now[best.name] >= p.deadline_min_value:
            left = t_k - deadline_z * min(t_std, t_cap) - lat - wait
            rows = table.rows_for(best.name) if table is not None else None
            need = (
                time_to_reach(best, abs(mu), r)
                if rows is None
                else lead_to_cover(rows[0], rows[1] * mu) - p.start_latency_s
            )
            if left < need:
                return DefenceDecision(action, target_y_m=mu, reason=f"{why}, deadline")
        # The value of deciding k look-aheads later, on better data (k = 1 .. steps): wait
        # while any of them is worth about as much as the best motion now.
        floor2 = p.min_std_m**2
        best_now = now[best.name]
        later = -math.inf
        for k in range(1, steps + 1):
            s_next = math.sqrt(floor2 + max(sigma**2 - floor2, 0.0) * shrink**k)
            spread = math.sqrt(max(sigma**2 - s_next**2, 0.0))
            later_k = 0.0
            for z, w in zip(_MU_NODES, _MU_WEIGHTS, strict=True):
                mu_z = mu + spread * z
                later_k += w * max(value(m, mu_z, s_next, k * wait) for m in blocks)
            later = max(later, later_k)
            self.candidates["later"] = later
            if later >= best_now - margin:
                return DefenceDecision(
                    "none", reason=f"ours: wait ({best.name} {best_now:.2f}, later {later:.2f})"
                )
        return DefenceDecision(action, target_y_m=mu, reason=why)
