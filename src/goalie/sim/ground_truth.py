"""Exact vision ground truth for one rendered frame: which field features the camera sees and
where (pixels and robot frame), computed from `FieldGeometry`, the frame's camera model and the
simulator's truth. Used by `goalie bench vision` and the perception tests.

Also `random_keeper_view`, a random keeper pose in the own half with random head angles and a
random ball, and `render_random_view`, which sets the simulator up so and renders the frame
with its truth (the scene generator of the vision bench and the training scripts)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraModel
from goalie.geometry.field import FieldGeometry, IntersectionType
from goalie.geometry.frames import FieldXY, Pose2D, wrap_angle
from goalie.representations.motion import BodyCommand
from goalie.representations.sensor import CameraFrame

if TYPE_CHECKING:
    from goalie.sim.simulator import Simulator

Array = NDArray[np.float64]


@dataclass(frozen=True)
class TruthCorner:
    """A visible line intersection."""

    name: str
    type: IntersectionType
    pixel: tuple[float, float]
    """(col, row), pixels."""
    robot_xy: tuple[float, float]
    """Robot frame, metres."""
    orientation_rad: float
    """Robot frame (see geometry.field.Intersection)."""
    distance_m: float
    counted: bool = True
    """Well inside the image and the junction point not hidden behind the ball or a goal post;
    other listed features (partly visible) are neither required nor wrong when detected."""


@dataclass(frozen=True)
class TruthPost:
    """A visible goal-post base (centre of the base on the ground)."""

    name: str
    side: str
    pixel: tuple[float, float]
    robot_xy: tuple[float, float]
    distance_m: float
    counted: bool = True


@dataclass(frozen=True)
class TruthBall:
    pixel: tuple[float, float]
    """Projection of the ball centre, pixels."""
    radius_px: float
    """Apparent radius, pixels (from the angular size of the sphere)."""
    robot_xy: tuple[float, float]
    """Ball centre on the ground, robot frame, metres."""
    distance_m: float
    counted: bool = True


@dataclass(frozen=True)
class FrameTruth:
    corners: tuple[TruthCorner, ...]
    posts: tuple[TruthPost, ...]
    ball: TruthBall | None
    boundary_rows: Array
    """Per image column: row of the upper edge of the carpet, NaN where no carpet is seen."""


def _to_robot(pose: Pose2D, x: Array, y: Array) -> tuple[Array, Array]:
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    dx, dy = x - pose.x, y - pose.y
    return c * dx + s * dy, -s * dx + c * dy


def boundary_rows(
    camera: CameraModel,
    pose: Pose2D,
    half_extents: tuple[float, float],
    hidden_by: list[tuple[float, float, float, float, float]] | None = None,
) -> Array:
    """Per column, the row where the carpet rectangle (field frame, centred, half extents) ends
    in the image: the farthest carpet point along the column's ground line. NaN if none, and
    where that point is hidden behind one of the boxes `hidden_by` (x0, x1, y0, y1, height;
    field frame, on the ground: the goals with their nets)."""
    k = camera.intrinsics
    w = k.width
    cols = np.arange(w, dtype=float)
    horizon = np.array([camera.horizon_row(float(u)) for u in cols])
    v_near = float(k.height - 1)
    v_far = np.minimum(v_near - 1.0, horizon + 2.0)
    px = np.concatenate(
        [np.column_stack([cols, np.full(w, v_near)]), np.column_stack([cols, v_far])]
    )
    g, ok = camera.pixel_to_ground(px)
    fx, fy = _to_field(pose, np.nan_to_num(g))
    p0 = np.column_stack([fx[:w], fy[:w]])
    d = np.column_stack([fx[w:] - fx[:w], fy[w:] - fy[:w]])
    valid = ok[:w] & ok[w:] & np.isfinite(horizon) & (v_far < v_near)
    s_lo = np.full(w, -np.inf)
    s_hi = np.full(w, np.inf)
    for a, lim in enumerate(half_extents):
        small = np.abs(d[:, a]) < 1e-12
        valid &= ~(small & (np.abs(p0[:, a]) > lim))
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (-lim - p0[:, a]) / d[:, a]
            t2 = (lim - p0[:, a]) / d[:, a]
        t1 = np.where(small, -np.inf, t1)
        t2 = np.where(small, np.inf, t2)
        s_lo = np.maximum(s_lo, np.minimum(t1, t2))
        s_hi = np.minimum(s_hi, np.maximum(t1, t2))
    valid &= s_hi >= np.maximum(s_lo, 0.0)
    out = np.full(w, np.nan)
    if not valid.any():
        return out
    q = p0 + d * np.where(valid, s_hi, 0.0)[:, None]
    rx, ry = _to_robot(pose, q[:, 0], q[:, 1])
    uv, front = camera.ground_to_pixel(np.column_stack([rx, ry]))
    good = valid & front
    if hidden_by:
        ex, ey = _to_field(pose, camera.position[None, :2])
        eye = np.array([ex[0], ey[0], float(camera.position[2])])
        good &= ~_behind_boxes(eye, q, hidden_by)
    out[good] = np.clip(uv[good, 1], -0.5, k.height - 0.5)
    return out


def _behind_boxes(
    eye: Array, ground: Array, boxes: list[tuple[float, float, float, float, float]]
) -> NDArray[np.bool_]:
    """Which ground points (N, 2) the segment from `eye` (3,) reaches only through one of the
    axis-aligned `boxes` (x0, x1, y0, y1, height) standing on the ground (slab test)."""
    p = np.column_stack([ground, np.zeros(len(ground))])
    d = p - eye
    out = np.zeros(len(p), bool)
    for x0, x1, y0, y1, hz in boxes:
        t0 = np.zeros(len(p))
        t1 = np.full(len(p), 1.0 - 1e-6)
        for a, lo, hi in ((0, x0, x1), (1, y0, y1), (2, 0.0, hz)):
            with np.errstate(divide="ignore", invalid="ignore"):
                ta = (lo - eye[a]) / d[:, a]
                tb = (hi - eye[a]) / d[:, a]
            par = np.abs(d[:, a]) < 1e-12
            inside = (eye[a] >= lo) & (eye[a] <= hi)
            ta = np.where(par, np.where(inside, -np.inf, np.inf), ta)
            tb = np.where(par, np.where(inside, np.inf, -np.inf), tb)
            t0 = np.maximum(t0, np.minimum(ta, tb))
            t1 = np.minimum(t1, np.maximum(ta, tb))
        out |= t0 <= t1
    return out


def goal_boxes(field: FieldGeometry) -> list[tuple[float, float, float, float, float]]:
    """The two goals (posts, crossbar and nets) as boxes (x0, x1, y0, y1, height), field
    frame: from the posts' front to the back net, between the side nets."""
    r = field.post_radius
    x_front = field.half_length - field.dims.post_x_offset_m - r
    x_back = field.half_length + field.dims.goal_depth_m + 0.02
    y = field.goal_post_y + r + 0.02
    h = field.dims.goal_height_m + 0.02
    return [(x_front, x_back, -y, y, h), (-x_back, -x_front, -y, y, h)]


