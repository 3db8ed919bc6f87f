"""UDP endpoints that share their port with a GameController on the same host and hear broadcasts.

Both GameControllers (SPL GameController3, HSL GameController) bind the team ports
(10000 + team) with address and port reuse to watch the team messages, and several robots of a
simulated game share one host: a socket bound without `SO_REUSEADDR` / `SO_REUSEPORT` would fail
(or make the controller fail). Every socket here sets both.

Broadcasts reach a UDP socket on Linux only when it is bound to the wildcard address (0.0.0.0) or
to the broadcast address itself, never when bound to a unicast address. So an endpoint bound to a
unicast address (the robot's own, or 127.0.0.1 in tests) also binds a second socket, on the same
port, to that address's broadcast address (the /8 of loopback, else the interface's netmask),
and reads both. Sending goes through the first socket.

A bind that fails raises `BindError` (an `OSError`) whose message names the port's role, the
address and the port, so the user knows which of the sockets collided."""

from __future__ import annotations

import ipaddress
import socket
import struct
import sys

Address = tuple[str, int]
WILDCARD = "0.0.0.0"


class BindError(OSError):
    """A socket could not be bound; `str()` names what it was for, the address and the port."""

    def __init__(self, role: str, address: str, port: int, cause: OSError) -> None:
        self.role = role
        self.address = address
        self.port = port
        reason = cause.strerror or str(cause)
        super().__init__(cause.errno, f"cannot bind the {role} {address}:{port}: {reason}")

    def __str__(self) -> str:
        return str(self.strerror)


def _interface_netmask(address: str) -> str | None:
    """The netmask of the local interface that has `address` (Linux ioctls); None if unknown."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not Linux
        return None
    siocgifaddr, siocgifnetmask = 0x8915, 0x891B
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        for _index, name in socket.if_nameindex():
            req = struct.pack("256s", name.encode()[:15])
            try:
                got = fcntl.ioctl(s.fileno(), siocgifaddr, req)
                if socket.inet_ntoa(got[20:24]) != address:
                    continue
                mask = fcntl.ioctl(s.fileno(), siocgifnetmask, req)
            except OSError:
                continue
            return socket.inet_ntoa(mask[20:24])
    return None


def broadcast_address_of(address: str) -> str | None:
    """The directed broadcast address that reaches `address` (127.255.255.255 for loopback; the
    interface's for a local unicast address); None for the wildcard, a broadcast or multicast
    address itself, or an address no local interface has."""
    ip = ipaddress.IPv4Address(address)
    if address == WILDCARD or ip.is_multicast or address == "255.255.255.255":
        return None
    if ip.is_loopback:
        return "127.255.255.255"
    mask = _interface_netmask(address)
    if mask is None:
        return None
    net = ipaddress.IPv4Network(f"{address}/{mask}", strict=False)
    if net.prefixlen >= 31 or ip == net.broadcast_address:
        return None
    return str(net.broadcast_address)


def drain(sock: socket.socket, limit: int) -> list[tuple[bytes, Address]]:
    """Up to `limit` waiting datagrams, without blocking."""
    out: list[tuple[bytes, Address]] = []
    while len(out) < limit:
        try:
            data, src = sock.recvfrom(4096)
        except (BlockingIOError, InterruptedError):
            break
        except OSError:
            # e.g. ICMP port unreachable reported on a UDP socket: nothing to read.
            break
        out.append((data, (str(src[0]), int(src[1]))))
    return out


def reusable_udp_socket(
    role: str, address: str, port: int, broadcast: bool = False
) -> socket.socket:
    """A non-blocking UDP socket bound to (address, port) with SO_REUSEADDR and SO_REUSEPORT
    (as the GameControllers bind); `BindError` names `role` if the bind fails."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        if hasattr(socket, "SO_REUSEPORT"):
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        if broadcast:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
        s.bind((address, port))
        s.setblocking(False)
    except OSError as e:
        s.close()
        raise BindError(role, address, port, e) from None
    return s


class UdpEndpoint:
    """One port: the socket bound to the configured address, plus one bound to that address's
    broadcast address when it is a unicast address (`listen_broadcast`)."""

    def __init__(
        self,
        role: str,
        address: str,
        port: int,
        broadcast: bool = False,
        listen_broadcast: bool = True,
    ) -> None:
        self.role = role
        self.sock = reusable_udp_socket(role, address, port, broadcast)
        self.socks = [self.sock]
        bcast = broadcast_address_of(address) if listen_broadcast else None
        if bcast is not None:
            bound_port = int(self.sock.getsockname()[1])
            try:
                self.socks.append(reusable_udp_socket(f"{role} (broadcasts)", bcast, bound_port))
            except BindError:
                self.sock.close()
                raise
        self.broadcast_address = bcast

    @property
    def address(self) -> Address:
        host, port = self.sock.getsockname()
        return str(host), int(port)

    def drain(self, limit: int) -> list[tuple[bytes, Address]]:
        """Up to `limit` waiting datagrams from each socket, without blocking."""
        out: list[tuple[bytes, Address]] = []
        for s in self.socks:
            out += drain(s, limit)
        return out

    def sendto(self, data: bytes, target: Address) -> None:
        self.sock.sendto(data, target)

    def close(self) -> None:
        for s in self.socks:
            s.close()
