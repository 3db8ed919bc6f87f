"""The augmented MCL module: convergence, symmetry, game-state resets, bad input, determinism."""

import math
from collections.abc import Callable

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from goalie.bench.synthetic_percepts import synthetic_percepts
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import Pose2D, RobotXY
from goalie.modeling.localization import LocalizationInputs, MonteCarloLocalization
from goalie.modeling.localization.models import mirror_poses
from goalie.representations.game import GameState
from goalie.representations.perception import LandmarkPercept, Percepts

MakeMcl = Callable[..., MonteCarloLocalization]


def _err(est: Pose2D, truth: Pose2D) -> tuple[float, float]:
    return (
        math.hypot(est.x - truth.x, est.y - truth.y),
        abs(math.remainder(est.theta - truth.theta, 2 * math.pi)),
    )


def _run(
    mcl: MonteCarloLocalization,
    field: FieldGeometry,
    truth_at: Callable[[float], Pose2D],
    seconds: float,
    seed: int = 5,
    t0: float = 0.0,
    odo_at: Callable[[float], Pose2D] | None = None,
    fov_rad: float = math.radians(120),
) -> list[tuple[float, Pose2D, Pose2D]]:
    """Step the filter at 30 Hz with synthetic percepts of the true pose; odometry = truth
    unless given. Returns (t, truth, estimate)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(round(seconds * 30)):
        t = t0 + k / 30
        truth = truth_at(t)
        lms = synthetic_percepts(field, truth, rng, n_max=6, fov_rad=fov_rad)
        odo = odo_at(t) if odo_at else truth
        est = mcl.step(LocalizationInputs(t, odo, Percepts(t, landmarks=lms)))
        out.append((t, truth, est.pose))
    return out


def test_converges_from_a_spread_prior(make_mcl: MakeMcl, field: FieldGeometry) -> None:
    mcl = make_mcl(1)
    mcl.reset_region("own_half")
    spread = np.std(mcl.particles[:, :2], axis=0)
    assert np.all(spread > 1.0)
    truth = Pose2D(-3.6, 0.7, 0.4)
    trace = _run(mcl, field, lambda t: truth, 4.0)
    errs = [_err(e, tr) for t, tr, e in trace if t > 2.0]
    assert max(p for p, _ in errs) < 0.1
    assert max(h for _, h in errs) < math.radians(5)
    assert mcl.estimate.confident


def test_tracks_a_walk_with_drifting_odometry(make_mcl: MakeMcl, field: FieldGeometry) -> None:
    def truth(t: float) -> Pose2D:
        return Pose2D(-4.2 + 0.1 * t, 0.6 * math.sin(0.5 * t), 0.3 * math.sin(0.3 * t))

    def odo(t: float) -> Pose2D:  # 10 % scale error and a heading drift
        p = truth(t)
        return Pose2D(1.1 * p.x, 1.1 * p.y, p.theta + 0.02 * t)

    mcl = make_mcl(2, start=truth(0.0))
    trace = _run(mcl, field, truth, 8.0, odo_at=odo)
    pos = [_err(e, tr)[0] for _, tr, e in trace]
    assert float(np.mean(pos)) < 0.06


def test_keeper_prior_resolves_the_point_symmetry(make_mcl: MakeMcl, field: FieldGeometry) -> None:
    """Half the particles on the truth, half on its mirror image in the opponent half: both
    explain the percepts equally; the goalkeeper's own-half rule keeps the right one."""
    truth = Pose2D(-3.9, 0.4, 0.2)
    mcl = make_mcl(3, start=truth)
    mcl.particles[250:] = mirror_poses(mcl.particles[:250])
    trace = _run(mcl, field, lambda t: truth, 2.0)
    assert all(e.x < 0 for _, _, e in trace)
    assert _err(trace[-1][2], truth)[0] < 0.1
    assert np.mean(mcl.particles[:, 0] < 0) > 0.95
    # without the rule (not the goalkeeper) nothing would prefer a side: weights stay even
    field_player = make_mcl(3, start=truth)
    field_player.particles[250:] = mirror_poses(field_player.particles[:250])
    gs = GameState("playing", player_number=2, goalkeeper_number=1)
    rng = np.random.default_rng(5)
    lms = synthetic_percepts(field, truth, rng, n_max=6, fov_rad=math.radians(120))
    field_player.step(LocalizationInputs(0.0, truth, Percepts(0.0, landmarks=lms), game=gs))
    w_own = field_player.weights[field_player.particles[:, 0] < 0].sum()
    assert 0.2 < w_own < 0.8
    assert field_player.goalkeeper is False


