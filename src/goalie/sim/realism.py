"""The realistic world (`sim.world = "realistic"`): what the keeper's eyes face on a real
field, generated from a seed (FACTS-NAO §7).

- `WorldParams` (config `world.toml`): the hall-like ranges of light, the surroundings, the
  camera's imperfections and the pose estimate's errors; checked on load (one clear error).
- `soccer_ball_mesh`: the SPL ball's black-and-white print (the truncated icosahedron's twelve
  black pentagons) as a sphere mesh with a two-texel texture, made here, not read from a file.
- `world_mjcf`: assets and static bodies of the realistic world (surroundings, robot slots,
  hall lights) that `build_mjcf` adds.
- `EpisodeWorld` / `draw_episode_world`: the per-episode draw (light, clutter, robots),
  seeded: the same seed gives the same world, hence the same frames."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from goalie.config.loader import ConfigError
from goalie.sim import robots as rb

MAX_FIELD_ROBOTS = 4
"""Robots on the field besides the keeper and the shooter."""
N_CLUTTER = 14
"""Boxes beyond the carpet (tables, bags, chairs, legs): moved and recoloured per episode."""
N_SPECTATORS = 10
"""Pairs of legs standing behind the carpet's border."""

JERSEYS = {
    # Primary colours of typical SPL jerseys (rules: non-shiny, over half the torso's area).
    "blue": "0.12 0.22 0.75 1",
    "red": "0.78 0.12 0.12 1",
    "black": "0.08 0.08 0.09 1",
    "yellow": "0.9 0.8 0.1 1",
}


@dataclass(frozen=True)
class WorldParams:
    """Ranges the realistic world draws from per episode (config `world.toml`)."""

    light_intensity: tuple[float, float]
    """Diffuse strength of the hall light, relative (1: the clean world's), min and max."""
    ambient: tuple[float, float]
    """Ambient light, relative, min and max."""
    colour_temperature_k: tuple[float, float]
    """The light's colour temperature, kelvin (halls: 3000 K halogen .. 6500 K daylight)."""
    light_elevation_deg: tuple[float, float]
    """The main light's elevation above the horizon, degrees."""
    shadows: bool
    """Robots and the ball cast shadows (costs render time)."""
    shadow_size: int
    """Shadow map size, texels."""
    field_robots: int
    """Other robots on the field (team-mates and opponents), 0..4; `sim.robots` overrides."""
    robot_positions: tuple[tuple[float, float], ...]
    """Fixed (x, y) field positions, metres, for the first robots instead of random ones."""
    ball_texture_file: str
    """"": the procedural SPL print; else a PNG whose mean colour tints it (must load)."""
    noise_std: tuple[float, float]
    """Sensor noise of the luma, grey levels (0..255), min and max per episode."""
    exposure_s: tuple[float, float]
    """Exposure time (motion blur), seconds, min and max per episode."""
    readout_upper_s: float
    """Rolling-shutter read-out time of the upper camera, top row to bottom (FACTS-NAO §3)."""
    readout_lower_s: float
    """The lower camera's, seconds."""
    auto_exposure_rate: float
    """Fraction of the brightness error the auto exposure corrects per frame, 0..1."""
    auto_exposure_target: float
    """Mean luma the auto exposure aims at, 0..1."""
    white_balance_error: float
    """Standard deviation of the white balance's residual per-channel gain error, relative."""
    white_balance_drift: float
    """Standard deviation of its change per frame (a random walk), relative."""
    encoder_noise_rad: float
    """Standard deviation of a head joint's measured angle about the true one, rad."""
    imu_tilt_bias_rad: float
    """Standard deviation of the IMU tilt estimate's per-episode bias (roll, pitch), rad."""
    imu_tilt_noise_rad: float
    """Standard deviation of its per-frame noise, rad."""
    image_latency_ticks: int
    """Motion ticks (6.7 ms each) between an image's exposure and its delivery, >= 1."""

    def __post_init__(self) -> None:
        def rng(name: str, lo: float, hi: float) -> None:
            a, b = getattr(self, name)
            if not (lo <= a <= b <= hi):
                raise ConfigError(
                    f"world.{name} = [{a}, {b}] out of range: need {lo} <= min <= max <= {hi}"
                )

        rng("light_intensity", 0.2, 2.0)
        rng("ambient", 0.0, 1.0)
        rng("colour_temperature_k", 2000.0, 10000.0)
        rng("light_elevation_deg", 10.0, 90.0)
        rng("noise_std", 0.0, 30.0)
        rng("exposure_s", 0.0, 0.033)

        def one(name: str, lo: float, hi: float) -> None:
            v = getattr(self, name)
            if not (lo <= v <= hi):
                raise ConfigError(f"world.{name} = {v} out of range [{lo}, {hi}]")

        one("shadow_size", 0, 8192)
        one("field_robots", 0, MAX_FIELD_ROBOTS)
        one("readout_upper_s", 0.0, 0.1)
        one("readout_lower_s", 0.0, 0.1)
        one("auto_exposure_rate", 0.0, 1.0)
        one("auto_exposure_target", 0.1, 0.9)
        one("white_balance_error", 0.0, 0.3)
        one("white_balance_drift", 0.0, 0.05)
        one("encoder_noise_rad", 0.0, 0.05)
        one("imu_tilt_bias_rad", 0.0, 0.1)
        one("imu_tilt_noise_rad", 0.0, 0.1)
        one("image_latency_ticks", 1, 20)
        if self.ball_texture_file:
            check_texture(self.ball_texture_file)


