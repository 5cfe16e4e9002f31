"""What the vehicle sends to a ground station: messages packed into one datagram.

Every ground-station message goes through :class:`Outbox`: packed by pymavlink (signed
when a key is set), the sender's sequence number advanced per frame (pymavlink advances it
only in ``send()``), and flushed as one datagram to the ground station or to the source of
the request being answered. Sending is best effort: nobody listening is not an error.
"""

from __future__ import annotations

import contextlib
import socket
from typing import Any

from pymavlink.dialects.v20 import common as mavlink


class Outbox:
    def __init__(self, sock: socket.socket, gcs_addr: tuple[str, int],
                 tx: mavlink.MAVLink) -> None:
        self.sock, self.gcs_addr, self.tx = sock, gcs_addr, tx
        self._out: list[bytes] = []

    def queue(self, msg: Any) -> None:
        self._out.append(msg.pack(self.tx))
        self.tx.seq = (self.tx.seq + 1) & 0xFF  # pymavlink advances it only in send()

    def pending(self) -> int:
        return len(self._out)

    def flush(self, addr: tuple[str, int] | None = None) -> None:
        if not self._out:
            return
        data, self._out = b"".join(self._out), []
        with contextlib.suppress(OSError):  # nobody listening: telemetry is best effort
            self.sock.sendto(data, addr or self.gcs_addr)

    def statustext(self, severity: int, text: str) -> None:
        """A STATUSTEXT (cut to the message's 50 characters), sent at once."""
        self.queue(mavlink.MAVLink_statustext_message(severity, text[:50].encode()))
        self.flush()

    def ack(self, msg: Any, result: int) -> None:
        """COMMAND_ACK for the COMMAND_LONG ``msg``, to its sender."""
        self.queue(mavlink.MAVLink_command_ack_message(
            msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()))


def msg_name(raw: Any) -> str:
    """A char[16] field (param_id) as text."""
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", "replace")
    return str(raw).split("\x00", 1)[0]
