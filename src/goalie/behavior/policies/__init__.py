"""Defence policies behind `behavior.defence_policy.DefencePolicy` (issue 5): `ours`, `thesis`,
the peer teams' rules `bhuman`, `hulks`, `naodevils`, `runswift` (from FACTS §5), `stand` and
`oracle`; each peer also as `<peer>@own-body` (its rules with its team's published motion
timings, `policies/own_body.py`); a team's own class as `package.module:Class`
(`policies/plugin.py`). Parameters: config/policy_<name>.toml. Build one with `make_policy`."""

from __future__ import annotations

from typing import TYPE_CHECKING

from goalie.behavior.defence_policy import DefencePolicy
from goalie.config import Settings
from goalie.geometry.field import FieldGeometry

if TYPE_CHECKING:
    from goalie.behavior.policies.oracle import TruthChannel

POLICY_NAMES = ("ours", "thesis", "bhuman", "hulks", "naodevils", "runswift", "stand", "oracle")
PEERS = ("bhuman", "hulks", "naodevils", "runswift")
OWN_BODY_NAMES = tuple(f"{p}@own-body" for p in PEERS)
KNOWN = ", ".join((*POLICY_NAMES, *OWN_BODY_NAMES, "package.module:Class"))


def make_policy(name: str, settings: Settings, field: FieldGeometry) -> DefencePolicy:
    """The policy called `name` with its parameters from `settings`: a built-in name, a peer's
    `<peer>@own-body` profile (attribute `own_body_team` set: the agent then plays the motions
    at that team's timing), or a plug-in `package.module:Class` (guarded). ValueError names the
    known policies when `name` is unknown (`PolicyLoadError`, a ValueError, for plug-ins)."""
    from goalie.behavior.policies.own_body import split_name
    from goalie.behavior.policies.plugin import is_plugin_name, load_plugin

    if is_plugin_name(name):
        return load_plugin(name, settings, field)
    base, own = split_name(name)
    if own and base not in PEERS:
        raise ValueError(f"unknown defence policy '{name}' (known: {KNOWN})")
    if own and settings.keeper_body() == "dynamic":
        raise ValueError(
            f"defence policy '{name}': the @own-body profiles play our keyframe motions at a"
            " team's published timing, which only the kinematic body can; add"
            """ --set 'sim.body="kinematic"'"""
        )
    pol = _builtin(base, settings, field)
    if own:
        pol.name = name
        pol.own_body_team = base  # type: ignore[attr-defined]
    return pol


def _builtin(name: str, settings: Settings, field: FieldGeometry) -> DefencePolicy:
    if name == "ours":
        from goalie.behavior.policies.ours import OursParams, OursPolicy
        from goalie.behavior.policies.penalty_cover import load_penalty_cover

        return OursPolicy(
            settings.load(OursParams, "policy_ours"),
            field,
            load_penalty_cover(settings.keeper_body()),
        )
    if name == "thesis":
        from goalie.behavior.policies.thesis import ThesisParams, ThesisPolicy

        return ThesisPolicy(settings.load(ThesisParams, "policy_thesis"), field)
    if name == "bhuman":
        from goalie.behavior.policies.bhuman import BHumanParams, BHumanPolicy

        return BHumanPolicy(settings.load(BHumanParams, "policy_bhuman"), field)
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
    raise ValueError(f"unknown defence policy '{name}' (known: {KNOWN})")


def truth_channel(policy: DefencePolicy) -> TruthChannel | None:
    """The oracle's truth channel, for the agent to fill; None for every other policy (a
    subclass of the oracle or a plug-in included: only the exact oracle class gets truth)."""
    from goalie.behavior.policies.oracle import OraclePolicy

    if type(policy) is OraclePolicy:
        return policy.truth
    return None


__all__ = ["KNOWN", "OWN_BODY_NAMES", "PEERS", "POLICY_NAMES", "make_policy", "truth_channel"]
