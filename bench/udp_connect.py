"""Benchmark: what a connected UDP socket saves on loopback, against ``sendto`` to an address.

The lockstep cycle spends about 24 us in its two ``sendto`` calls (docs/benchmarks.md). A
socket ``connect()``ed to its peer sends with ``send`` (no address to parse, the route
cached) and is handed only its peer's datagrams by the kernel; a second, unconnected socket
bound to the same port with SO_REUSEPORT then receives everything else, so that foreign
datagrams can still be counted. This measures, in one run and alternating the cases:

- ``sendto_us``, ``send_connected_us``: median microseconds per call of a 319-byte datagram
  (the bridge's state datagram) to a receiving socket drained by another process;
- ``connected_over_sendto``: their ratio;
- ``foreign_seen_by_unconnected``: of 100 datagrams from a third socket, how many the
  unconnected REUSEPORT socket received while the connected one got none (the honest count
  of foreign datagrams survives connect()).

Prints one JSON object on the last line.
"""

from __future__ import annotations

import contextlib
import json
import multiprocessing as mp
import socket
import statistics
import time

PAYLOAD = b"\xfd" + bytes(318)


def _drain(port: int, stop: mp.synchronize.Event) -> None:  # type: ignore[name-defined]
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", port))
    s.settimeout(0.05)
    while not stop.is_set():
        with contextlib.suppress(TimeoutError):
            s.recv(2048)


def _time(call, n: int = 2000) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter_ns()
        call()
        out.append((time.perf_counter_ns() - t0) / 1000.0)
    return out


def main() -> dict[str, float]:
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    stop = mp.Event()
    sink = mp.Process(target=_drain, args=(port, stop), daemon=True)
    sink.start()
    time.sleep(0.5)  # the sink binds (a setup wait, not a measurement)
    addr = ("127.0.0.1", port)
    a = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    b.connect(addr)
    plain, conn = [], []
    for _ in range(10):
        plain += _time(lambda: a.sendto(PAYLOAD, addr))
        conn += _time(lambda: b.send(PAYLOAD))
    stop.set()
    sink.join(timeout=5)
    # foreign datagrams: a connected and an unconnected socket on one port (SO_REUSEPORT)
    peer = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    peer.bind(("127.0.0.1", 0))
    hot = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    hot.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
    hot.bind(("127.0.0.1", 0))
    side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    side.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
    side.bind(hot.getsockname())
    hot.connect(peer.getsockname())
    foreign = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    for _ in range(100):
        foreign.sendto(b"x", hot.getsockname())
        peer.sendto(b"p", hot.getsockname())
    hot.setblocking(False)
    side.setblocking(False)

    def count(s: socket.socket, want: bytes) -> int:
        n = 0
        end = time.monotonic() + 2.0
        while time.monotonic() < end:
            try:
                n += s.recv(16) == want
            except BlockingIOError:
                if n >= 100:
                    break
                time.sleep(0.001)
        return n

    got_peer, got_side = count(hot, b"p"), count(side, b"x")
    res = {"sendto_us": round(statistics.median(plain), 3),
           "send_connected_us": round(statistics.median(conn), 3),
           "connected_over_sendto": round(statistics.median(conn) / statistics.median(plain), 3),
           "peer_seen_by_connected": got_peer, "foreign_seen_by_unconnected": got_side}
    print(json.dumps(res))
    return res


if __name__ == "__main__":
    main()
