"""Test-only network impairment: a UDP proxy on loopback that drops, duplicates and
reorders datagrams with a seeded random generator, in both directions."""

from __future__ import annotations

import random
import select
import socket
import threading


class ImpairedLink:
    """Bridge process <-> proxy <-> controller. The bridge is given :attr:`address`; datagrams from
    the controller go back to the last address the bridge sent from."""

    def __init__(self, ctrl_addr: tuple[str, int], drop: float = 0.0, duplicate: float = 0.0,
                 reorder: float = 0.0, seed: int = 1) -> None:
        self.ctrl = ctrl_addr
        self.front = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.front.bind(("127.0.0.1", 0))
        self.back = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.back.bind(("127.0.0.1", 0))
        self.address = self.front.getsockname()
        self.p = (drop, duplicate, reorder)
        self.rng = random.Random(seed)
        self.bridge: tuple[str, int] | None = None
        self.held: dict[int, tuple[bytes, socket.socket, tuple[str, int]] | None] = {0: None,
                                                                                    1: None}
        self.counts = {"forwarded": 0, "dropped": 0, "duplicated": 0, "reordered": 0}
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _forward(self, way: int, data: bytes, out: socket.socket, dst: tuple[str, int]) -> None:
        drop, dup, reorder = self.p
        r = self.rng.random()
        if r < drop:
            self.counts["dropped"] += 1
            return
        held = self.held[way]
        if held is None and r < drop + reorder:
            self.held[way] = (data, out, dst)  # sent after the next datagram this way
            self.counts["reordered"] += 1
            return
        out.sendto(data, dst)
        self.counts["forwarded"] += 1
        if r > 1.0 - dup:
            out.sendto(data, dst)
            self.counts["duplicated"] += 1
        if held is not None:
            self.held[way] = None
            held[1].sendto(held[0], held[2])

    def _run(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select([self.front, self.back], [], [], 0.05)
            for s in ready:
                data, src = s.recvfrom(65535)
                if s is self.front:
                    self.bridge = src
                    self._forward(0, data, self.back, self.ctrl)
                elif self.bridge is not None:
                    self._forward(1, data, self.front, self.bridge)

    def close(self) -> None:
        self._stop.set()
        self.thread.join(timeout=2)
        self.front.close()
        self.back.close()


def via_impaired_link(links: list[ImpairedLink], **impairment: float):  # type: ignore[no-untyped-def]
    """A ``ctrl_via`` hook for :func:`bridge.sitl.run`: puts an :class:`ImpairedLink` in front
    of the controller (kept in ``links`` so the caller can read its counts and close it)."""

    def via(addr: str) -> str:
        host, port = addr.rsplit(":", 1)
        link = ImpairedLink((host, int(port)), **impairment)  # type: ignore[arg-type]
        links.append(link)
        return f"{link.address[0]}:{link.address[1]}"

    return via