def check_texture(path: str) -> NDArray[np.uint8]:
    """The image at `path` (RGB), or a ConfigError naming why it cannot load."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"world.ball_texture_file: {path} not found")
    import cv2

    img = cv2.imread(str(p), cv2.IMREAD_COLOR)
    if img is None or img.size == 0:
        raise ConfigError(f"world.ball_texture_file: {path} is not a readable image")
    return np.ascontiguousarray(img[:, :, ::-1])


# --- light -------------------------------------------------------------------------------------
_KELVIN_RGB = (
    # Approximate sRGB colour of a black body, normalised to its largest channel.
    (2000.0, (1.0, 0.54, 0.17)),
    (3000.0, (1.0, 0.71, 0.42)),
    (4000.0, (1.0, 0.82, 0.64)),
    (5000.0, (1.0, 0.89, 0.81)),
    (6500.0, (1.0, 0.97, 0.98)),
    (8000.0, (0.89, 0.92, 1.0)),
    (10000.0, (0.79, 0.85, 1.0)),
)


def kelvin_rgb(kelvin: float) -> tuple[float, float, float]:
    """Relative RGB of light at a colour temperature (linear interpolation of a table)."""
    ks = [k for k, _ in _KELVIN_RGB]
    k = min(max(kelvin, ks[0]), ks[-1])
    out = []
    for c in range(3):
        out.append(float(np.interp(k, ks, [rgb[c] for _, rgb in _KELVIN_RGB])))
    return out[0], out[1], out[2]


# --- the ball's print ----------------------------------------------------------------------------
def _icosahedron() -> tuple[NDArray[np.float64], list[tuple[int, int, int]]]:
    p = (1 + math.sqrt(5)) / 2
    v = np.array(
        [
            [-1, p, 0], [1, p, 0], [-1, -p, 0], [1, -p, 0],
            [0, -1, p], [0, 1, p], [0, -1, -p], [0, 1, -p],
            [p, 0, -1], [p, 0, 1], [-p, 0, -1], [-p, 0, 1],
        ],
        float,
    )  # fmt: skip
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = [
        (0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11),
        (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
        (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
        (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1),
    ]  # fmt: skip
    return v, f


def in_pentagon(dirs: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Which unit directions (N, 3) fall on one of the twelve black pentagons of a football
    (a truncated icosahedron: the pentagon around each icosahedron vertex has its corners a
    third of the way along the vertex's five edges)."""
    v, faces = _icosahedron()
    out = np.zeros(len(dirs), bool)
    for i in range(12):
        nbrs = sorted({j for f in faces if i in f for j in f if j != i})
        c = v[i]
        # Gnomonic projection onto the tangent plane at the vertex: pentagon edges stay straight.
        d = dirs @ c
        ok = d > 0.5
        t = dirs[ok] / d[ok, None] - c
        corners = []
        for j in nbrs:
            q = c + (v[j] - c) / 3.0
            corners.append(q / (q @ c) - c)
        inside = np.ones(len(t), bool)
        # A convex polygon: inside every edge's half-plane (edges between angularly adjacent
        # corners; the apothem direction is the edge midpoint's).
        ang = [math.atan2(float(k @ _tangent(c, 1)), float(k @ _tangent(c, 0))) for k in corners]
        order = np.argsort(ang)
        ring = [corners[k] for k in order]
        for a, b in zip(ring, ring[1:] + ring[:1], strict=True):
            m = (a + b) / 2
            n = m / np.linalg.norm(m)
            inside &= t @ n <= float(m @ n)
        idx = np.flatnonzero(ok)
        out[idx[inside]] = True
    return out