def test_recovers_from_kidnapping(make_mcl: MakeMcl, field: FieldGeometry) -> None:
    before = Pose2D(-4.25, 0.0, 0.0)
    after = Pose2D(-3.05, 1.6, 0.0)  # 2 m away; odometry does not see it
    mcl = make_mcl(4, start=before)
    _run(mcl, field, lambda t: before, 2.0)
    trace = _run(mcl, field, lambda t: after, 5.0, t0=2.0, odo_at=lambda t: before)
    good = [t for t, tr, e in trace if _err(e, tr)[0] < 0.2 and _err(e, tr)[1] < math.radians(10)]
    assert good, "never recovered"
    assert good[0] - 2.0 < 5.0
    assert all(_err(e, tr)[0] < 0.2 for t, tr, e in trace if t > good[0] + 1.0)


def test_no_percepts_keeps_the_estimate_with_growing_uncertainty(
    make_mcl: MakeMcl, field: FieldGeometry
) -> None:
    truth = Pose2D(-4.0, 0.3, 0.1)
    mcl = make_mcl(5, start=truth)
    _run(mcl, field, lambda t: truth, 1.0)
    var = []
    for k in range(300):  # 10 s blind
        t = 1.0 + k / 30
        est = mcl.step(LocalizationInputs(t, truth, Percepts(t)))
        var.append(est.covariance[0][0] + est.covariance[1][1])
        assert _err(est.pose, truth)[0] < 0.1
    assert var[-1] > 2 * var[0]
    assert all(b >= a * 0.9 for a, b in zip(var[::30], var[30::30], strict=False))
    assert mcl.time_since_percepts_s > 9.9


def test_bad_odometry_and_time_are_rejected_and_counted(make_mcl: MakeMcl) -> None:
    truth = Pose2D(-4.0, 0.0, 0.0)
    mcl = make_mcl(6, start=truth)
    mcl.step(LocalizationInputs(0.0, Pose2D(0, 0, 0), Percepts(0.0)))
    bad = [
        LocalizationInputs(0.1, Pose2D(math.nan, 0, 0), Percepts(0.1)),
        LocalizationInputs(0.2, Pose2D(0, math.inf, 0), Percepts(0.2)),
        LocalizationInputs(0.3, Pose2D(5.0, 0, 0), Percepts(0.3)),  # a 5 m jump in 33 ms
        LocalizationInputs(math.nan, Pose2D(5.0, 0, 0), Percepts(0.4)),
        LocalizationInputs(0.2, Pose2D(5.0, 0, 0), Percepts(0.4)),
    ]
    for inp in bad:
        est = mcl.step(inp)
        assert all(math.isfinite(v) for v in (est.pose.x, est.pose.y, est.pose.theta))
        assert np.all(np.isfinite(mcl.particles))
    assert mcl.rejected["nonfinite_odometry"] == 2
    assert mcl.rejected["odometry_jump"] == 1
    assert mcl.rejected["nonfinite_time"] == 1
    assert mcl.rejected["time_backwards"] == 1
    assert _err(mcl.estimate.pose, truth)[0] < 0.1  # nothing propagated


finite = st.floats(-10, 10)
anyfloat = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=60, deadline=None)
@given(
    xs=st.lists(st.tuples(anyfloat, anyfloat, anyfloat, anyfloat), min_size=0, max_size=5),
    odo=st.tuples(anyfloat, anyfloat, anyfloat),
    kind=st.sampled_from(["L", "T", "X", "post", "penalty_mark"]),
    stamp=anyfloat,
)
# a finite variance so large that its inverse's square overflowed (found by hypothesis)
@example(xs=[(0.0, 0.5, 1.997436816513684e307, 0.0)], odo=(0.0, 0.0, 0.0), kind="L", stamp=0.0)
def test_any_input_never_raises_nor_propagates_nan(
    field: FieldGeometry,
    loc_params: object,
    xs: list[tuple[float, ...]],
    odo: tuple[float, ...],
    kind: str,
    stamp: float,
) -> None:
    mcl = MonteCarloLocalization(loc_params, field, np.random.default_rng(0), Pose2D(-4, 0, 0))  # type: ignore[arg-type]
    lms = tuple(
        LandmarkPercept(kind, RobotXY(a, b), ((c, 0.0), (0.0, c)), d)  # type: ignore[arg-type]
        for a, b, c, d in xs
    )
    for t in (0.0, 1 / 30):
        est = mcl.step(LocalizationInputs(t, Pose2D(*odo), Percepts(stamp, landmarks=lms)))
        assert np.all(np.isfinite(mcl.particles))
        assert all(math.isfinite(v) for v in (est.pose.x, est.pose.y, est.pose.theta))
        assert all(math.isfinite(v) for row in est.covariance for v in row)