def skewed_rows(
    rows: Array,
    height: int,
    omega_cam: tuple[float, float],
    fx: float,
    fy: float,
    readout_s: float,
) -> Array:
    """Boundary rows (per column; NaN: none) of a `height`-row image as the rolling shutter
    shows them: the shear of `goalie.sim.nao_camera.skew_and_blur`, where output pixel (x, y)
    shows the scene at (x - a (y - h/2), (1 - b) y + b h/2) for a camera turning at
    `omega_cam` (rad/s about its optical x and y)."""
    h = float(height)
    a = -fx * omega_cam[1] * readout_s / h
    b = fy * omega_cam[0] * readout_s / h
    if abs(a) * h / 2 <= 0.3 and abs(b) * h / 2 <= 0.3:
        return rows  # skew_and_blur leaves such an image unwarped
    cols = np.arange(len(rows), dtype=float)
    ok = np.isfinite(rows)
    if ok.sum() < 2:
        return rows
    y = np.where(ok, rows, h / 2)
    xs = cols
    for _ in range(8):  # fixed point of (1 - b) y + b h/2 = B(x - a (y - h/2))
        xs = cols - a * (y - h / 2)
        y = (np.interp(xs, cols[ok], rows[ok]) - b * h / 2) / (1.0 - b)
    # Columns that show scene columns without a boundary have none (beyond the image's sides
    # the warp repeats its edge column, as np.interp does).
    src_ok = np.interp(xs, cols, ok.astype(float)) > 0.999
    return np.where(src_ok, y, np.nan)


