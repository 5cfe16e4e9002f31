"""Each fault kind changes the flight model as specified."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from bridge.inputs import InputError
from bridge.plants.faults import Fault, FaultInjector
from bridge.plants.jsbsim import JSBSimPlant
from bridge.scenarios import load_scenario, shipped_scenarios


def _fly(faults: list[Fault], cmd: list[float], seconds: float = 3.0,
         cmd_after: list[float] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run the plant at 250 Hz frames; returns t, positions, effectiveness of rft."""
    p = JSBSimPlant(physics_hz=1000.0)
    inj = FaultInjector(faults, p.vehicle.surface_names)
    ts, pos, eff, moment = [], [], [], []
    for _k in range(round(seconds * 250)):
        t = p.t_s
        inj.apply(p, t, p.surface_positions_deg)
        c = cmd_after if (cmd_after is not None and t >= 1.5) else cmd
        p.set_commands(inj.commands(c))
        p.step(4)
        ts.append(p.t_s)
        pos.append(p.surface_positions_deg())
        eff.append(p.effectiveness("rft"))
        moment.append(p.property("aero/moment/pitch_rft"))
    return np.array(ts), np.array(pos), np.array([eff, moment]).T


CMD = [2.0, 2.0, 5.0, 5.0, 1.0, 1.0, 2.0, 2.0]
RFT = 2


def test_loe_ramp_scales_effectiveness_and_moment() -> None:
    t, _pos, em = _fly([Fault("rft", "loe", onset_s=1.0, magnitude=0.5, ramp_s=1.0)], CMD)
    for tq, expect in ((0.9, 1.0), (1.5, 0.75), (2.0, 0.5), (2.9, 0.5)):
        k = int(np.searchsorted(t, tq))
        assert em[k, 0] == pytest.approx(expect, abs=0.01)
    k0, k1 = int(np.searchsorted(t, 0.9)), int(np.searchsorted(t, 2.9))
    assert em[k1, 1] / em[k0, 1] == pytest.approx(0.5, rel=0.05)


def test_stuck_holds_the_current_position_against_commands() -> None:
    t, pos, _ = _fly([Fault("rft", "stuck", onset_s=1.0)], CMD, cmd_after=[0.0] * 8)
    k = int(np.searchsorted(t, 1.0))
    assert np.all(np.abs(pos[k:, RFT] - pos[k, RFT]) < 1e-9)
    assert pos[-1, 3] == pytest.approx(0.0, abs=0.01)  # the healthy twin follows the command


def test_stuck_at_a_given_position() -> None:
    _t, pos, _ = _fly([Fault("rft", "stuck", onset_s=0.5, magnitude=-7.0)], CMD,
                     cmd_after=[10.0] * 8)
    assert pos[-1, RFT] == pytest.approx(-7.0, abs=1e-3)


def test_floating_trails_to_zero() -> None:
    t, pos, _ = _fly([Fault("rft", "floating", onset_s=1.0)], CMD)
    assert pos[int(np.searchsorted(t, 0.9)), RFT] == pytest.approx(5.0, abs=0.01)
    assert pos[-1, RFT] == pytest.approx(0.0, abs=1e-3)


def test_hardover_runs_to_the_limit() -> None:
    _t, pos, _ = _fly([Fault("rft", "hardover", onset_s=1.0)], CMD)
    assert pos[-1, RFT] == pytest.approx(25.0, abs=1e-6)  # body flap max, command positive


def test_bias_adds_to_the_command_inside_jsbsim_and_clears() -> None:
    t, pos, _ = _fly([Fault("rft", "bias", onset_s=0.5, end_s=2.0, magnitude=3.0)], CMD)
    assert pos[int(np.searchsorted(t, 1.9)), RFT] == pytest.approx(8.0, abs=0.01)
    assert pos[-1, RFT] == pytest.approx(5.0, abs=0.01)


@pytest.mark.parametrize(
    ("fault", "pattern"),
    [
        ({"surface": "rft", "kind": "melt", "onset_s": 1.0}, "fault kind 'melt'"),
        ({"surface": "rft", "kind": "loe", "onset_s": 1.0, "magnitude": 1.5}, r"in \[0, 1\]"),
        ({"surface": "rft", "kind": "loe", "onset_s": 1.0}, r"in \[0, 1\], got None"),
        ({"surface": "rft", "kind": "bias", "onset_s": 1.0}, "bias in degrees"),
        ({"surface": "rft", "kind": "stuck", "onset_s": 2.0, "end_s": 1.0}, "`end_s` must be"),
        ({"surface": "rft", "kind": "stuck", "onset_s": 1.0, "ramp_s": 1.0}, "ramp_s"),
        ({"surface": "rft", "kind": "loe", "onset": 1.0}, "unknown key"),
    ],
)
def test_bad_faults_are_named(tmp_path: Path, fault: dict, pattern: str) -> None:
    lines = ["[[fault]]"] + [f"{k} = {v!r}".replace("'", '"') for k, v in fault.items()]
    p = tmp_path / "s.toml"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=pattern):
        load_scenario(str(p))


def test_unknown_surface_and_scenario() -> None:
    with pytest.raises(InputError, match="unknown surface 'zz'"):
        FaultInjector([Fault("zz", "floating", 1.0)], ("rei", "lei"))
    with pytest.raises(InputError, match="unknown scenario 'nope'; shipped: dispersed-fault,"):
        load_scenario("nope")


def test_shipped_scenarios() -> None:
    assert shipped_scenarios() == ["dispersed-fault", "entry", "paper-fault-ftc",
                                   "paper-fault-normal", "paper-healthy"]
    s, _ = load_scenario("paper-fault-ftc")
    assert s.controller == {"ftc": {"enabled": True}}
    assert s.faults == (Fault("rft", "loe", 10.0, magnitude=0.5),)


def test_a_ramped_loss_whose_onset_falls_between_frames_starts_healthy() -> None:
    """The case that crashed 32 runs of a user's campaign: onset 12 s, a 2 s ramp. The
    plant's clock sums its steps, so the frame nearest 12 s falls a hair before it, where
    the injector already starts the fault; the loss must begin at exactly 1."""
    p = JSBSimPlant(physics_hz=1000.0)
    f = Fault("rei", "loe", onset_s=12.0, magnitude=0.4, ramp_s=2.0)
    inj = FaultInjector([f], p.vehicle.surface_names)
    eff = []
    while p.t_s < 14.5:
        inj.apply(p, p.t_s, p.surface_positions_deg)
        p.set_commands(CMD)
        p.step(4)
        eff.append(p.effectiveness("rei"))
    assert all(0.6 <= e <= 1.0 for e in eff) and eff[-1] == pytest.approx(0.6)
    assert all(b <= a for a, b in itertools.pairwise(eff))
    assert f.effectiveness_at(12.0 - 1e-10) == 1.0 and f.effectiveness_at(13.0) == 0.8
