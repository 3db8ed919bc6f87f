"""`goalie run` as a long-running process on loopback: an external controller drives it, it
answers with return packets, and SIGINT stops it cleanly."""

import os
import select
import signal
import subprocess
import sys
import time

from goalie.net.codec import ReturnData, decode_return
from tests.net.helpers import gc_v18, loopback_socket
from tests.net.test_team import free_port


def _read_until(
    p: subprocess.Popen, text: str, timeout_s: float, seen: list[str] | None = None
) -> str:
    """The first stderr line containing `text` ('' on timeout or exit); every line read is
    appended to `seen`."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        ready, _, _ = select.select([p.stderr], [], [], max(0.0, deadline - time.monotonic()))
        if not ready:
            break
        line = p.stderr.readline().decode()
        if seen is not None:
            seen.append(line)
        if not line or text in line:
            return line
    return ""


def test_run_obeys_an_external_controller_and_stops_on_sigint():
    ctl = loopback_socket()
    ctl.setblocking(False)
    team_port = free_port()
    p = subprocess.Popen(
        [
            sys.executable, "-m", "goalie.cli", "run", "--backend", "sim", "--team", "12",
            "--player", "1", "--gc-bind", "127.0.0.1", "--gc-port", "0",
            "--set", f"gamecontroller.return_port={ctl.getsockname()[1]}",
            "--set", f"gamecontroller.team.bind_port={team_port}",
            "--set", f"gamecontroller.team.destination_port={team_port}",
        ],
        stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )  # fmt: skip
    try:
        head: list[str] = []
        line = _read_until(p, "listening for the GameController", 60.0, head)
        assert "listening for the GameController on 127.0.0.1:" in line, line
        port = int(line.split("127.0.0.1:")[1].split(";")[0])
        returns: list[ReturnData] = []
        n = 0
        t0 = time.monotonic()
        while time.monotonic() - t0 < 6.0 and len(returns) < 2:
            ctl.sendto(gc_v18(n % 256, teams=(3, 12)), ("127.0.0.1", port))
            ctl.sendto(b"garbage", ("127.0.0.1", port))
            n += 1
            time.sleep(0.1)
            while True:
                try:
                    data, _ = ctl.recvfrom(64)
                except BlockingIOError:
                    break
                r = decode_return(data)
                assert isinstance(r, ReturnData)
                returns.append(r)
        assert len(returns) >= 2
        assert all(r.team_number == 12 and r.player_number == 1 for r in returns)
        assert all(r.fallen in (0, 1) for r in returns)
        assert -4600 < returns[-1].pose_x_mm < -3500  # the keeper in front of its goal
        p.send_signal(signal.SIGINT)
        p.wait(timeout=20)
        # Through the buffered reader (communicate() would read the raw pipe and lose what
        # readline() above has buffered already).
        err = p.stderr.read()
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
        ctl.close()
    text = "".join(head) + err.decode()
    assert p.returncode in (0, 130)
    assert "Traceback" not in text
    assert "stopped after" in text and "dropped {'gc.header'" in text
    # One log line per game-state change, with its time: here only 'playing'.
    assert sum(" s: game playing" in line for line in text.splitlines()) == 1


def test_run_rejects_a_host_name_for_bind():
    p = subprocess.run(
        [sys.executable, "-m", "goalie.cli", "run", "--team", "3", "--gc-bind", "localhost"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 2
    assert "not an IPv4 address" in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