def shutter_shift(
    height: int,
    omega_cam: tuple[float, float],
    fx: float,
    fy: float,
    readout_s: float,
) -> Callable[[Array], Array] | None:
    """Where the rolling shutter puts scene pixels (N, 2: col, row; the projection at the
    frame's stamp, its centre row) in the delivered image: the inverse of the shear of
    `goalie.sim.nao_camera.skew_and_blur` (output (x, y) shows the scene at
    (x - a (y - h/2), (1 - b) y + b h/2)). None where that leaves the image unwarped."""
    h = float(height)
    a = -fx * omega_cam[1] * readout_s / h
    b = fy * omega_cam[0] * readout_s / h
    if abs(a) * h / 2 <= 0.3 and abs(b) * h / 2 <= 0.3:
        return None

    def shift(uv: Array) -> Array:
        uv = np.atleast_2d(np.asarray(uv, float))
        y = (uv[:, 1] - b * h / 2) / (1.0 - b)
        return np.column_stack([uv[:, 0] + a * (y - h / 2), y])

    return shift


BALL_VISIBLE_FRACTION = 0.5
"""A ball is counted when at least this share of its disc (the part inside the image) shows
the ball in the rendered frame (`ball_visible_fraction`)."""


def ball_visible_fraction(
    geom_ids: NDArray[np.int32],
    ball_geoms: frozenset[int],
    centre_px: tuple[float, float],
    radius_px: float,
    see_through: frozenset[int] = frozenset(),
) -> float:
    """Share of the ball's disc (centre, radius: its projection in the rendered image, before
    any rolling shutter; the part inside the image) whose pixels show one of `ball_geoms` in a
    segmentation render `geom_ids` (`Simulator.render_geom_ids`), pixels showing a geom of
    `see_through` (the nets) counted as the ball's. 0 for a disc outside the image."""
    h, w = geom_ids.shape
    u, v, r = centre_px[0], centre_px[1], max(radius_px, 0.5)
    c0, c1 = max(0, math.floor(u - r)), min(w - 1, math.ceil(u + r))
    r0, r1 = max(0, math.floor(v - r)), min(h - 1, math.ceil(v + r))
    if c0 > c1 or r0 > r1:
        return 0.0
    yy, xx = np.mgrid[r0 : r1 + 1, c0 : c1 + 1]
    disc = (xx - u) ** 2 + (yy - v) ** 2 <= r * r
    n = int(disc.sum())
    if n == 0:
        return 0.0
    ids = geom_ids[r0 : r1 + 1, c0 : c1 + 1][disc]
    shows = np.isin(ids, list(ball_geoms | see_through))
    return float(shows.sum()) / n


def occluded(
    eye: Array,
    points: Array,
    spheres: list[tuple[Array, float]],
    cylinders: list[tuple[float, float, float, float]],
) -> NDArray[np.bool_]:
    """Which of `points` (N, 3) are hidden from `eye` (3,) by one of `spheres` (centre (3,),
    radius) or upright `cylinders` (x, y, radius, height) standing on z = 0, all in one frame,
    metres: the segment eye -> point passes inside the solid before reaching the point."""
    p = np.atleast_2d(np.asarray(points, float))
    e = np.asarray(eye, float)
    d = p - e
    out = np.zeros(len(p), bool)
    for c, r in spheres:
        dd = np.einsum("ij,ij->i", d, d)
        t = np.clip(np.einsum("ij,j->i", d, np.asarray(c, float) - e) / np.maximum(dd, 1e-12), 0, 1)
        q = e + t[:, None] * d
        # Strictly inside and strictly before the point (a point on the surface is not hidden
        # by the surface it lies on, unless the segment enters the solid first).
        out |= (np.linalg.norm(q - c, axis=1) < r - 1e-4) & (t < 1.0)
    for x, y, r, h in cylinders:
        d2 = d[:, :2]
        dd = np.einsum("ij,ij->i", d2, d2)
        rel = np.array([x, y]) - e[:2]
        t = np.clip((d2 @ rel) / np.maximum(dd, 1e-12), 0, 1)
        q = e + t[:, None] * d
        out |= (np.linalg.norm(q[:, :2] - [x, y], axis=1) < r) & (q[:, 2] < h) & (t < 1.0)
    return out


