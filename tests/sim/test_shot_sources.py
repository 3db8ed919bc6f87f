"""Every command that plays seeded random shots plays the same ones, however many."""

import itertools

from goalie.sim.shots import iter_random_shots, random_shots


def test_a_longer_run_begins_with_the_same_shots(field):
    long = random_shots(field, 250, seed=3)
    assert random_shots(field, 120, seed=3) == long[:120]
    assert list(itertools.islice(iter_random_shots(field, 3), 250)) == long
    assert len({s.seed for s in long}) == 250  # each shot its own episode seed
    assert random_shots(field, 5, seed=4) != long[:5]


def test_robot_sim_plays_the_shots_of_goalie_sim(field):
    from goalie.port.robot_sim import RobotSim

    class _Stub:  # only the shot source is exercised
        seed = 2
        world = type("W", (), {"field": field})()

    source = RobotSim._shot_source(_Stub())  # type: ignore[arg-type]
    assert list(itertools.islice(source, 150)) == random_shots(field, 150, seed=2)
