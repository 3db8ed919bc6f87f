"""Sockets that live beside a GameController on the same host (B1), hear broadcasts (B4), and
name the port that failed; all on loopback (127.0.0.1 and its broadcast 127.255.255.255)."""

import os
import socket
import subprocess
import sys
import time
from dataclasses import replace

import pytest

from goalie.config import Settings
from goalie.net.link import GameLink
from goalie.net.params import GameControllerParams
from goalie.net.receiver import GameControllerReceiver
from goalie.net.team_comm import TeamComm
from tests.net.helpers import gc_v18
from tests.net.test_team import free_port

LOOPBACK_BROADCAST = "127.255.255.255"


@pytest.fixture
def params() -> GameControllerParams:
    p = Settings().load(GameControllerParams, "gamecontroller")
    return replace(p, bind_address="127.0.0.1", port=0)


def controller_socket(port: int) -> socket.socket:
    """A socket bound the way the GameControllers bind the team port: address and port reuse."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
    s.bind(("127.0.0.1", port))
    return s


def broadcaster() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
    return s


def test_default_binds_the_wildcard_for_a_real_field():
    # Only a wildcard-bound socket hears the controller's broadcasts on a real field (B4).
    p = Settings().load(GameControllerParams, "gamecontroller")
    assert p.bind_address == "0.0.0.0" and p.listen_broadcast


@pytest.mark.parametrize("controller_first", [True, False])
def test_team_port_coexists_with_a_controller(params, controller_first):
    """B1: the controller binds the team port with reuse; either may start first."""
    port = free_port()
    team = replace(params.team, bind_port=port, destination_port=port)
    ctl = controller_socket(port) if controller_first else None
    comm = TeamComm(team, "127.0.0.1", 5, 1)
    try:
        if ctl is None:
            ctl = controller_socket(port)
        assert comm.address == ("127.0.0.1", port)
    finally:
        comm.close()
        if ctl is not None:
            ctl.close()


def test_two_robots_on_one_host_share_the_gc_port_and_both_hear_its_broadcast(params):
    """Several simulated robots (or a robot and a monitor) share port 3838 on one host; the
    controller's broadcast reaches every one of them (B1 + B4)."""
    a = GameControllerReceiver(params, 5, 1)
    b = GameControllerReceiver(params, 5, 2, port=a.address[1])
    tx = broadcaster()
    try:
        tx.sendto(gc_v18(1, teams=(5, 7)), (LOOPBACK_BROADCAST, a.address[1]))
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline and not (a.tracker.accepted and b.tracker.accepted):
            a.poll(1.0)
            b.poll(1.0)
            time.sleep(0.01)
        assert a.tracker.accepted == 1 and b.tracker.accepted == 1
        assert a.poll(1.0).state == "playing" and b.poll(1.0).player_number == 2
    finally:
        a.close()
        b.close()
        tx.close()


def test_a_broadcast_reaches_a_receiver_bound_to_a_unicast_address(params):
    """B4: bound to the robot's own address (127.0.0.1 here), the controller's broadcast
    (127.255.255.255 on loopback) is still received, and unicast too."""
    rx = GameControllerReceiver(params, 5, 1)
    tx = broadcaster()
    try:
        port = rx.address[1]
        tx.sendto(gc_v18(1, state=1, teams=(5, 7)), (LOOPBACK_BROADCAST, port))
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline and rx.tracker.accepted < 1:
            rx.poll(1.0)
            time.sleep(0.01)
        assert rx.tracker.accepted == 1 and rx.poll(1.0).state == "ready"
        tx.sendto(gc_v18(2, state=2, teams=(5, 7)), ("127.0.0.1", port))
        while time.monotonic() < deadline and rx.tracker.accepted < 2:
            rx.poll(1.1)
            time.sleep(0.01)
        assert rx.tracker.accepted == 2 and rx.poll(1.1).state == "set"
    finally:
        rx.close()
        tx.close()


def test_teammates_broadcasts_reach_the_team_port(params):
    """B4 for team messages: a teammate broadcasts; our socket bound to our address hears it."""
    from goalie.net.team_message import encode_team_message
    from tests.net.test_team import message

    port = free_port()
    team = replace(params.team, bind_port=port, destination_port=port)
    comm = TeamComm(team, "127.0.0.1", 5, 1)
    tx = broadcaster()
    try:
        tx.sendto(
            encode_team_message(replace(message(), player_number=3)), (LOOPBACK_BROADCAST, port)
        )
        deadline = time.monotonic() + 2.0
        mates: tuple = ()
        while time.monotonic() < deadline and not mates:
            mates = comm.receive(10.0)
            time.sleep(0.01)
        assert [m.player_number for m in mates] == [3]
    finally:
        comm.close()
        tx.close()


def test_a_busy_team_port_is_named_in_the_error(params):
    """A socket bound without reuse (not a GameController) holds the team port: the error names
    the team port and its number, not the GameController port."""
    holder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    holder.bind(("127.0.0.1", 0))
    port = holder.getsockname()[1]
    try:
        team = replace(params.team, enabled=True, bind_port=port)
        with pytest.raises(OSError) as e:
            GameLink(replace(params, team=team), 5, 1)
        text = str(e.value)
        assert "team port" in text and f"127.0.0.1:{port}" in text
        assert "GameController" not in text
    finally:
        holder.close()


def test_run_names_the_busy_port_in_one_line():
    holder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    holder.bind(("127.0.0.1", 0))
    port = holder.getsockname()[1]
    try:
        p = subprocess.run(
            [
                sys.executable, "-m", "goalie.cli", "run", "--team", "3", "--gc-bind",
                "127.0.0.1", "--gc-port", "0", "--set", f"gamecontroller.team.bind_port={port}",
                "--duration", "1",
            ],
            capture_output=True,
            text=True,
            timeout=120,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )  # fmt: skip
    finally:
        holder.close()
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr
    assert "team port" in lines[0] and str(port) in lines[0] and "3838" not in lines[0]