def _to_field(pose: Pose2D, g: Array) -> tuple[Array, Array]:
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    x = pose.x + c * g[:, 0] - s * g[:, 1]
    y = pose.y + s * g[:, 0] + c * g[:, 1]
    return x, y


def frame_truth(
    field: FieldGeometry,
    camera: CameraModel,
    pose: Pose2D,
    ball_xyz: tuple[float, float, float] | None,
    margin_px: float = 4.0,
    partial_px: float = 30.0,
    obstacles: list[tuple[float, float, float, float]] | None = None,
    shutter: Callable[[Array], Array] | None = None,
    ball_visible: Callable[[tuple[float, float], float], float] | None = None,
) -> FrameTruth:
    """What the camera at `camera` (robot frame) on a robot at `pose` (field) sees: features
    `margin_px` inside the image are `counted`; those up to `partial_px` outside are listed
    (partly visible) but not counted. A line junction hidden behind the ball or a goal post
    (the ray from the camera to the junction point meets it first) is listed, not counted;
    so are a ball and a post hidden behind one of `obstacles` (other robots: upright
    cylinders (x, y, radius, height) in the field frame).

    `shutter` (`shutter_shift`) moves every pixel to where the delivered image shows it (a
    rolling shutter). `ball_visible` (the ball's projected centre and radius -> the share of it
    the rendered frame shows, `ball_visible_fraction`) replaces the cylinders' test for the
    ball: counted when at least BALL_VISIBLE_FRACTION of it is seen."""
    robots_r: list[tuple[float, float, float, float]] = []
    for ox, oy, orad, oh in obstacles or []:
        a, b = _to_robot(pose, np.array([ox]), np.array([oy]))
        robots_r.append((float(a[0]), float(b[0]), orad, oh))
    inter = field.intersections
    ix = np.array([i.position.x for i in inter])
    iy = np.array([i.position.y for i in inter])
    rx, ry = _to_robot(pose, ix, iy)
    uv, front = camera.ground_to_pixel(np.column_stack([rx, ry]))
    if shutter is not None:
        uv = shutter(uv)
    vis = front & camera.in_image(uv, -partial_px)
    counted = front & camera.in_image(uv, margin_px)
    spheres: list[tuple[Array, float]] = []
    if ball_xyz is not None:
        bx0, by0 = _to_robot(pose, np.array([ball_xyz[0]]), np.array([ball_xyz[1]]))
        spheres.append((np.array([bx0[0], by0[0], ball_xyz[2]]), field.ball_radius))
    gpx, gpy = _to_robot(
        pose,
        np.array([p.base.x for p in field.goal_posts]),
        np.array([p.base.y for p in field.goal_posts]),
    )
    cylinders = [
        (float(a), float(b), field.post_radius, field.dims.goal_height_m)
        for a, b in zip(gpx, gpy, strict=True)
    ] + robots_r
    counted &= ~occluded(
        camera.position, np.column_stack([rx, ry, np.zeros(len(rx))]), spheres, cylinders
    )
    corners = tuple(
        TruthCorner(
            inter[i].name,
            inter[i].type,
            (float(uv[i, 0]), float(uv[i, 1])),
            (float(rx[i]), float(ry[i])),
            wrap_angle(inter[i].orientation - pose.theta),
            float(math.hypot(rx[i], ry[i])),
            bool(counted[i]),
        )
        for i in np.flatnonzero(vis)
    )
    gp = field.goal_posts
    px, py = _to_robot(pose, np.array([p.base.x for p in gp]), np.array([p.base.y for p in gp]))
    uv, front = camera.ground_to_pixel(np.column_stack([px, py]))
    if shutter is not None:
        uv = shutter(uv)
    vis = front & camera.in_image(uv, -partial_px)
    counted = front & camera.in_image(uv, margin_px)
    if robots_r:
        counted &= ~occluded(
            camera.position, np.column_stack([px, py, np.full(len(px), 0.05)]), [], robots_r
        )
    posts = tuple(
        TruthPost(
            gp[i].name,
            gp[i].side,
            (float(uv[i, 0]), float(uv[i, 1])),
            (float(px[i]), float(py[i])),
            float(math.hypot(px[i], py[i])),
            bool(counted[i]),
        )
        for i in np.flatnonzero(vis)
    )
    ball = None
    if ball_xyz is not None:
        bx, by = _to_robot(pose, np.array([ball_xyz[0]]), np.array([ball_xyz[1]]))
        centre = np.array([[bx[0], by[0], ball_xyz[2]]])
        uv0, front = camera.project(centre)
        uv = uv0 if shutter is None else shutter(uv0)
        if front[0] and camera.in_image(uv, -partial_px)[0]:
            dist3 = float(np.linalg.norm(centre[0] - camera.position))
            r = field.ball_radius
            ang = math.asin(min(1.0, r / max(dist3, r)))
            radius_px = camera.intrinsics.fy * math.tan(ang)
            if ball_visible is not None:
                seen = (
                    ball_visible((float(uv0[0, 0]), float(uv0[0, 1])), radius_px)
                    >= BALL_VISIBLE_FRACTION
                )
            else:
                seen = not (robots_r and occluded(camera.position, centre, [], robots_r)[0])
            ball = TruthBall(
                (float(uv[0, 0]), float(uv[0, 1])),
                radius_px,
                (float(bx[0]), float(by[0])),
                float(math.hypot(bx[0], by[0])),
                bool(camera.in_image(uv, margin_px)[0]) and seen,
            )
    # The carpet's edge behind a goal's net is not seen (the realistic world's nets hide it).
    rows = boundary_rows(camera, pose, field.carpet_half_extents, goal_boxes(field))
    return FrameTruth(corners, posts, ball, rows)


