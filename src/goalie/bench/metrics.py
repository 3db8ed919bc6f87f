"""Save-rate metrics: pure functions over episode outcomes, the ONE definition that `bench
shots`, `sim`, `demo` and `run` all use (`score`).

Definitions (every shot is also run with no keeper on the field, its *baseline*):

- on target: the baseline scores.
- save: an on-target shot that ends `save` or `miss` (kept out). A `timeout` is never a save:
  timeouts are counted apart (`timeouts`, `timeouts_on_target`).
- own goal: a shot whose baseline does not score but which ends `goal` with the keeper.
- threats = on target + own goals; save rate = saves / threats (an own goal counts against the
  keeper like a goal conceded).
- false dive: a falling or blocking motion (`BLOCKING_MOTIONS`) started from 0.5 s before the
  kick on a shot whose baseline does not score; false-dive rate = false dives / such shots.
- wrong-side dive (counted apart, on every shot): a dive to one side while the baseline ball
  passes the keeper's line more than `WRONG_SIDE_MARGIN_M` to the other side of the keeper.
- failure (for the paired test): the shot is a threat and not a save."""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

DEFENCE_MOTIONS = frozenset({"dive_left", "dive_right", "plant", "squat", "sidestep"})
"""Motions whose start counts as the keeper's reaction."""
BLOCKING_MOTIONS = frozenset({"dive_left", "dive_right", "plant", "squat"})
"""Falling or blocking motions: started on a shot that would not score, a false dive."""
DIVES = BLOCKING_MOTIONS
DIVE_SIDE = {"dive_left": 1.0, "dive_right": -1.0}
"""Field-frame y direction of a side dive (the keeper faces the field, +x)."""
WRONG_SIDE_MARGIN_M = 0.10
"""A dive is to the wrong side when the ball passes farther than this on the other side, m."""
KEPT_OUT = frozenset({"save", "miss"})
SIGNIFICANCE = 0.01
"""The report marks paired differences with an exact McNemar p below this."""