def _tangent(c: NDArray[np.float64], k: int) -> NDArray[np.float64]:
    a = np.array([0.0, 0.0, 1.0]) if abs(c[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(c, a)
    u /= np.linalg.norm(u)
    return u if k == 0 else np.cross(c, u)


def soccer_ball_mesh(radius_m: float, subdivisions: int = 4) -> tuple[str, str, str, str]:
    """(vertex, normal, texcoord, face) attribute texts of an MJCF mesh: an icosphere whose
    triangles are black on the pentagons, white elsewhere (texcoords into a 2 x 1 texture:
    (0.25, 0.25) a black texel, (0.75, 0.25) a white one). Each triangle has its own three vertices
    (the texcoord is per vertex); the normals are the sphere's, so it shades smoothly."""
    v, faces = _icosahedron()
    verts = [tuple(x) for x in v]
    tris = list(faces)

    def mid(cache: dict[tuple[int, int], int], a: int, b: int) -> int:
        key = (min(a, b), max(a, b))
        if key not in cache:
            m = (np.array(verts[a]) + np.array(verts[b])) / 2
            m /= np.linalg.norm(m)
            verts.append(tuple(m))
            cache[key] = len(verts) - 1
        return cache[key]

    for _ in range(subdivisions):
        cache: dict[tuple[int, int], int] = {}
        new = []
        for a, b, c in tris:
            ab, bc, ca = mid(cache, a, b), mid(cache, b, c), mid(cache, c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        tris = new
    vv = np.array(verts)
    tri = np.array(tris)
    cent = vv[tri].mean(axis=1)
    cent /= np.linalg.norm(cent, axis=1, keepdims=True)
    black = in_pentagon(cent)
    corners = vv[tri].reshape(-1, 3)
    uvs = np.repeat(np.where(black, 0.25, 0.75), 3)
    pos = corners * radius_m
    vtxt = " ".join(f"{x:.5f}" for x in pos.ravel())
    ntxt = " ".join(f"{x:.4f}" for x in corners.ravel())
    ttxt = " ".join(f"{u:.2f} 0.25" for u in uvs)
    ftxt = " ".join(str(i) for i in range(len(corners)))
    return vtxt, ntxt, ttxt, ftxt


def ball_print_rgb(texture_file: str) -> tuple[str, str]:
    """The (black, white) texel colours, "r g b" in 0..255 MJCF builtin terms 0..1."""
    if not texture_file:
        return "0.04 0.04 0.04", "0.93 0.93 0.93"
    img = check_texture(texture_file).reshape(-1, 3).astype(float) / 255.0
    luma = img @ np.array([0.299, 0.587, 0.114])
    dark = img[luma <= np.median(luma)].mean(axis=0)
    light = img[luma > np.median(luma)].mean(axis=0) if (luma > np.median(luma)).any() else dark
    return " ".join(f"{c:.3f}" for c in dark), " ".join(f"{c:.3f}" for c in light)


# --- static MJCF of the realistic world -----------------------------------------------------
def world_assets(params: WorldParams) -> str:
    black, white = ball_print_rgb(params.ball_texture_file)
    return f"""
    <texture name="ball_print" type="2d" builtin="checker" rgb1="{black}" rgb2="{white}"
             width="4" height="4"/>
    <texture name="net_tex" type="2d" builtin="flat" rgb1="0.3 0.3 0.3" mark="edge"
             markrgb="0.95 0.95 0.95" width="16" height="16"/>
    <material name="ball_print" texture="ball_print" specular="0.15" shininess="0.2"/>
    <material name="nao_shell" rgba="0.5 0.5 0.52 1" specular="0.4" shininess="0.4"/>
    <material name="nao_dark" rgba="0.25 0.27 0.28 1" specular="0.5" shininess="0.5"/>
    <material name="wall" rgba="0.7 0.7 0.68 1" specular="0"/>
    <material name="floor" rgba="0.45 0.42 0.38 1" specular="0"/>
    <material name="window" rgba="0.85 0.9 1.0 1" emission="0.6" specular="0"/>
    <material name="clutter" rgba="0.5 0.5 0.5 1" specular="0.1"/>
    <material name="net_mesh" texture="net_tex" texrepeat="25 25" texuniform="true"
              rgba="1 1 1 0.55" specular="0"/>"""


def ball_visual(radius_m: float) -> str:
    v, n, t, f = soccer_ball_mesh(radius_m)
    return f'<mesh name="ball_mesh" vertex="{v}" normal="{n}" texcoord="{t}" face="{f}"/>'


HALL_HALF = (7.5, 5.5)
"""Half extents of the hall's walls around the field centre, metres."""


def world_bodies(carpet_half: tuple[float, float], shadows: bool) -> str:
    """Hall floor, walls with windows, clutter and spectators' legs (placed per episode), the
    robot slots, and the hall light (its colour and direction set per episode)."""
    hx, hy = HALL_HALF
    out = [
        f'<geom name="hall_floor" type="plane" size="{hx} {hy} 0.1" pos="0 0 -0.002" '
        'material="floor" contype="0" conaffinity="0"/>',
    ]
    for name, pos, size in (
        ("wall_n", (0, hy, 1.5), (hx, 0.05, 1.5)),
        ("wall_s", (0, -hy, 1.5), (hx, 0.05, 1.5)),
        ("wall_e", (hx, 0, 1.5), (0.05, hy, 1.5)),
        ("wall_w", (-hx, 0, 1.5), (0.05, hy, 1.5)),
    ):
        out.append(
            f'<geom name="{name}" type="box" material="wall" pos="{pos[0]} {pos[1]} {pos[2]}" '
            f'size="{size[0]} {size[1]} {size[2]}" contype="0" conaffinity="0"/>'
        )
    for i, (x, y, sx, sy) in enumerate(
        [(-3.0, hy - 0.06, 1.0, 0.01), (3.0, hy - 0.06, 1.0, 0.01), (0.0, -hy + 0.06, 1.5, 0.01),
         (-hx + 0.06, 1.5, 0.01, 1.0), (-hx + 0.06, -1.5, 0.01, 1.0)]
    ):  # fmt: skip
        out.append(
            f'<geom name="window_{i}" type="box" material="window" pos="{x} {y} 1.7" '
            f'size="{sx} {sy} 0.6" contype="0" conaffinity="0"/>'
        )
    for i in range(N_CLUTTER):
        out.append(
            f'<geom name="clutter_{i}" type="box" material="clutter" pos="0 0 -3" '
            f'size="0.2 0.2 0.2" contype="0" conaffinity="0"/>'
        )
    for i in range(N_SPECTATORS):
        for leg in (0, 1):
            out.append(
                f'<geom name="spectator_{i}_{leg}" type="capsule" material="clutter" '
                f'pos="0 0 -3" size="0.07 0.4" contype="0" conaffinity="0"/>'
            )
    out.append(rb.robot_mjcf("shooter_", JERSEYS["red"], collide=True, kicker_legs_collide=False))
    for i in range(MAX_FIELD_ROBOTS):
        out.append(rb.robot_mjcf(f"robot{i}_", JERSEYS["blue"], True, True))
    out.append(
        '<light name="hall" directional="true" pos="0 0 10" dir="0 0 -1" diffuse="0.5 0.5 0.5" '
        f'specular="0.1 0.1 0.1" castshadow="{"true" if shadows else "false"}"/>'
    )
    return "\n    ".join(out)


# --- per-episode draw ---------------------------------------------------------------------------
@dataclass(frozen=True)
class FieldRobot:
    start: rb.RobotState
    jersey: str
    """A key of `JERSEYS`."""


@dataclass(frozen=True)
class EpisodeWorld:
    """One episode's realistic world (everything drawn from its seed)."""

    light_rgb: tuple[float, float, float]
    """Diffuse colour of the hall light, 0..1 per channel."""
    ambient_rgb: tuple[float, float, float]
    light_dir: tuple[float, float, float]
    """Direction the light shines along (unit, pointing down)."""
    colour_temperature_k: float
    clutter: tuple[tuple[float, float, float, float, float, float, float, float, float], ...]
    """(x, y, z, half x, half y, half z, r, g, b) of each clutter box."""
    spectators: tuple[tuple[float, float, float, float, float], ...]
    """(x, y, r, g, b) of each pair of legs."""
    robots: tuple[FieldRobot, ...]
    noise_std: float
    """Luma noise, grey levels."""
    exposure_s: float
    wb_gain: tuple[float, float, float]
    """The camera's white-balance gains at the start (residual after its correction)."""
    imu_bias_rad: tuple[float, float]
    """Roll and pitch bias of the tilt estimate, rad."""


def _clear_of_goals(
    x: float, y: float, field_half: tuple[float, float], goal_half_y: float
) -> bool:
    # A goal occupies |x| in [half length, half length + 0.5 m], |y| <= goal width / 2 + posts.
    return not (abs(x) > field_half[0] - 0.2 and abs(y) < goal_half_y + 0.25)


def check_robot_positions(
    positions: tuple[tuple[float, float], ...],
    field_half: tuple[float, float],
    goal_half_y: float,
    carpet_half: tuple[float, float],
) -> None:
    """A fixed robot inside another, inside a goal or off the carpet: a ConfigError."""
    for i, (x, y) in enumerate(positions):
        if abs(x) > carpet_half[0] - rb.BODY_RADIUS_M or abs(y) > carpet_half[1] - rb.BODY_RADIUS_M:
            raise ConfigError(f"world.robot_positions[{i}] = ({x}, {y}) is off the carpet")
        if not _clear_of_goals(x, y, field_half, goal_half_y):
            raise ConfigError(f"world.robot_positions[{i}] = ({x}, {y}) is inside a goal")
        for j in range(i):
            if math.dist((x, y), positions[j]) < 2 * rb.BODY_RADIUS_M:
                raise ConfigError(
                    f"world.robot_positions[{i}] = ({x}, {y}) is inside robot {j} at "
                    f"{positions[j]} (need {2 * rb.BODY_RADIUS_M:.2f} m apart)"
                )


def draw_episode_world(
    params: WorldParams,
    n_robots: int,
    rng: np.random.Generator,
    field_half: tuple[float, float],
    carpet_half: tuple[float, float],
    goal_half_y: float,
    keep_clear: tuple[tuple[float, float, float], ...],
) -> EpisodeWorld:
    """Draw one episode's world. `keep_clear`: (x, y, radius) discs no field robot may stand
    in (the keeper, the ball, the shooter's walk)."""
    p = params
    k = float(rng.uniform(*p.colour_temperature_k))
    tint = kelvin_rgb(k)
    inten = float(rng.uniform(*p.light_intensity))
    amb = float(rng.uniform(*p.ambient))
    elev = math.radians(float(rng.uniform(*p.light_elevation_deg)))
    az = float(rng.uniform(-math.pi, math.pi))
    d = (-math.cos(elev) * math.cos(az), -math.cos(elev) * math.sin(az), -math.sin(elev))
    light = (0.5 * inten * tint[0], 0.5 * inten * tint[1], 0.5 * inten * tint[2])
    ambient = (amb * tint[0], amb * tint[1], amb * tint[2])
    hx, hy = HALL_HALF
    cx, cy = carpet_half
    clutter = []
    for _ in range(N_CLUTTER):
        side = int(rng.integers(4))
        sx, sy, sz = rng.uniform(0.15, 0.6), rng.uniform(0.15, 0.5), rng.uniform(0.1, 0.45)
        if side < 2:
            x = float(rng.uniform(-hx + 0.7, hx - 0.7))
            y = (1 if side == 0 else -1) * float(rng.uniform(cy + 0.5, hy - 0.6))
        else:
            y = float(rng.uniform(-hy + 0.7, hy - 0.7))
            x = (1 if side == 2 else -1) * float(rng.uniform(cx + 0.5, hx - 0.6))
        col = rng.uniform(0.1, 0.9, 3)
        clutter.append((x, y, float(sz), float(sx), float(sy), float(sz), *map(float, col)))
    spectators = []
    for _ in range(N_SPECTATORS):
        side = int(rng.integers(4))
        if side < 2:
            x = float(rng.uniform(-cx, cx))
            y = (1 if side == 0 else -1) * float(rng.uniform(cy + 0.3, cy + 1.5))
        else:
            y = float(rng.uniform(-cy, cy))
            x = (1 if side == 2 else -1) * float(rng.uniform(cx + 0.3, cx + 1.5))
        col = rng.uniform(0.05, 0.6, 3)
        spectators.append((x, y, *map(float, col)))
    robots: list[FieldRobot] = []
    taken: list[tuple[float, float, float]] = list(keep_clear)
    for i in range(n_robots):
        activity = str(rng.choice(["stand", "stand", "walk", "fallen"]))
        jersey = str(rng.choice(["blue", "red"]))
        theta = float(rng.uniform(-math.pi, math.pi))
        if i < len(p.robot_positions):
            x, y = p.robot_positions[i]
        else:
            for _ in range(200):
                x = float(rng.uniform(-field_half[0] + 0.3, 1.0))
                y = float(rng.uniform(-field_half[1], field_half[1]))
                ends = [(x, y)]
                if activity == "walk":
                    ends.append(
                        (x + rb.WALK_LEG_M * math.cos(theta), y + rb.WALK_LEG_M * math.sin(theta))
                    )
                if all(
                    _clear_of_goals(ex, ey, field_half, goal_half_y)
                    and abs(ex) < field_half[0] + 0.3
                    and abs(ey) < field_half[1] + 0.3
                    and all(
                        math.dist((ex, ey), (tx, ty)) > tr + rb.BODY_RADIUS_M
                        for tx, ty, tr in taken
                    )
                    for ex, ey in ends
                ):
                    break
            else:
                continue  # no free spot: fewer robots this episode
        taken.append((x, y, 2 * rb.BODY_RADIUS_M + (rb.WALK_LEG_M if activity == "walk" else 0)))
        robots.append(FieldRobot(rb.RobotState(x, y, theta, activity), jersey))  # type: ignore[arg-type]
    wb = tuple(float(g) for g in 1.0 + p.white_balance_error * rng.standard_normal(3))
    return EpisodeWorld(
        light_rgb=light,
        ambient_rgb=ambient,
        light_dir=d,
        colour_temperature_k=k,
        clutter=tuple(clutter),  # type: ignore[arg-type]
        spectators=tuple(spectators),  # type: ignore[arg-type]
        robots=tuple(robots),
        noise_std=float(rng.uniform(*p.noise_std)),
        exposure_s=float(rng.uniform(*p.exposure_s)),
        wb_gain=(wb[0], wb[1], wb[2]),
        imu_bias_rad=(
            float(rng.normal(0, p.imu_tilt_bias_rad)),
            float(rng.normal(0, p.imu_tilt_bias_rad)),
        ),
    )