def posture_with_head(posture: BodyCommand, yaw_rad: float, pitch_rad: float) -> BodyCommand:
    """`posture` with other head joint targets."""
    joints = tuple(
        (n, yaw_rad if n == "head_yaw" else pitch_rad if n == "head_pitch" else a)
        for n, a in posture.joints
    )
    return dataclasses.replace(posture, joints=joints)


def random_keeper_view(
    field: FieldGeometry, rng: np.random.Generator
) -> tuple[Pose2D, FieldXY, float, float]:
    """A random keeper pose in the own half, a ball in the own half, head yaw and pitch (rad).

    Half the views face the field, half look anywhere, so goal posts are seen too."""
    hl, hw = field.half_length, field.half_width
    x = rng.uniform(-hl + 0.2, -1.0)
    y = rng.uniform(-hw + 0.5, hw - 0.5)
    theta = rng.uniform(-0.8, 0.8) if rng.random() < 0.5 else rng.uniform(-math.pi, math.pi)
    pose = Pose2D(x, y, theta)
    yaw = rng.uniform(-1.0, 1.0)
    pitch = rng.uniform(-0.05, 0.45)
    # The ball: usually somewhere the camera looks, within 4.5 m.
    heading = theta + yaw + rng.uniform(-0.45, 0.45)
    dist = rng.uniform(0.4, 4.5)
    # Inside the own half (lines included).
    bx = float(np.clip(x + dist * math.cos(heading), -hl, 0.0))
    by = float(np.clip(y + dist * math.sin(heading), -hw, hw))
    return pose, FieldXY(bx, by), yaw, pitch


@dataclass(frozen=True)
class RenderedView:
    """One rendered random keeper view and what it shows."""

    image: NDArray[np.uint8]
    """RGB (the realistic world's frame converted back from its YUYV, for pictures)."""
    camera: CameraModel
    """The true camera (the truth's)."""
    pose: Pose2D
    """The keeper's true pose (field frame)."""
    truth: FrameTruth
    frame: CameraFrame | None = None
    """Realistic world: the frame as the robot gets it (YUYV, estimated camera pose)."""
    robots: tuple[tuple[float, float, float, float], ...] = ()
    """Realistic world: the field robots as upright cylinders (x, y, radius, height), field
    frame, metres (`robot_boxes` gives their image boxes)."""