def test_deterministic_for_a_seed(make_mcl: MakeMcl, field: FieldGeometry) -> None:
    def truth(t: float) -> Pose2D:
        return Pose2D(-4.0 + 0.1 * t, 0.2 * t, 0.1 * t)

    runs = []
    for seed in (7, 7, 8):
        mcl = make_mcl(seed)
        mcl.reset_region("own_half")
        trace = _run(mcl, field, truth, 2.0)
        runs.append((mcl.particles.copy(), [e for _, _, e in trace]))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    assert runs[0][1] == runs[1][1]
    assert not np.array_equal(runs[0][0], runs[2][0])


def test_percepts_ignored_while_fallen(make_mcl: MakeMcl, field: FieldGeometry) -> None:
    truth = Pose2D(-4.0, 0.0, 0.0)
    mcl = make_mcl(9, start=truth)
    lms = synthetic_percepts(field, Pose2D(-2.0, 2.0, 1.0), np.random.default_rng(0), n_max=5)
    before = mcl.particles.copy()
    mcl.step(LocalizationInputs(0.0, truth, Percepts(0.0, landmarks=lms), fallen=True))
    assert mcl.rejected["percepts_ignored_fallen_or_penalized"] == len(lms)
    assert np.abs(mcl.particles - before).max() < 0.05
    # getting up spreads the particles (the dive moved the body in ways odometry misses)
    s0 = mcl.particles[:, 2].std()
    mcl.step(LocalizationInputs(0.1, truth, Percepts(0.1), fallen=False))
    assert mcl.particles[:, 2].std() > s0 + 0.1


def test_game_state_places_the_robot(make_mcl: MakeMcl, field: FieldGeometry) -> None:
    mcl = make_mcl(10, start=Pose2D(-4.25, 0.0, 0.0))
    playing = GameState("playing")
    penalized = GameState("playing", penalty=5, secs_till_unpenalised=30)
    mcl.step(LocalizationInputs(0.0, Pose2D(0, 0, 0), Percepts(0.0), game=playing))
    # while penalized percepts are ignored
    lms = synthetic_percepts(field, Pose2D(-2, 0, 0), np.random.default_rng(0), n_max=3)
    mcl.step(LocalizationInputs(0.1, Pose2D(0, 0, 0), Percepts(0.1, landmarks=lms), game=penalized))
    assert mcl.rejected["percepts_ignored_fallen_or_penalized"] == len(lms)
    mcl.step(LocalizationInputs(0.2, Pose2D(0, 0, 0), Percepts(0.2), game=playing))
    assert mcl.resets["return_from_penalty"] == 1
    p = mcl.particles
    mark_x = field.penalty_mark(own=True).x
    assert np.all(np.abs(p[:, 0] - mark_x) <= 0.7 + 0.05)
    assert np.all(np.abs(np.abs(p[:, 1]) - field.half_width) < 0.5)
    # facing into the field from either touchline
    assert np.all(np.sign(p[:, 1]) * np.sin(p[:, 2]) < -0.5)
    assert 0.3 < np.mean(p[:, 1] > 0) < 0.7
    # the percepts then pick the touchline: seen from the left one (y > 0, facing -y)
    truth = Pose2D(mark_x + 0.3, field.half_width, -math.pi / 2)
    trace = _run(mcl, field, lambda t: truth, 3.0, t0=0.3, fov_rad=math.radians(90))
    assert _err(trace[-1][2], truth)[0] < 0.15
    # initial: on a touchline of the own half; the confident estimate there is kept
    mcl.step(LocalizationInputs(4.0, truth, Percepts(4.0), game=GameState("initial")))
    assert mcl.resets["initial_touchline_kept"] == 1
    assert np.all(mcl.particles[:, 0] < 0)
    assert _err(mcl.estimate.pose, truth)[0] < 0.15
    # penalty shoot-out, set, the other team kicks: on the goal line
    shootout = GameState("set", game_phase="penalty_shootout", team_number=1, kicking_team=2)
    mcl.step(LocalizationInputs(4.1, truth, Percepts(4.1), game=shootout))
    assert abs(mcl.estimate.pose.x - field.own_goal_line_x) < 0.1


