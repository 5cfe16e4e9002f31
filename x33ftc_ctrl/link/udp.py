"""UDP sockets of both processes, and the datagrams the kernel dropped on them.

Every socket that hostile traffic can reach (both ends of the flight-model link, and the
ground-station socket) is made by :func:`udp_socket` with a large receive buffer, and its
kernel drop count is read by :func:`kernel_drops`.

The count is the socket's ``sk_drops``: datagrams that arrived while the receive queue was
full. It is the counter SO_RXQ_OVFL reports, but SO_RXQ_OVFL hands it over only with the
next datagram read, so drops after the last datagram would go unseen, and it costs an
ancillary buffer on every receive. ``getsockopt(SO_MEMINFO)`` (Linux >= 4.6) reads it on
demand, about 1 us, off the receive path. So, for every socket, at any moment:

    datagrams that arrived = datagrams read + kernel_drops(sock) + datagrams still queued
"""

from __future__ import annotations

import socket
import struct

SO_MEMINFO = getattr(socket, "SO_MEMINFO", 55)
"""Linux: the socket's memory counters, u32[SK_MEMINFO_VARS]."""
SK_MEMINFO_DROPS = 8
RCVBUF_BYTES = 1 << 22
"""Receive buffer asked for (the kernel caps it at net.core.rmem_max): room for a few
hundred milliseconds of a flood while the process is not scheduled."""


def udp_socket(bind: tuple[str, int], rcvbuf: int = RCVBUF_BYTES) -> socket.socket:
    """A UDP socket bound to ``bind`` with a receive buffer of up to ``rcvbuf`` bytes."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        sock.bind(bind)
    except OSError:
        sock.close()
        raise
    return sock


def kernel_drops(sock: socket.socket) -> int:
    """Datagrams the kernel dropped on ``sock`` since it was opened (0 where the platform
    cannot tell, or the socket is closed)."""
    try:
        raw = sock.getsockopt(socket.SOL_SOCKET, SO_MEMINFO, 4 * (SK_MEMINFO_DROPS + 1))
    except OSError:
        return 0
    if len(raw) < 4 * (SK_MEMINFO_DROPS + 1):
        return 0
    return int(struct.unpack_from("=I", raw, 4 * SK_MEMINFO_DROPS)[0])