def lower_view_ball(
    field: FieldGeometry, pose: Pose2D, yaw_rad: float, rng: np.random.Generator
) -> tuple[FieldXY, float]:
    """For a lower-camera view: a ball 0.1 to 1.3 m in front of the keeper, about where the
    head looks, and a head pitch (rad) that looks down at it."""
    heading = pose.theta + yaw_rad + rng.uniform(-0.4, 0.4)
    dist = rng.uniform(0.1, 1.3)
    bx = float(np.clip(pose.x + dist * math.cos(heading), -field.half_length, 0.0))
    by = float(np.clip(pose.y + dist * math.sin(heading), -field.half_width, field.half_width))
    return FieldXY(bx, by), float(rng.uniform(0.0, 0.5))


def render_random_view(
    sim: Simulator,
    posture: BodyCommand,
    rng: np.random.Generator,
    settle_steps: int = 30,
    lower: bool = False,
) -> RenderedView:
    """Draw a `random_keeper_view`, put the keeper (in `posture`, head turned) and the ball
    there, let the body settle `settle_steps` physics steps, render the upper camera and
    compute the frame's ground truth. With `lower` the ball lies near the feet
    (`lower_view_ball`) and the lower camera is rendered instead.

    In the realistic world also a world (light, robots, a shooter standing behind the ball)
    and a head turning at a random rate (rolling shutter, blur) from the same `rng`; the truth
    puts every feature where the rolling shutter shows it and counts corners and posts only
    where no robot (a cylinder) hides them. In both worlds the ball is counted only when the
    rendered frame shows at least BALL_VISIBLE_FRACTION of it (a segmentation render of the
    same camera: robots' limbs, goal posts, the keeper's own feet)."""
    if sim.params.body == "dynamic":
        raise ValueError(
            "render_random_view poses the keeper as a camera rig: give it the kinematic body"
            " (goalie.sim.session.camera_rig_world)"
        )
    pose, ball, yaw, pitch = random_keeper_view(sim.field, rng)
    if lower:
        ball, pitch = lower_view_ball(sim.field, pose, yaw, rng)
    sim.reset(ball, pose, posture_with_head(posture, yaw, pitch))
    sim.step(settle_steps)
    cam = sim.camera_model(lower)
    seen = rendered_ball_visibility(sim, lower)
    if sim.scene is None:
        image = sim.render(lower)
        truth = frame_truth(
            sim.field, cam, sim.base_pose, tuple(sim.ball_position()), ball_visible=seen
        )
        return RenderedView(image, cam, pose, truth)
    from goalie.perception.image_format import yuyv_to_rgb
    from goalie.sim.nao_camera import NaoCameras
    from goalie.sim.realistic_scene import robot_obstacles

    seed = int(rng.integers(2**62))
    gx = sim.field.own_goal_line_x
    dx, dy = gx - ball.x, rng.uniform(-1.0, 1.0) - ball.y
    n = math.hypot(dx, dy) or 1.0
    shooter = (dx / n, dy / n, -5.0) if rng.random() < 0.5 else None
    w = sim.scene.begin_episode(
        np.random.default_rng([seed, 1]), sim.data, (ball.x, ball.y), (pose.x, pose.y), shooter
    )
    cams = NaoCameras(sim, sim.scene.params)
    cams.begin_episode(w, np.random.default_rng([seed, 2]))
    omega = (float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-1.5, 1.5)))
    cams.last_errors = cams.errors()
    frame = cams.capture(lower, omega)
    obstacles = robot_obstacles(w, 0.0)
    if shooter is not None:
        # The shooter stands behind the ball (its kick long past): a robot like the others.
        from goalie.sim.robots import shooter_stance

        sx, sy, _ = shooter_stance(ball.x, ball.y, shooter[0], shooter[1])
        obstacles.append((sx, sy, 0.09, 0.55))
    # Every pixel where the delivered (rolling-shutter) image shows it; the ball counted when
    # the rendered frame shows it (robots' limbs, the keeper's own feet).
    k = cam.intrinsics
    readout = sim.scene.params.readout_lower_s if lower else sim.scene.params.readout_upper_s
    truth = frame_truth(
        sim.field,
        cam,
        sim.base_pose,
        tuple(sim.ball_position()),
        obstacles=obstacles,
        shutter=shutter_shift(k.height, omega, k.fx, k.fy, readout),
        ball_visible=seen,
    )
    truth = dataclasses.replace(
        truth,
        boundary_rows=skewed_rows(truth.boundary_rows, k.height, omega, k.fx, k.fy, readout),
    )
    return RenderedView(yuyv_to_rgb(frame.image), cam, pose, truth, frame, tuple(obstacles))