def test_injected_poses_fit_the_percepts_and_stay_in_the_own_half(
    make_mcl: MakeMcl, field: FieldGeometry
) -> None:
    truth = Pose2D(-3.2, -0.8, 0.5)
    mcl = make_mcl(11, start=Pose2D(-1.0, 2.0, 2.0))  # confidently wrong
    lms = synthetic_percepts(
        field, truth, np.random.default_rng(1), n_max=5, fov_rad=math.radians(120)
    )
    injected = 0
    for k in range(10):
        t = k / 30
        mcl.step(LocalizationInputs(t, Pose2D(0, 0, 0), Percepts(t, landmarks=lms)))
        injected += mcl.injected
        assert np.all(mcl.particles[:, 0] <= mcl.params.own_half_margin_m + 0.2)
    assert injected > 0
    assert _err(mcl.estimate.pose, truth)[0] < 0.2


def test_old_percepts_are_dropped_and_late_ones_moved(
    make_mcl: MakeMcl, field: FieldGeometry
) -> None:
    truth = Pose2D(-3.5, 0.3, 0.0)
    mcl = make_mcl(12, start=truth)
    rng = np.random.default_rng(2)
    lms = synthetic_percepts(field, truth, rng, n_max=4, fov_rad=math.radians(120))
    mcl.step(LocalizationInputs(0.0, Pose2D(0, 0, 0), Percepts(0.0)))
    mcl.step(LocalizationInputs(1.0, Pose2D(0, 0, 0), Percepts(0.2, landmarks=lms)))
    assert mcl.rejected["percepts_too_old"] == len(lms)

    # a robot turning fast, percepts 3 cycles late: compensated by the odometry since exposure
    def pose_at(t: float) -> Pose2D:
        return Pose2D(-3.5, 0.3, 1.5 * t)

    errs = {}
    for compensate in (True, False):
        m = make_mcl(13, start=pose_at(0.0))
        late = 3
        for k in range(90):
            t = k / 30
            t_exp = max(0.0, (k - late) / 30)
            seen = synthetic_percepts(
                field, pose_at(t_exp), np.random.default_rng(k), n_max=4, fov_rad=math.radians(120)
            )
            stamp = t_exp if compensate else t
            est = m.step(LocalizationInputs(t, pose_at(t), Percepts(stamp, landmarks=seen)))
        errs[compensate] = abs(math.remainder(est.pose.theta - pose_at(t).theta, 2 * math.pi))
    assert errs[True] < math.radians(2)
    assert errs[False] > errs[True] + math.radians(2)


def test_from_settings(settings: object) -> None:
    mcl = MonteCarloLocalization.from_settings(settings, start=Pose2D(-4.0, 0.5, 0.1))  # type: ignore[arg-type]
    assert mcl.particles.shape == (mcl.params.num_particles, 3)
    assert _err(mcl.estimate.pose, Pose2D(-4.0, 0.5, 0.1))[0] < 0.05


def test_kld_sampling_shrinks_a_compact_cloud_and_regrows_when_lost(
    make_mcl: MakeMcl, field: FieldGeometry
) -> None:
    p = make_mcl(6).params
    before = Pose2D(-4.25, 0.0, 0.0)
    mcl = make_mcl(6, start=before)
    mcl.reset_region("own_half")
    assert len(mcl.particles) == p.num_particles
    _run(mcl, field, lambda t: before, 3.0)
    # localized: a few centimetres wide, a few histogram cells, near the fewest particles
    assert len(mcl.particles) < 0.5 * p.num_particles
    assert len(mcl.particles) >= p.min_particles
    assert len(mcl.weights) == len(mcl.particles)
    # kidnapped: the filter injects with every particle, then converges again
    after = Pose2D(-3.05, 1.6, 0.0)
    counts: list[int] = []
    step = mcl.step

    def counting_step(inputs: LocalizationInputs) -> object:
        out = step(inputs)
        counts.append(len(mcl.particles))
        return out

    mcl.step = counting_step  # type: ignore[method-assign,assignment]
    _run(mcl, field, lambda t: after, 5.0, t0=3.0, odo_at=lambda t: before)
    assert max(counts) == p.num_particles
    assert _err(mcl.estimate.pose, after)[0] < 0.1
    assert len(mcl.particles) < 0.5 * p.num_particles