def wilson_interval(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval for k successes of n."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


def mcnemar_exact(b: int, c: int) -> float:
    """Two-sided exact McNemar p-value for b and c discordant pairs (binomial(b + c, 1/2)
    tail, doubled, capped at 1), in exact integer arithmetic up to the final division."""
    if b < 0 or c < 0:
        raise ValueError("discordant counts must be >= 0")
    n = b + c
    if n == 0:
        return 1.0
    k = min(b, c)
    tail = sum(math.comb(n, i) for i in range(k + 1))
    p: float = 2 * tail / 2**n
    return min(1.0, p)


@dataclass(frozen=True)
class EpisodeSummary:
    """What the metrics need of one episode (picklable, JSON-able)."""

    index: int
    policy: str
    outcome: str
    touched: bool
    kick_time_s: float
    motions: tuple[tuple[float, str], ...]
    """(time, motion name) each time the active motion changed."""
    error: str = ""
    """The policy raised or returned garbage in this episode (a plug-in): the message."""

    @property
    def dived(self) -> bool:
        """A falling or blocking motion started from 0.5 s before the kick."""
        return any(
            name in BLOCKING_MOTIONS and t >= self.kick_time_s - 0.5 for t, name in self.motions
        )

    @property
    def reaction_s(self) -> float:
        """Kick to the start of the first defence motion; NaN if none."""
        for t, name in self.motions:
            if t >= self.kick_time_s and name in DEFENCE_MOTIONS:
                return t - self.kick_time_s
        return math.nan


def crossing_y(track: Sequence[tuple[float, float, float]], x_m: float) -> float:
    """y where a (t, x, y) ball track first passes x = x_m moving towards -x; NaN if never."""
    for (_, x0, y0), (_, x1, y1) in itertools.pairwise(track):
        if x0 >= x_m > x1:
            f = (x0 - x_m) / (x0 - x1)
            return y0 + f * (y1 - y0)
    return math.nan


def wrong_side_dive(
    motions: Sequence[tuple[float, str]],
    keeper_track: Sequence[tuple[float, float, float]],
    baseline_ball_track: Sequence[tuple[float, float, float]],
    margin_m: float = WRONG_SIDE_MARGIN_M,
) -> bool:
    """The first side dive went away from where the baseline ball passes the keeper: the
    keeper's (t, x, y) at the dive's start, the baseline track's y at that x."""
    dive = next(((t, n) for t, n in motions if n in DIVE_SIDE), None)
    if dive is None or not keeper_track:
        return False
    t_d, name = dive
    kt = min(keeper_track, key=lambda k: abs(k[0] - t_d))
    y = crossing_y(baseline_ball_track, kt[1])
    if not math.isfinite(y):
        return False
    return DIVE_SIDE[name] * (y - kt[2]) < -margin_m


def shot_failed(outcome: str, on_target: bool) -> bool:
    """A threat that was not kept out: a goal, an own goal, or an on-target timeout."""
    return outcome == "goal" or (on_target and outcome not in KEPT_OUT)


def failures(episodes: Sequence[EpisodeSummary], on_target: Sequence[bool]) -> list[bool]:
    """`shot_failed` per episode, in the given order."""
    return [shot_failed(e.outcome, on_target[e.index]) for e in episodes]


def shot_outcomes(episodes: Sequence[EpisodeSummary], n_shots: int) -> list[str]:
    """The outcome of shot i at index i (the JSON's `policies.<p>.outcomes`, which lets two
    runs' files be paired later); every shot must be present once."""
    out = [""] * n_shots
    for e in episodes:
        if not 0 <= e.index < n_shots or out[e.index]:
            raise ValueError(f"episode index {e.index} repeated or outside 0..{n_shots - 1}")
        out[e.index] = e.outcome
    if "" in out:
        raise ValueError(f"shot {out.index('')} has no episode")
    return out


@dataclass(frozen=True)
class PairedComparison:
    """Two policies (or one policy in two runs) on the same shots."""

    saves_a: int
    saves_b: int
    only_a_failed: int
    """Shots that a failed and b kept out."""
    only_b_failed: int
    mcnemar_p: float


def compare_paired(
    outcomes_a: Sequence[str], outcomes_b: Sequence[str], on_target: Sequence[bool]
) -> PairedComparison:
    """Saves of each and the exact McNemar p of the discordant shots."""
    if not len(outcomes_a) == len(outcomes_b) == len(on_target):
        raise ValueError(
            f"different shots: {len(outcomes_a)}, {len(outcomes_b)} outcomes, "
            f"{len(on_target)} on-target flags"
        )
    fa = [shot_failed(o, t) for o, t in zip(outcomes_a, on_target, strict=True)]
    fb = [shot_failed(o, t) for o, t in zip(outcomes_b, on_target, strict=True)]
    only_a = sum(1 for x, y in zip(fa, fb, strict=True) if x and not y)
    only_b = sum(1 for x, y in zip(fa, fb, strict=True) if y and not x)

    def saves(outs: Sequence[str]) -> int:
        return sum(1 for o, t in zip(outs, on_target, strict=True) if t and o in KEPT_OUT)

    return PairedComparison(
        saves(outcomes_a), saves(outcomes_b), only_a, only_b, mcnemar_exact(only_a, only_b)
    )


def score(
    episodes: Sequence[EpisodeSummary],
    on_target: Sequence[bool],
    bound_saves: int | None = None,
    wrong_side: Sequence[bool] | None = None,
) -> dict[str, object]:
    """Metrics of one policy's episodes (see the module docstring). `on_target[e.index]`: the
    shot scores with no keeper; `bound_saves`: the saves of the upper bound (hindsight, else
    oracle) for `oracle_ratio`; `wrong_side[k]`: episode k's dive went the wrong way."""
    shots = len(episodes)
    n_on = sum(on_target[e.index] for e in episodes)
    saves = sum(1 for e in episodes if on_target[e.index] and e.outcome in KEPT_OUT)
    goals = sum(1 for e in episodes if e.outcome == "goal")
    own_goals = sum(1 for e in episodes if not on_target[e.index] and e.outcome == "goal")
    threats = n_on + own_goals
    off = [e for e in episodes if not on_target[e.index]]
    false_dives = sum(1 for e in off if e.dived)
    reactions = [
        e.reaction_s for e in episodes if on_target[e.index] and not math.isnan(e.reaction_s)
    ]
    lo, hi = wilson_interval(saves, threats)
    return {
        "shots": shots,
        "on_target": n_on,
        "threats": threats,
        "saves": saves,
        "goals": goals,
        "own_goals": own_goals,
        "save_rate": saves / threats if threats else 0.0,
        "save_rate_ci": [lo, hi],
        "oracle_ratio": (saves / bound_saves if bound_saves else None),
        "false_dives": false_dives,
        "false_dive_rate": false_dives / len(off) if off else 0.0,
        "wrong_side_dives": sum(bool(w) for w in wrong_side) if wrong_side is not None else 0,
        "mean_reaction_s": sum(reactions) / len(reactions) if reactions else None,
        "timeouts": sum(1 for e in episodes if e.outcome == "timeout"),
        "timeouts_on_target": sum(
            1 for e in episodes if e.outcome == "timeout" and on_target[e.index]
        ),
        "errors": sum(1 for e in episodes if e.error),
    }


def policy_metrics(
    episodes: Sequence[EpisodeSummary], on_target: Sequence[bool], oracle_saves: int | None
) -> dict[str, object]:
    """`score` without wrong-side data (kept for callers of the old name)."""
    return score(episodes, on_target, oracle_saves)


def paired_p_values(
    fails: Mapping[str, Sequence[bool]],
) -> dict[str, dict[str, float]]:
    """Exact McNemar p for every ordered pair of policies run on the same shots (`fails[p][i]`:
    policy p failed shot i). The table is symmetric."""
    out: dict[str, dict[str, float]] = {p: {} for p in fails}
    names = list(fails)
    for a, b in itertools.combinations(names, 2):
        fa, fb = fails[a], fails[b]
        if len(fa) != len(fb):
            raise ValueError(f"policies {a} and {b} ran on different shots")
        only_a = sum(1 for x, y in zip(fa, fb, strict=True) if x and not y)
        only_b = sum(1 for x, y in zip(fa, fb, strict=True) if y and not x)
        p = mcnemar_exact(only_a, only_b)
        out[a][b] = p
        out[b][a] = p
    return out
