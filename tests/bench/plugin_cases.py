"""Bad plug-in policies for the CLI tests (imported by name: tests.bench.plugin_cases:X)."""

from goalie.representations.behavior import DefenceDecision


class Raises:
    name = "raises"

    def reset(self):
        pass

    def decide(self, inputs):
        raise RuntimeError("boom")


class Garbage:
    name = "garbage"

    def reset(self):
        pass

    def decide(self, inputs):
        return DefenceDecision("fly_away")  # not an action


class ReturnsNone:
    name = "none"

    def reset(self):
        pass

    def decide(self, inputs):
        return None


class NoDecide:
    def reset(self):
        pass


class BadInit:
    def __init__(self):
        raise ValueError("no config")

    def reset(self):
        pass

    def decide(self, inputs):
        return DefenceDecision("none")


NOT_A_CLASS = 3
