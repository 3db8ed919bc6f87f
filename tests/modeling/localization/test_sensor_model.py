"""Sensor model, landmark association and percept checks (thesis §4.2.1, §4.2.2, §4.2.4)."""

import math
from collections import Counter
from dataclasses import replace

import numpy as np
import pytest

from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY, Pose2D, RobotXY
from goalie.modeling.localization import LocalizationParams
from goalie.modeling.localization.landmark_map import (
    GROUP_L,
    GROUP_POST_ANY,
    GROUP_X,
    SIDE_LEFT,
    LandmarkMap,
)
from goalie.modeling.localization.models import (
    Association,
    association_chi2,
    gaussian_likelihood,
    kld_sample_count,
    log_likelihood_terms,
    mirror_poses,
    occupied_bins,
)
from goalie.modeling.localization.observations import observations_from_percepts
from goalie.representations.perception import LandmarkPercept, diag_cov


def _percept(pose: Pose2D, name: str, field: FieldGeometry, sigma: float = 0.05) -> LandmarkPercept:
    """A noiseless percept of the named intersection or post seen from `pose`."""
    for i in field.intersections:
        if i.name == name:
            r = pose.to_robot(i.position)
            return LandmarkPercept(
                i.type, r, diag_cov(sigma, sigma), i.orientation - pose.theta, "unknown"
            )
    for p in field.goal_posts:
        if p.name == name:
            return LandmarkPercept(
                "post", pose.to_robot(p.base), diag_cov(sigma, sigma), None, p.side
            )
    raise KeyError(name)


def test_gaussian_likelihood_values() -> None:
    assert gaussian_likelihood(2.0, 2.0, 0.0, 0.1, 0.1) == pytest.approx(1.0)
    # relative distance error 1 - 2.2/2.0 = -0.1 at sigma 0.1: one sigma
    assert gaussian_likelihood(2.2, 2.0, 0.0, 0.1, 0.1) == pytest.approx(math.exp(-0.5))
    # the error is relative: the same ratio at 4 m gives the same value
    assert gaussian_likelihood(4.4, 4.0, 0.0, 0.1, 0.1) == pytest.approx(math.exp(-0.5))
    # bearing error 0.1 rad at sigma 0.1 rad, measured as the chord 2 sin(e/2)
    chord = 2 * math.sin(0.05)
    assert gaussian_likelihood(2.0, 2.0, 0.1, 0.1, 0.1) == pytest.approx(
        math.exp(-0.5 * (chord / 0.1) ** 2)
    )
    assert abs(chord - 0.1) < 1e-4
    # both factors multiply
    both = gaussian_likelihood(2.2, 2.0, 0.1, 0.1, 0.1)
    assert both == pytest.approx(
        gaussian_likelihood(2.2, 2.0, 0.0, 0.1, 0.1) * gaussian_likelihood(2.0, 2.0, 0.1, 0.1, 0.1)
    )


def test_chi2_matches_the_scalar_model(
    field: FieldGeometry, lmap: LandmarkMap, loc_params: LocalizationParams
) -> None:
    truth = Pose2D(-3.0, 0.5, 0.2)
    perc = _percept(truth, "own_penalty_area_l_left", field)
    perc = replace(perc, orientation=None)
    obs = observations_from_percepts((perc,), loc_params.percepts, Counter())
    # a particle 0.15 m behind the truth along its heading, same heading
    shifted = truth.compose(Pose2D(-0.15, 0.0, 0.0))
    parts = np.array([[truth.x, truth.y, truth.theta], [shifted.x, shifted.y, shifted.theta]])
    chi2, chi2_o, _, idx = association_chi2(parts, obs, lmap)
    assert lmap.names[idx[0, 0]] == "own_penalty_area_l_left"
    assert chi2[0, 0] == pytest.approx(0.0, abs=1e-9)
    assert chi2_o[0, 0] == 0.0
    lm = next(i.position for i in field.intersections if i.name == "own_penalty_area_l_left")
    r_map = shifted.to_robot(lm)
    s_rel = 1 / math.sqrt(obs.inv_var_rel[0])
    s_b = 1 / math.sqrt(obs.inv_var_bearing[0])
    expected = gaussian_likelihood(
        perc.position.distance, r_map.distance, perc.position.bearing - r_map.bearing, s_rel, s_b
    )
    assert math.exp(-0.5 * chi2[1, 0]) == pytest.approx(expected, rel=1e-9)
    assert 0.0 < expected < 1.0


