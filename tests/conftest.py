import os

os.environ.setdefault("MUJOCO_GL", "osmesa")
os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

import pytest

from goalie.config import Settings
from goalie.geometry.field import FieldDimensions, FieldGeometry
from goalie.geometry.kinematics import NaoDimensions


@pytest.fixture(scope="session")
def settings() -> Settings:
    return Settings()


@pytest.fixture(scope="session")
def kinematic_settings() -> Settings:
    """The settings with the kinematic puppet as the keeper's body (the default is the dynamic
    NAO): for the facts of the puppet itself and of what only it can do."""
    s = Settings()
    s.add_override('sim.body="kinematic"')
    return s


@pytest.fixture(scope="session")
def field(settings: Settings) -> FieldGeometry:
    return FieldGeometry(settings.load(FieldDimensions, "field"))


@pytest.fixture(scope="session")
def nao(settings: Settings) -> NaoDimensions:
    return settings.load(NaoDimensions, "robot")


@pytest.fixture(autouse=True, scope="session")
def _loopback_only():
    """Tests bind loopback addresses only (the configuration's wildcard default is for a real
    field): a bind elsewhere fails the test that made it."""
    import ipaddress
    import socket

    original = socket.socket.bind

    def bind(self: socket.socket, address: object) -> None:
        if self.family == socket.AF_INET and isinstance(address, tuple):
            host = str(address[0])
            if not ipaddress.IPv4Address(host or "0.0.0.0").is_loopback:
                raise AssertionError(f"a test bound a non-loopback address: {address!r}")
        original(self, address)  # type: ignore[arg-type]

    socket.socket.bind = bind  # type: ignore[method-assign]
    yield
    socket.socket.bind = original  # type: ignore[method-assign]
