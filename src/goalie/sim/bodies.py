"""The simulator with the keeper's body that `sim.body` names: the kinematic puppet
(`Simulator`) or the NAO under physics (`DynamicSimulator`). Every place that builds a simulator
with a keeper goes through `make_simulator`, so the choice is made once."""

from __future__ import annotations

from goalie.geometry.field import FieldGeometry
from goalie.geometry.kinematics import NaoDimensions
from goalie.sim.params import SimParams
from goalie.sim.realism import WorldParams
from goalie.sim.simulator import Simulator


def make_simulator(
    field: FieldGeometry,
    robot: NaoDimensions,
    params: SimParams,
    with_keeper: bool = True,
    realism: WorldParams | None = None,
) -> Simulator:
    """A `Simulator`, or a `DynamicSimulator` when there is a keeper and `params.body` is
    "dynamic"."""
    if with_keeper and params.body == "dynamic":
        # Imported here: it imports mujoco at once, which the kinematic simulator defers until
        # it renders (so that a missing GL back end is one clear error, not an import failure).
        from goalie.sim.dynamic_keeper import DynamicSimulator

        return DynamicSimulator(field, robot, params, with_keeper, realism)
    return Simulator(field, robot, params, with_keeper, realism)