def rendered_ball_visibility(
    sim: Simulator, lower: bool
) -> Callable[[tuple[float, float], float], float]:
    """`frame_truth`'s `ball_visible` for the simulator's camera as it is now: the share of the
    ball's disc that a segmentation render of the same camera shows as the ball (or a net)."""
    m = sim.model
    ball_body = m.body("ball").id
    ball_geoms = frozenset(g for g in range(m.ngeom) if m.geom_bodyid[g] == ball_body)
    nets = frozenset(g for g in range(m.ngeom) if "_net_" in m.geom(g).name)
    ids: list[NDArray[np.int32]] = []

    def seen(centre_px: tuple[float, float], radius_px: float) -> float:
        if not ids:  # rendered only when a ball is in view
            ids.append(sim.render_geom_ids(lower))
        return ball_visible_fraction(ids[0], ball_geoms, centre_px, radius_px, nets)

    return seen


ROBOT_VISUAL_MARGIN_M = 0.045
"""A robot's arms and toes reach this far beyond its occlusion cylinder (shoulder 0.098 m off
the axis plus the arm's 0.026 m radius; toe 0.095 m ahead, 0.088 m aside): `robot_boxes`
with `margin_m` this gives the box a person would draw around the robot."""


def robot_boxes(
    camera: CameraModel,
    pose: Pose2D,
    robots: tuple[tuple[float, float, float, float], ...],
    margin_m: float = 0.0,
) -> list[tuple[float, float, float, float, float]]:
    """Image boxes (x0, y0, x1, y1, distance m) of upright cylinders (x, y, radius, height,
    field frame) seen by `camera` on a robot at `pose`: the box of the cylinder's rim points
    (radius + `margin_m`, height + `margin_m`) in front of the camera, clipped to the image;
    none for a cylinder behind the camera or outside the image. Overlapping boxes are merged
    into one (distance: the nearer)."""
    k = camera.intrinsics
    out: list[tuple[float, float, float, float, float]] = []
    a = np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False)
    for x, y, r0, h0 in robots:
        r, h = r0 + margin_m, h0 + (margin_m if margin_m > 0 else 0.0)
        rx, ry = _to_robot(pose, np.array([x]), np.array([y]))
        px = np.concatenate([rx[0] + r * np.cos(a)] * 2)
        py = np.concatenate([ry[0] + r * np.sin(a)] * 2)
        pz = np.concatenate([np.zeros(8), np.full(8, h)])
        uv, front = camera.project(np.column_stack([px, py, pz]))
        if not front.all():
            continue
        x0, y0 = float(uv[:, 0].min()), float(uv[:, 1].min())
        x1, y1 = float(uv[:, 0].max()), float(uv[:, 1].max())
        x0, y0, x1, y1 = max(x0, 0.0), max(y0, 0.0), min(x1, k.width - 1.0), min(y1, k.height - 1.0)
        if x1 - x0 < 2 or y1 - y0 < 2:
            continue
        out.append((x0, y0, x1, y1, float(math.hypot(rx[0], ry[0]))))
    # Overlapping boxes are one robot (a fallen robot is three low cylinders; a robot behind
    # another is not seen apart from it).
    merged = True
    while merged:
        merged = False
        for i in range(len(out)):
            for j in range(i + 1, len(out)):
                ba, bb = out[i], out[j]
                if ba[0] <= bb[2] and bb[0] <= ba[2] and ba[1] <= bb[3] and bb[1] <= ba[3]:
                    out[i] = (
                        min(ba[0], bb[0]),
                        min(ba[1], bb[1]),
                        max(ba[2], bb[2]),
                        max(ba[3], bb[3]),
                        min(ba[4], bb[4]),
                    )
                    out.pop(j)
                    merged = True
                    break
            if merged:
                break
    return out
