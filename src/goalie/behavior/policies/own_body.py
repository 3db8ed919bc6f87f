"""The `<peer>@own-body` profiles: a peer's rules with its team's published motion timings
(FACTS §4) as if it had its own body, against the default profile (its rules on our motions).

Our motions are played slower or faster so that each reaches its widest cover at the team's
published time (a uniform time scale of the motion's keyframes; the reach over time the policy
sees is scaled alike). The lateral reach stays our body's: our simulated NAO cannot stretch to
Nao Devils' 700 mm, and a team's reach numbers are already in its rules' thresholds.

| profile | motion: time to full reach (FACTS §4 / §5 details) |
|---|---|
| bhuman@own-body | dives 0.5 s (keeperJump `timeForJump`), squat 0.353 s (genuflect) |
| hulks@own-body | dives 0.4 s (keeper_jump keyframe) |
| naodevils@own-body | no published timing: our timing (block 300 mm, dive 700 mm are reach only) |
| runswift@own-body | plant 0.9 s (`goalieCentre`: 3 x 300 ms, then a 1.2 s hold) |
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from goalie.representations.motion import MotionReach

SUFFIX = "@own-body"

OWN_BODY_TIMES_S: Mapping[str, Mapping[str, float]] = MappingProxyType(
    {
        "bhuman": MappingProxyType({"dive_left": 0.5, "dive_right": 0.5, "squat": 0.353}),
        "hulks": MappingProxyType({"dive_left": 0.4, "dive_right": 0.4}),
        "naodevils": MappingProxyType({}),
        "runswift": MappingProxyType({"plant": 0.9}),
    }
)
"""Team -> motion -> seconds from the motion's start to its widest cover."""


def time_to_full_reach(m: MotionReach, frac: float = 0.98) -> float:
    """Seconds until the motion first covers `frac` of its widest reach."""
    top = max(m.lateral_reach_m)
    for t, r in zip(m.times_s, m.lateral_reach_m, strict=True):
        if r >= frac * top:
            return t
    return m.times_s[-1]


def time_scales(team: str, reaches: tuple[MotionReach, ...]) -> dict[str, float]:
    """Motion name -> factor on its keyframe durations for `team`'s published timing."""
    out: dict[str, float] = {}
    for m in reaches:
        want = OWN_BODY_TIMES_S.get(team, {}).get(m.name)
        if want is None:
            continue
        have = time_to_full_reach(m)
        if have > 1e-6:
            out[m.name] = want / have
    return out


def scale_reach(m: MotionReach, k: float) -> MotionReach:
    """The reach of `m` played `k` times as long (the same sweep at scaled times)."""
    span = m.times_s[-1]
    return dataclasses.replace(
        m,
        times_s=tuple(t * k for t in m.times_s),
        duration_s=m.duration_s + (k - 1.0) * span,
    )


def scale_motion(m: Any, k: float) -> Any:
    """A keyframe motion (`motion.keyframes.MotionData`) with every keyframe `k` times as long."""
    frames = tuple(dataclasses.replace(f, duration_s=f.duration_s * k) for f in m.keyframes)
    return dataclasses.replace(m, keyframes=frames)


def split_name(name: str) -> tuple[str, bool]:
    """('hulks', True) for 'hulks@own-body'; (name, False) otherwise."""
    if name.endswith(SUFFIX):
        return name[: -len(SUFFIX)], True
    return name, False
