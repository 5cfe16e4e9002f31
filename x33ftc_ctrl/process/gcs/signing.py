"""MAVLink 2 signing on the ground-station link (``--signing-passphrase-file``).

The key is the SHA-256 of the passphrase, as MAVProxy's ``signing key PASSPHRASE`` makes it.
The vehicle signs everything it sends. Once signing is on, every incoming message must
carry a valid signature, as ArduPilot does: the one exception is RADIO_STATUS (a radio's
own report, which cannot be signed). ``--signing-allow-unsigned-reads`` also lets in the
requests that change nothing (:data:`READ_ONLY`): anyone on the link can then read the
parameters. The signature's timestamp must be newer than the last one of its stream (link
id, system, component); a new stream may start at most 60 s in the past. The signature is
checked before the timestamp is recorded, so forged frames cannot lock a stream out.
Unsigned, badly signed and replayed messages are counted (rx_nosig, rx_badsig, rx_replay)
and never answered.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Callable
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

SIGNING_EPOCH = 1420070400  # 2015-01-01, the MAVLink signing epoch
UNSIGNED_ALWAYS = frozenset({mavlink.MAVLINK_MSG_ID_RADIO_STATUS})
"""Let in unsigned even with signing on (as ArduPilot does)."""
READ_ONLY = frozenset({
    mavlink.MAVLINK_MSG_ID_HEARTBEAT, mavlink.MAVLINK_MSG_ID_PARAM_REQUEST_LIST,
    mavlink.MAVLINK_MSG_ID_PARAM_REQUEST_READ, mavlink.MAVLINK_MSG_ID_MISSION_REQUEST_LIST,
})
"""Requests that change nothing on the vehicle: let in unsigned only with
``--signing-allow-unsigned-reads``."""


def key_from_passphrase(passphrase: str) -> bytes:
    """MAVProxy's ``signing key``: SHA-256 of the passphrase."""
    return hashlib.sha256(passphrase.encode("utf-8")).digest()


def load_key(path: str | Path) -> bytes:
    p = Path(path)
    try:
        text = p.read_text().strip()
    except OSError as exc:
        raise ValueError(f"--signing-passphrase-file {p}: {exc.strerror}") from None
    if not text:
        raise ValueError(f"--signing-passphrase-file {p}: the passphrase is empty")
    return key_from_passphrase(text)


def signing_timestamp(now: float) -> int:
    """MAVLink signing time: 10 us units since 2015-01-01."""
    return int((max(now, SIGNING_EPOCH) - SIGNING_EPOCH) * 100_000)


def sign_outgoing(tx: mavlink.MAVLink, key: bytes) -> None:
    """Make ``tx`` sign every frame it packs, on link id 0, from the current time."""
    tx.signing.secret_key = key
    tx.signing.sign_outgoing = True
    tx.signing.link_id = 0
    tx.signing.timestamp = signing_timestamp(time.time())


class Verifier:
    """Checks incoming signatures: key, then per-stream timestamps (replay)."""

    def __init__(self, key: bytes, clock: Callable[[], float] = time.time,
                 allow_unsigned_reads: bool = False) -> None:
        self.key, self.clock = key, clock
        self.unsigned_ok = UNSIGNED_ALWAYS | (READ_ONLY if allow_unsigned_reads else frozenset())
        """Message ids let in without a signature."""
        self.streams: dict[tuple[int, int, int], int] = {}

    def check(self, raw: bytes, sysid: int, compid: int) -> str | None:
        """None if accepted, else 'unsigned', 'bad_signature' or 'replay'."""
        if len(raw) < 13 + 12 or not raw[2] & 1:
            return "unsigned"
        link_id = raw[-13]
        ts = int.from_bytes(raw[-12:-6], "little")
        if hashlib.sha256(self.key + raw[:-6]).digest()[:6] != raw[-6:]:
            return "bad_signature"
        stream = (link_id, sysid, compid)
        last = self.streams.get(stream)
        if last is not None:
            if ts <= last:
                return "replay"
        elif ts + 6_000_000 < signing_timestamp(self.clock()):
            return "replay"  # a new stream more than a minute old
        self.streams[stream] = ts
        return None
