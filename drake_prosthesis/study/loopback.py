"""A private network namespace whose only interface is loopback, for a local Ray instance.

Ray 2.61 binds its GCS server, raylet and workers to every interface (``ss -ltn`` shows them on
``*``) and turns a requested node address of 127.0.0.1 into the machine's outward address
(``ray._private.services.resolve_ip_for_localhost``), so no setting keeps a local instance off
the network. A process that enters a new user and network namespace (Linux
``unshare(CLONE_NEWUSER | CLONE_NEWNET)``, allowed without privileges where user namespaces are
enabled) sees only its own loopback device: whatever it and its children bind, on whatever
address, can be reached only from inside, and nothing from outside the machine (or from other
processes on it) can connect. Files, pipes and shared memory are shared as before, so results
flow back unchanged.
"""

from __future__ import annotations

import ctypes
import fcntl
import os
import socket
import struct

CLONE_NEWUSER = 0x10000000
CLONE_NEWNET = 0x40000000
_SIOCGIFFLAGS, _SIOCSIFFLAGS, _IFF_UP = 0x8913, 0x8914, 0x1
_IFREQ = "16sH14x"  # struct ifreq: name, flags, padding


class NamespaceUnavailable(OSError):
    """This machine does not let an unprivileged process create a network namespace."""


def enter_loopback_namespace() -> None:
    """Move this (single-threaded) process into a new network namespace with loopback up.

    Raises :class:`NamespaceUnavailable` where user namespaces are disabled (some containers,
    ``kernel.unprivileged_userns_clone=0``) or the platform is not Linux.
    """
    uid, gid = os.getuid(), os.getgid()
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        unshare = libc.unshare
    except (OSError, AttributeError) as err:
        raise NamespaceUnavailable(f"no unshare() on this platform ({err})") from None
    if unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0:
        errno = ctypes.get_errno()
        raise NamespaceUnavailable(errno, f"unshare(CLONE_NEWUSER | CLONE_NEWNET): {os.strerror(errno)}")
    # Keep our own uid/gid inside, so files written there belong to the user as before.
    for name, text in (("setgroups", "deny"), ("uid_map", f"{uid} {uid} 1"), ("gid_map", f"{gid} {gid} 1")):
        with open(f"/proc/self/{name}", "w") as f:
            f.write(text)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        flags = struct.unpack(_IFREQ, fcntl.ioctl(s, _SIOCGIFFLAGS, struct.pack(_IFREQ, b"lo", 0)))[1]
        fcntl.ioctl(s, _SIOCSIFFLAGS, struct.pack(_IFREQ, b"lo", flags | _IFF_UP))


def network_interfaces() -> list[str]:
    """Names of the network devices this process's network namespace has (``/proc/net/dev``)."""
    with open("/proc/self/net/dev") as f:
        lines = f.read().splitlines()[2:]
    return sorted(line.split(":", 1)[0].strip() for line in lines)


def listening_sockets(pid: int | str = "self") -> list[tuple[str, int]]:
    """(address, port) of every listening TCP socket in ``pid``'s network namespace.

    Read from ``/proc/PID/net/tcp`` and ``tcp6``, which show the namespace of that process (so
    this sees inside a namespace that ``ss`` run outside it does not). IPv4-mapped IPv6
    addresses are given as IPv4.
    """
    out = []
    for name, family in (("tcp", socket.AF_INET), ("tcp6", socket.AF_INET6)):
        try:
            with open(f"/proc/{pid}/net/{name}") as f:
                rows = f.read().splitlines()[1:]
        except FileNotFoundError:
            continue
        for row in rows:
            fields = row.split()
            if fields[3] != "0A":  # TCP_LISTEN
                continue
            hex_addr, hex_port = fields[1].split(":")
            raw = bytes.fromhex(hex_addr)
            # /proc prints each 32-bit word in host (little-endian) order
            raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
            addr = socket.inet_ntop(family, raw)
            if addr.startswith("::ffff:") and "." in addr:
                addr = addr[len("::ffff:"):]
            out.append((addr, int(hex_port, 16)))
    return out


def is_loopback(address: str) -> bool:
    """True for 127.0.0.0/8 and ::1."""
    import ipaddress

    return ipaddress.ip_address(address).is_loopback
