"""A stand-in table of defence-motion reaches, built from the numbers in FACTS §4, for tests and
benchmarks until the motion data files publish their own (`goalie.motion.reach.
load_motion_reaches()`, issue 6). Lateral reach excludes the ball radius, as `MotionReach` says.

| motion | source (FACTS §4) |
|---|---|
| stand | B-Human: standing covers 60 mm |
| squat | B-Human genuflect: ≈ 353 ms, covers ≈ 200 mm; thesis §4.3.3 (short range, no impact) |
| plant | HULKs wide stance ≤ 0.25 m, Nao Devils block 300 mm; thesis §4.3.2 (medium range) |
| dive_left/right | B-Human keeperJump: 500 ms to hold the ball, 600 mm; HULKs 0.4 s; §4.3.1 |
| sidestep | B-Human walkRadius 250 mm at 0.3 s to 500 mm at 1.4 s; nothing before 0.2 s |
| walk | a sideways walk at 0.2 m/s (our assumption, NAO walk speed) |

Ground and duration times (a dive costs seconds on the ground, thesis §5.2) are our estimates."""

from __future__ import annotations

from goalie.representations.motion import MotionReach


def default_reaches() -> tuple[MotionReach, ...]:
    """The stand-in reaches (see the module docstring)."""
    return (
        MotionReach("stand", "both", (0.0,), (0.06,), 0.0, 0.0, 0.0, False),
        MotionReach("squat", "both", (0.0, 0.353), (0.06, 0.20), 0.0, 1.2, 0.0, False),
        MotionReach("plant", "both", (0.0, 0.4), (0.06, 0.30), 0.0, 2.5, 1.5, True),
        MotionReach("dive_left", "left", (0.0, 0.25, 0.5), (0.0, 0.3, 0.6), 0.1, 4.0, 3.0, True),
        MotionReach("dive_right", "right", (0.0, 0.25, 0.5), (0.0, 0.3, 0.6), 0.1, 4.0, 3.0, True),
        MotionReach(
            "sidestep", "both", (0.0, 0.2, 0.3, 1.4), (0.06, 0.06, 0.25, 0.5), 0.0, 1.4, 0.0, False
        ),
        MotionReach(
            "walk", "both", (0.0, 1.0, 2.0, 3.0), (0.06, 0.26, 0.46, 0.66), 0.0, 3.0, 0.0, False
        ),
    )
