"""One frame, the same in every loop: the in-process loop (:func:`bridge.experiments.loop.fly`),
the SITL bridge's lockstep loop and its real-time loop (:mod:`bridge.sitl.lockstep`,
:mod:`bridge.sitl.realtime`) all fly :func:`fly_frames`, each giving it a narrow context:
the plant's side (the plant, its faults, its measurement), a :class:`Link` (how the state
reaches the controller and its command comes back, and the clock) and a record.

1. ``link.begin(k)``: False stops the run (a signal; lockstep also marks the cycle
   trace's start);
2. the faults due at the frame's time: the fault table's (in SITL a ground station's
   too);
3. the state measured: the plant's (in process through the MAVLink codec with ``wire``),
   JSBSim's and its sensors' in SITL;
4. ``link.exchange(k, state)``: the command in force from now on, or None (nothing new:
   the held one stays). In process: the controller's step, through the link model;
   lockstep: a datagram each way, waiting for the echo; real time: the state sent, then
   the wall clock until the frame's deadline, taking the newest command;
5. the command applied through the fault injector (a stuck surface overrides its own);
6. ``record(k, ...)``: the observers, or the truth row; False stops the run there (the
   plant does not step);
7. the plant's ``physics_ratio`` steps.

A link whose run is stopped inside its exchange (a signal, the peer's shutdown) raises
:class:`StoppedError`: that frame is not flown.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Generic, Protocol, TypeVar

from x33ftc_ctrl.codec.wire import StateFrame

S = TypeVar("S")
"""What a frame measures (the loop's state)."""
C = TypeVar("C")
"""A command as the link delivers it."""
S_contra = TypeVar("S_contra", contravariant=True)
C_co = TypeVar("C_co", covariant=True)


R = TypeVar("R")
"""What identifies a command in a state's report of it."""


class Held(Generic[R]):
    """The command in force, as the next state reports it (R1 of x33ftc_ctrl.law.step):
    its ``report`` and the frame it came into force (every loop's link keeps one)."""

    def __init__(self, report: R) -> None:
        self.report, self.since = report, 0

    def took(self, k: int, report: R) -> None:
        """The command in force from frame ``k`` on; another one restarts the count."""
        if report is not self.report:
            self.report, self.since = report, k

    def frames(self, k: int) -> int:
        """At frame ``k``'s state: the frames the command has been in force."""
        return max(k - self.since, 1)


def reported(sf: StateFrame, held: Held[tuple[tuple[float, ...], int]], k: int
             ) -> StateFrame:
    """Frame ``k``'s state frame with the report of the command ``held`` keeps in force
    (its controls and the state it answered)."""
    r = held.report
    return sf._replace(applied_controls=r[0], applied_usec=r[1], applied_frames=held.frames(k))


class StoppedError(Exception):
    """The run was stopped inside a frame's exchange; that frame is not flown."""


class Link(Protocol[S_contra, C_co]):
    def begin(self, k: int) -> bool:
        """Frame ``k`` starts; False: the run was stopped before it."""
        ...

    def exchange(self, k: int, state: S_contra) -> C_co | None:
        """Frame ``k``'s state to the controller; the command in force from now on, or None
        when nothing new has arrived (the held command stays)."""
        ...


class Commanded(Protocol):
    @property
    def t_s(self) -> float: ...

    def set_commands(self, deg: Sequence[float]) -> None: ...


class Frames(Generic[S, C]):
    """The plant's side of a loop: the plant, the faults due at a frame's time, the
    measurement, the commands as applied (``commands``: the fault injector's override of a
    stuck surface) and the plant's steps."""

    def __init__(self, plant: Commanded, faults: Callable[[float], None],
                 measure: Callable[[], S], commands: Callable[[C], Sequence[float]],
                 advance: Callable[[int], None], physics_ratio: int) -> None:
        self.plant, self.faults, self.measure = plant, faults, measure
        self.commands, self.advance, self.ratio = commands, advance, physics_ratio


def fly_frames(n: int, side: Frames[S, C], link: Link[S, C],
               record: Callable[[int, S, C, Sequence[float]], bool], held: C) -> int:
    """Fly ``n`` frames (the table above), ``held`` in force until the first command
    arrives; returns the frames flown."""
    plant, faults, measure, commands = side.plant, side.faults, side.measure, side.commands
    advance, ratio = side.advance, side.ratio
    begin, exchange = link.begin, link.exchange
    set_commands = plant.set_commands
    for k in range(n):
        if not begin(k):
            return k
        faults(plant.t_s)
        state = measure()
        try:
            got = exchange(k, state)
        except StoppedError:
            return k
        if got is not None:
            held = got
        applied = commands(held)
        set_commands(applied)
        if not record(k, state, held, applied):
            return k + 1
        advance(ratio)
    return n
