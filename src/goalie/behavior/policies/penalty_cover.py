"""The block motions' closed-loop cover of a penalty kick: the probability that a motion started
`lead` seconds before the ball reaches the keeper's y axis keeps out a ball crossing it at `y`,
measured by re-simulating penalty shots of tuning seeds with each motion at every start
(`scripts/penalty_cover.py`; docs/keeper-analysis.md section 14).

The reach tables (`MotionReach`) say how far a body reaches at a time, measured with probe balls;
against a real penalty the dynamic body's dive keeps out the balls 0.2-0.5 m out with a lead of
0.43 s but only half of them at 0.40 s (the table: full reach from 0.40 s), and the plant keeps
out 30-45 % of the balls 0.1-0.4 m out with a lead of 0.30-0.45 s (the table: 0.1 m). A table
holds, per motion kind (`plant`, `squat`, `dive`: the dive's y is positive towards its side),
the lead grid, the y bin edges and the share kept out per (lead, bin); a dive's bins on its far
side that were not measured are 0.

Data: `policies/data/penalty_cover_<body>.json` (one file per keeper body; none: no table)."""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import dataclass
from importlib import resources

from goalie.config.loader import ConfigError


@dataclass(frozen=True)
class CoverRows:
    """One motion kind's cover: `p[i][j]` for lead `lead_s[i]` and y in [`edges_m[j]`,
    `edges_m[j + 1]`)."""

    lead_s: tuple[float, ...]
    edges_m: tuple[float, ...]
    p: tuple[tuple[float, ...], ...]
    symmetric: bool
    """y is |y| (a plant, a squat); else signed towards the motion's side (a dive)."""

    def __post_init__(self) -> None:
        if len(self.lead_s) < 2 or any(b <= a for a, b in itertools.pairwise(self.lead_s)):
            raise ConfigError("penalty cover: lead_s must ascend, at least two")
        if any(b <= a for a, b in itertools.pairwise(self.edges_m)):
            raise ConfigError("penalty cover: edges_m must ascend")
        if len(self.p) != len(self.lead_s) or any(len(r) != len(self.edges_m) - 1 for r in self.p):
            raise ConfigError("penalty cover: p must be len(lead_s) x (len(edges_m) - 1)")
        if not all(0.0 <= v <= 1.0 for r in self.p for v in r):
            raise ConfigError("penalty cover: p outside [0, 1]")

    def at(self, lead_s: float, j: int) -> float:
        """Share kept out in bin `j` at `lead_s` (linear between grid leads, held beyond)."""
        ls = self.lead_s
        if not lead_s > ls[0]:  # also NaN
            return self.p[0][j]
        if lead_s >= ls[-1]:
            return self.p[-1][j]
        i = next(k for k in range(1, len(ls)) if ls[k] >= lead_s)
        f = (lead_s - ls[i - 1]) / (ls[i] - ls[i - 1])
        return self.p[i - 1][j] + f * (self.p[i][j] - self.p[i - 1][j])


def _phi(z: float) -> float:
    return 0.5 * math.erfc(-z / math.sqrt(2.0))


def cover_probability(rows: CoverRows, mu_m: float, sigma_m: float, lead_s: float) -> float:
    """P(kept out) for a crossing y ~ N(mu, sigma^2) in the table's frame (a dive's: positive
    towards its side) and the motion started `lead_s` before the ball's arrival."""
    if not (math.isfinite(mu_m) and math.isfinite(sigma_m)):
        return 0.0
    s = max(sigma_m, 1e-6)
    e = rows.edges_m
    p = 0.0
    for j in range(len(e) - 1):
        lo, hi = e[j], e[j + 1]
        mass = _phi((hi - mu_m) / s) - _phi((lo - mu_m) / s)
        if rows.symmetric:
            mass += _phi((-lo - mu_m) / s) - _phi((-hi - mu_m) / s)
        if mass > 1e-6:
            p += mass * rows.at(lead_s, j)
    return p


def lead_to_cover(rows: CoverRows, y_m: float, share: float = 0.5) -> float:
    """The shortest grid lead at which the bin of `y_m` is kept out at least `share` of the
    time; the lead of its best share if never."""
    e = rows.edges_m
    y = abs(y_m) if rows.symmetric else y_m
    j = max(0, min(len(e) - 2, next((k - 1 for k in range(1, len(e)) if y < e[k]), len(e) - 2)))
    col = [r[j] for r in rows.p]
    hit = next((t for t, v in zip(rows.lead_s, col, strict=True) if v >= share), None)
    if hit is not None:
        return hit
    return rows.lead_s[max(range(len(col)), key=lambda k: col[k])]


@dataclass(frozen=True)
class PenaltyCover:
    """Cover rows per motion kind; `rows_for` maps a motion name and a y to them."""

    kinds: dict[str, CoverRows]

    def rows_for(self, motion: str) -> tuple[CoverRows, float] | None:
        """(rows, the sign that turns a robot-frame y into the table's) for a motion; None if
        the table does not hold it (stand, walking)."""
        if motion in ("dive_left", "dive_right") and "dive" in self.kinds:
            return self.kinds["dive"], (1.0 if motion == "dive_left" else -1.0)
        if motion in self.kinds and motion != "dive":
            return self.kinds[motion], 1.0
        return None


def parse_cover(data: dict[str, object]) -> PenaltyCover:
    """A `PenaltyCover` from the JSON form (`kinds`: {name: {lead_s, edges_m, p, symmetric}})."""
    kinds = data.get("kinds")
    if not isinstance(kinds, dict) or not kinds:
        raise ConfigError("penalty cover: no 'kinds'")
    out = {}
    for name, k in kinds.items():
        try:
            out[str(name)] = CoverRows(
                tuple(float(v) for v in k["lead_s"]),
                tuple(float(v) for v in k["edges_m"]),
                tuple(tuple(float(v) for v in r) for r in k["p"]),
                bool(k["symmetric"]),
            )
        except (KeyError, TypeError, ValueError) as e:
            raise ConfigError(f"penalty cover: kind '{name}': {e}") from e
    return PenaltyCover(out)


def load_penalty_cover(body: str) -> PenaltyCover | None:
    """The shipped table of a keeper body ('dynamic', 'kinematic'); None if there is none."""
    f = resources.files("goalie.behavior.policies") / "data" / f"penalty_cover_{body}.json"
    if not f.is_file():
        return None
    return parse_cover(json.loads(f.read_text()))
