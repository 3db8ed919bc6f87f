"""Defence policies behind `behavior.defence_policy.DefencePolicy` (issue 5): `ours`, `thesis`,
the peer teams' rules `bhuman`, `hulks`, `naodevils`, `runswift` (from FACTS §5), `stand` and
`oracle`. Parameters: config/policy_<name>.toml. Build one with `make_policy`."""

from __future__ import annotations

from goalie.behavior.defence_policy import DefencePolicy
from goalie.config import Settings
from goalie.geometry.field import FieldGeometry

POLICY_NAMES = ("ours", "thesis", "bhuman", "hulks", "naodevils", "runswift", "stand", "oracle")


def make_policy(name: str, settings: Settings, field: FieldGeometry) -> DefencePolicy:
    """The policy called `name` with its parameters from `settings`; ValueError names the known
    policies when `name` is unknown."""
    if name == "ours":
        from goalie.behavior.policies.ours import OursParams, OursPolicy

        return OursPolicy(settings.load(OursParams, "policy_ours"), field)
    if name == "thesis":
        from goalie.behavior.policies.thesis import ThesisParams, ThesisPolicy

        return ThesisPolicy(settings.load(ThesisParams, "policy_thesis"))
    if name == "bhuman":
        from goalie.behavior.policies.bhuman import BHumanParams, BHumanPolicy

        return BHumanPolicy(settings.load(BHumanParams, "policy_bhuman"))
    if name == "hulks":
        from goalie.behavior.policies.hulks import HulksParams, HulksPolicy

        return HulksPolicy(settings.load(HulksParams, "policy_hulks"))
    if name == "naodevils":
        from goalie.behavior.policies.naodevils import NaoDevilsParams, NaoDevilsPolicy

        return NaoDevilsPolicy(settings.load(NaoDevilsParams, "policy_naodevils"), field)
    if name == "runswift":
        from goalie.behavior.policies.runswift import RunswiftParams, RunswiftPolicy

        return RunswiftPolicy(settings.load(RunswiftParams, "policy_runswift"), field)
    if name == "stand":
        from goalie.behavior.policies.stand import StandPolicy

        return StandPolicy()
    if name == "oracle":
        from goalie.behavior.policies.oracle import OracleParams, OraclePolicy

        return OraclePolicy(settings.load(OracleParams, "policy_oracle"), field)
    raise ValueError(f"unknown defence policy '{name}' (known: {', '.join(POLICY_NAMES)})")


__all__ = ["POLICY_NAMES", "make_policy"]