def test_association_picks_best_landmark_of_the_same_type(
    field: FieldGeometry, lmap: LandmarkMap, loc_params: LocalizationParams
) -> None:
    truth = Pose2D(-4.0, -0.3, 0.4)
    names = ["own_goal_area_l_left", "own_penalty_area_t_right", "centre_x_left", "own_post_left"]
    percs = tuple(_percept(truth, n, field) for n in names)
    obs = observations_from_percepts(percs, loc_params.percepts, Counter())
    # a particle 25 cm and 3 degrees off still picks the same landmarks
    p = np.array([[truth.x + 0.2, truth.y - 0.15, truth.theta + 0.05]])
    a = association_chi2(p, obs, lmap)
    idx = a.landmark
    assert [lmap.names[i] for i in idx[0]] == names
    assert obs.group[3] == GROUP_POST_ANY and obs.side[3] == SIDE_LEFT
    assert not a.side_mismatch.any()
    assert obs.group[0] == GROUP_L and obs.group[2] == GROUP_X


def test_post_side_is_soft_evidence(
    field: FieldGeometry, lmap: LandmarkMap, loc_params: LocalizationParams
) -> None:
    """A post reported with the wrong side still associates with the nearest post (a detector
    tells sides from the image, which flips when the goal is seen from behind), at a cost."""
    truth = Pose2D(-4.2, 0.3, math.pi)  # in the goal mouth, looking into the goal
    right = _percept(truth, "own_post_right", field)
    wrong = replace(right, side="left")
    p = np.array([[truth.x, truth.y, truth.theta]])
    obs = observations_from_percepts((right, wrong), loc_params.percepts, Counter())
    a = association_chi2(p, obs, lmap)
    assert [lmap.names[i] for i in a.landmark[0]] == ["own_post_right", "own_post_right"]
    assert a.side_mismatch[0].tolist() == [False, True]
    t = log_likelihood_terms(a, 0.05, 0.2, 16.0, 0.3)
    assert t[0, 0] == pytest.approx(0.0, abs=1e-9)
    assert t[0, 1] == pytest.approx(math.log(0.05 + 0.95 * 0.3))


def test_x_orientation_is_modulo_quarter_turn(
    field: FieldGeometry, lmap: LandmarkMap, loc_params: LocalizationParams
) -> None:
    truth = Pose2D(-1.5, 0.4, 0.3)
    perc = _percept(truth, "centre_x_left", field)
    p = np.array([[truth.x, truth.y, truth.theta]])
    chi_o = []
    for extra in (0.0, math.pi / 2, math.pi, 0.4):
        q = replace(perc, orientation=perc.orientation + extra)  # type: ignore[operator]
        obs = observations_from_percepts((q,), loc_params.percepts, Counter())
        chi_o.append(association_chi2(p, obs, lmap).chi2_o[0, 0])
    assert chi_o[0] == pytest.approx(0.0, abs=1e-9)
    assert chi_o[1] == pytest.approx(0.0, abs=1e-9)
    assert chi_o[2] == pytest.approx(0.0, abs=1e-9)
    assert chi_o[3] > 5.0


def test_gating_and_clutter_floor() -> None:
    chi2 = np.array([[0.0, 4.0, 15.9, 16.0, 1e6]])
    zeros = np.zeros_like(chi2)
    idx = np.zeros(chi2.shape, np.int64)
    t = log_likelihood_terms(Association(chi2, zeros, zeros > 0, idx), 0.05, 0.2, 16.0)
    assert t[0, 0] == pytest.approx(0.0)
    assert t[0, 1] == pytest.approx(math.log(0.05 + 0.95 * math.exp(-2.0)))
    assert t[0, 3] == pytest.approx(math.log(0.05))
    assert t[0, 4] == pytest.approx(math.log(0.05))
    assert t[0, 2] > t[0, 3]
    # a wrong orientation weakens a percept but does not veto it
    one = np.zeros((1, 1))
    bad_o = Association(one, np.full((1, 1), 1e6), one > 0, one.astype(np.int64))
    t_o = log_likelihood_terms(bad_o, 0.05, 0.2, 16.0)
    assert t_o[0, 0] == pytest.approx(math.log(0.05 + 0.95 * 0.2))


