"""The lockstep wait strategies (x33ftc_ctrl.link.wait) on real loopback sockets.

What a wait returns and when the adaptive rule switches depend only on whether the answer
was already queued when the poll window closed, which these tests decide themselves: no
timing enters an assertion."""

from __future__ import annotations

import socket

import pytest

from x33ftc_ctrl.link.wait import EPOCH, FALL_THROUGH, HOLD_MIN, STRATEGIES, Waiter, wait_arg


@pytest.fixture()
def pair():
    a = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    a.bind(("127.0.0.1", 0))
    b.bind(("127.0.0.1", 0))
    b.setblocking(False)
    yield a, b
    a.close()
    b.close()


def _answered_in_poll(w: Waiter, a: socket.socket, b: socket.socket) -> None:
    """The answer is queued before the poll (on loopback, sendto queues the datagram at the
    receiver before it returns): the poll's first try takes it."""
    w.begin()
    a.sendto(b"x", b.getsockname())
    got = w.poll(b)
    assert got is not None and got[0] == b"x"
    w.end()


def _answered_after_the_window(w: Waiter, a: socket.socket, b: socket.socket) -> None:
    """Nothing arrives within the window (nothing is sent until the poll gave up)."""
    w.begin()
    assert w.poll(b) is None
    w.will_block()
    a.sendto(b"y", b.getsockname())
    b.setblocking(True)
    assert b.recvfrom(64)[0] == b"y"
    b.setblocking(False)
    w.end()


def test_adaptive_keeps_polling_while_the_answers_come_in_the_window(pair) -> None:
    a, b = pair
    w = Waiter("adaptive", 0.002)
    for _ in range(3 * EPOCH):
        _answered_in_poll(w, a, b)
    r = w.record()
    assert r["polling_fraction"] == 1.0 and r["switches"] == 0
    assert r["answered_in_poll"] == 1.0 and r["waits"] == 3 * EPOCH
    # the window is learnt from the waits, within its bounds
    assert 50e-6 <= w.window <= 0.002


def test_adaptive_blocks_when_polling_fails_and_probes_again(pair) -> None:
    a, b = pair
    w = Waiter("adaptive", 0.0002)
    fails = int(FALL_THROUGH * EPOCH) + 1
    for _ in range(fails):  # the epoch ends as soon as this many waits outlasted the window
        _answered_after_the_window(w, a, b)
    assert not w.polling and w.window == 0.0 and w.switches == 1
    # blocking now: the poll is a single try, so an empty socket gives None at once
    w.begin()
    assert w.poll(b) is None
    w.will_block()
    a.sendto(b"z", b.getsockname())
    b.setblocking(True)
    b.recvfrom(64)
    b.setblocking(False)
    w.end()
    for _ in range(2 * HOLD_MIN * EPOCH - 1):  # the hold doubled after the first failure
        _answered_after_the_window(w, a, b)
    assert w.polling and w.switches == 2  # the probe
    for _ in range(fails):  # it fails again: back to blocking
        _answered_after_the_window(w, a, b)
    assert not w.polling and w.switches == 3


@pytest.mark.parametrize("strategy", ["poll", "block", "yield"])
def test_fixed_strategies_never_switch(pair, strategy: str) -> None:
    a, b = pair
    w = Waiter(strategy, 0.0002)
    for _ in range(2 * EPOCH):
        _answered_after_the_window(w, a, b)
    r = w.record()
    assert r["switches"] == 0 and r["strategy"] == strategy
    assert r["polling_fraction"] == (0.0 if strategy == "block" else 1.0)
    assert r["answered_in_poll"] == 0.0


def test_an_unknown_strategy_is_a_clear_error() -> None:
    assert set(STRATEGIES) == {"adaptive", "poll", "block", "yield"}
    with pytest.raises(ValueError, match="--wait must be one of adaptive, poll, block, yield;"
                                         " got 'spin'"):
        wait_arg("spin")