def test_mirror_particles_explain_percepts_equally(
    field: FieldGeometry, lmap: LandmarkMap, loc_params: LocalizationParams
) -> None:
    """The field's point symmetry: the map alone cannot tell the two halves apart."""
    truth = Pose2D(-3.8, 0.6, -0.3)
    names = ["own_penalty_area_l_left", "own_goal_area_t_left", "own_post_right"]
    obs = observations_from_percepts(
        tuple(_percept(truth, n, field) for n in names), loc_params.percepts, Counter()
    )
    rng = np.random.default_rng(0)
    parts = np.column_stack(
        [
            truth.x + 0.2 * rng.standard_normal(50),
            truth.y + 0.2 * rng.standard_normal(50),
            truth.theta + 0.1 * rng.standard_normal(50),
        ]
    )
    a = association_chi2(parts, obs, lmap)
    b = association_chi2(mirror_poses(parts), obs, lmap)
    np.testing.assert_allclose(a[0], b[0], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(a[1], b[1], rtol=1e-6, atol=1e-9)


def test_covariance_is_checked_and_used(loc_params: LocalizationParams) -> None:
    pp = loc_params.percepts
    near = LandmarkPercept("L", RobotXY(1.0, 0.0), diag_cov(0.1, 0.1))
    far = LandmarkPercept("L", RobotXY(4.0, 0.0), diag_cov(0.4, 0.4))
    tiny = LandmarkPercept("L", RobotXY(4.0, 0.0), diag_cov(1e-6, 1e-6))
    rej: Counter[str] = Counter()
    obs = observations_from_percepts((near, far, tiny), pp, rej)
    assert len(obs) == 3 and not rej
    # the same relative error: 0.1 at 1 m and 0.4 at 4 m give the same relative sigma
    assert obs.inv_var_rel[0] == pytest.approx(obs.inv_var_rel[1], rel=1e-6)
    # an over-confident covariance is raised to the floor that grows with distance
    floor = pp.min_sigma_m + pp.min_sigma_per_m * 4.0
    s_rel = pp.sigma_scale * math.hypot(pp.rel_sigma_floor, floor / 4.0)
    assert 1 / math.sqrt(obs.inv_var_rel[2]) == pytest.approx(s_rel, rel=1e-6)
    # a covariance elongated along the line of sight loosens the distance, not the bearing
    radial = LandmarkPercept("L", RobotXY(2.0, 0.0), ((0.09, 0.0), (0.0, 0.01)))
    o2 = observations_from_percepts((radial,), pp, Counter())
    assert o2.inv_var_rel[0] < o2.inv_var_bearing[0] * 0.25


@pytest.mark.parametrize(
    ("percept", "reason"),
    [
        (LandmarkPercept("L", RobotXY(math.nan, 1.0), diag_cov(0.1, 0.1)), "nonfinite_percept"),
        (LandmarkPercept("T", RobotXY(1.0, math.inf), diag_cov(0.1, 0.1)), "nonfinite_percept"),
        (
            LandmarkPercept("X", RobotXY(1.0, 1.0), diag_cov(0.1, 0.1), math.nan),
            "nonfinite_percept",
        ),
        (LandmarkPercept("L", RobotXY(1.0, 1.0), ((0.1, 0.0), (0.0, -0.1))), "bad_covariance"),
        (LandmarkPercept("L", RobotXY(1.0, 1.0), ((0.1, 0.2), (0.2, 0.1))), "bad_covariance"),
        (LandmarkPercept("L", RobotXY(1.0, 1.0), ((0.1, 0.0), (0.05, 0.1))), "bad_covariance"),
        (LandmarkPercept("L", RobotXY(1.0, 1.0), ((math.nan, 0.0), (0.0, 0.1))), "bad_covariance"),
        (LandmarkPercept("L", RobotXY(30.0, 1.0), diag_cov(0.1, 0.1)), "percept_out_of_range"),
        (LandmarkPercept("L", RobotXY(0.0, 0.0), diag_cov(0.1, 0.1)), "percept_out_of_range"),
        (LandmarkPercept("line", RobotXY(1.0, 0.0), diag_cov(0.1, 0.1)), "unknown_landmark_kind"),  # type: ignore[arg-type]
    ],
)
def test_bad_percepts_are_rejected_and_counted(
    percept: LandmarkPercept, reason: str, loc_params: LocalizationParams
) -> None:
    good = LandmarkPercept("L", RobotXY(2.0, 0.5), diag_cov(0.1, 0.1))
    rej: Counter[str] = Counter()
    obs = observations_from_percepts((percept, good), loc_params.percepts, rej)
    assert len(obs) == 1
    assert rej == Counter({reason: 1})


def test_landmark_map_matches_field(field: FieldGeometry, lmap: LandmarkMap) -> None:
    n_pts = len(field.intersections) + len(field.goal_posts) + len(field.penalty_marks)
    assert len(lmap) == n_pts
    # the Voronoi grid gives the nearest landmark of the group
    rng = np.random.default_rng(1)
    fx = rng.uniform(-5, 5, 200)
    fy = rng.uniform(-3.5, 3.5, 200)
    got = lmap.nearest_landmark(np.full(200, GROUP_L), fx, fy)
    sl = lmap.slices[GROUP_L]
    d = np.hypot(fx[:, None] - lmap.xy[None, sl, 0], fy[:, None] - lmap.xy[None, sl, 1])
    best = d.min(axis=1)
    d_got = np.hypot(fx - lmap.xy[got, 0], fy - lmap.xy[got, 1])
    # exact up to the grid's resolution (half a cell diagonal)
    assert np.all(d_got - best <= lmap.grid_cell_m * 0.75)
    assert FieldXY(*lmap.xy[got[0]]) in [i.position for i in field.intersections if i.type == "L"]


def test_shift_percepts_compensates_latency(field: FieldGeometry) -> None:
    """A percept taken at exposure, moved by the odometry since, equals what the robot would
    see now."""
    from goalie.modeling.localization.observations import shift_percepts

    then = Pose2D(-3.0, 0.5, 0.3)
    delta = Pose2D(0.05, -0.02, 0.12)
    now = then.compose(delta)
    lm = next(i for i in field.intersections if i.name == "own_penalty_area_l_left")
    seen = LandmarkPercept(
        "L", then.to_robot(lm.position), ((0.04, 0.01), (0.01, 0.01)), lm.orientation - then.theta
    )
    (moved,) = shift_percepts((seen,), delta)
    expect = now.to_robot(lm.position)
    assert moved.position.x == pytest.approx(expect.x, abs=1e-12)
    assert moved.position.y == pytest.approx(expect.y, abs=1e-12)
    assert moved.orientation == pytest.approx(lm.orientation - now.theta, abs=1e-12)
    # the covariance turns with the frame: same eigenvalues, trace kept
    c0 = np.array(seen.covariance)
    c1 = np.array(moved.covariance)
    np.testing.assert_allclose(np.linalg.eigvalsh(c0), np.linalg.eigvalsh(c1), atol=1e-12)
    assert c1[0, 1] == pytest.approx(c1[1, 0])
    assert not np.allclose(c0, c1)


def test_kld_sample_count_follows_fox_2003() -> None:
    # k bins, eps 0.05, 99 %: the chi-square quantile chi2_{k-1, 0.99} / (2 eps); exact
    # quantiles 9.21 (k=3), 21.67 (k=10), 50.89 (k=31) against Wilson-Hilferty
    assert kld_sample_count(1, 0.05, 2.326) == 1.0
    assert kld_sample_count(3, 0.05, 2.326) == pytest.approx(9.21 / 0.1, rel=0.02)
    assert kld_sample_count(10, 0.05, 2.326) == pytest.approx(21.67 / 0.1, rel=0.01)
    assert kld_sample_count(31, 0.05, 2.326) == pytest.approx(50.89 / 0.1, rel=0.01)
    # a looser bound needs fewer particles
    assert kld_sample_count(10, 0.1, 2.326) < kld_sample_count(10, 0.05, 2.326)


def test_occupied_bins_counts_distinct_cells() -> None:
    p = np.array([[0.01, 0.01, 0.0], [0.02, 0.03, 0.01], [0.25, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert occupied_bins(p, 0.2, 0.26) == 3
    # negative coordinates and headings near -pi get cells of their own
    q = np.array([[-0.01, -0.01, -math.pi + 0.01], [0.01, 0.01, math.pi - 0.01]])
    assert occupied_bins(q, 0.2, 0.26) == 2
    assert occupied_bins(np.zeros((50, 3)), 0.2, 0.26) == 1
