"""The parameter protocol: the controller's gains and FDO settings as MAVLink parameters.

PARAM_REQUEST_LIST / PARAM_REQUEST_READ / PARAM_SET -> PARAM_VALUE (REAL32). Each
parameter is a key of the configuration (``configs/default.toml``); a set goes through the
configuration's range checks, and an out-of-range or non-finite value is refused with a
STATUSTEXT giving the reason and the current value echoed.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from x33ftc_ctrl.data.config import Config, ConfigError
from x33ftc_ctrl.process.gcs.outbox import Outbox, msg_name


@dataclass(frozen=True)
class ParamSpec:
    name: str
    """MAVLink param_id (<= 16 characters)."""
    section: str
    key: str
    index: int | None = None
    """Element of a 3-vector setting."""
    boolean: bool = False
    choices: tuple[str, ...] = ()
    """A setting with named values: the parameter is the index of the value."""
    doc: str = ""


PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec("DSC_K1", "controller", "k1", doc="first surface gain [1/s]"),
    ParamSpec("DSC_K2", "controller", "k2", doc="second surface gain [ft*lbf s/rad]"),
    ParamSpec("DSC_EPS2", "controller", "eps2", doc="filter time constant of Eq. 17 [s]"),
    ParamSpec("DSC_C1", "controller", "c1", doc="adaptation gain of Eq. 21"),
    ParamSpec("DSC_RHO1", "controller", "rho1", doc="boundary layer of Eq. 33 [rad/s]"),
    ParamSpec("DSC_ETA_BAR_P", "controller", "eta_bar", 0, doc="uncertainty bound, roll [ft*lbf]"),
    ParamSpec("DSC_ETA_BAR_Q", "controller", "eta_bar", 1, doc="uncertainty bound, pitch"),
    ParamSpec("DSC_ETA_BAR_R", "controller", "eta_bar", 2, doc="uncertainty bound, yaw"),
    ParamSpec("FDO_LAMBDA_P", "fdo", "lambda_obs", 0, doc="observer pole, roll [1/s]"),
    ParamSpec("FDO_LAMBDA_Q", "fdo", "lambda_obs", 1, doc="observer pole, pitch [1/s]"),
    ParamSpec("FDO_LAMBDA_R", "fdo", "lambda_obs", 2, doc="observer pole, yaw [1/s]"),
    ParamSpec("FDO_ARM_TIME", "fdo", "arm_time_s", doc="T0 of Eq. 8 [s]"),
    ParamSpec("FTC_ENABLE", "ftc", "enabled", boolean=True, doc="engage delta_C at Td (0/1)"),
    ParamSpec("FTC_LAMBDA", "ftc", "lambda_ftc", doc="lambda of Eq. 34"),
    ParamSpec("FTC_RHO2", "controller", "rho2", doc="boundary layer of Eq. 34 [rad/s]"),
    ParamSpec("FTC_LOE_BOUND", "ftc", "loe_bound", doc="design bound on the LOE fraction"),
    ParamSpec("ALLOC_WLS", "controller", "allocation", choices=("pseudo-inverse", "wls"),
              doc="allocation: 0 pseudo-inverse clipped, 1 weighted least squares"),
    ParamSpec("ALLOC_WLS_GAMMA", "controller", "wls_gamma",
              doc="WLS weight of the deflection term"),
    ParamSpec("ALLOC_RECONF", "controller", "reconfigure", boolean=True,
              doc="reconfigure after isolation: hold the surface, reallocate (0/1; needs"
                  " ALLOC_WLS = 1)"),
    ParamSpec("FDI_MEMORY", "fdi", "memory_s", doc="forgetting of the isolation fits [s]"),
    ParamSpec("FDI_FIT_MIN", "fdi", "fit_min", doc="residual share the best fit must explain"),
    ParamSpec("FDI_AMBIGUITY", "fdi", "ambiguity", doc="fit-error factor of the candidates"),
    ParamSpec("FDI_COLLINEAR", "fdi", "collinear", doc="|cos| of columns not told apart"),
    ParamSpec("FDI_APART", "fdi", "apart", doc="|command correlation| below which like"
              " columns are told apart"),
    ParamSpec("FDI_PROBE_DEG", "fdi", "probe_deg", doc="reconfiguration probe amplitude [deg]"),
    ParamSpec("REF_BANK_DEG", "reference", "bank_deg", doc="commanded bank [deg]"),
    ParamSpec("REF_AOA_DEG", "reference", "aoa_deg", doc="commanded angle of attack [deg]"),
    ParamSpec("REF_BETA_DEG", "reference", "beta_deg", doc="commanded sideslip [deg]"),
)
PARAM_INDEX = {p.name: i for i, p in enumerate(PARAMS)}


def param_get(cfg: Config, p: ParamSpec) -> float:
    v = getattr(getattr(cfg, p.section), p.key)
    if p.choices:
        return float(p.choices.index(v))
    if p.index is not None:
        v = v[p.index]
    return float(v)


def param_set(cfg: Config, p: ParamSpec, value: float) -> Config:
    """``cfg`` with the parameter set; :class:`ConfigError` naming the parameter when the
    value is out of range or not finite. A value equal to the current one in float32 keeps
    the current double (a ground station echoes what it was sent)."""
    if not math.isfinite(value):
        raise ConfigError(f"{p.name}: value must be finite, got {value!r}")
    current = param_get(cfg, p)
    if _f32(current) == _f32(value):
        return cfg
    new: Any
    if p.choices:
        if not (value == int(value) and 0 <= value < len(p.choices)):
            allowed = ", ".join(f"{i} {c}" for i, c in enumerate(p.choices))
            raise ConfigError(f"{p.name}: must be one of {allowed}; got {value!r}")
        new = p.choices[int(value)]
    elif p.boolean:
        if value not in (0.0, 1.0):
            raise ConfigError(f"{p.name}: must be 0 or 1, got {value!r}")
        new = bool(value)
    elif p.index is not None:
        vec = list(getattr(getattr(cfg, p.section), p.key))
        vec[p.index] = value
        new = vec
    else:
        new = value
    try:
        return cfg.with_overrides(**{p.section: {p.key: new}})
    except ConfigError as exc:
        raise ConfigError(f"{p.name}: {exc}") from None


def _f32(x: float) -> float:
    return float(struct.unpack("<f", struct.pack("<f", x))[0])


class ParamProtocol:
    """Answers the parameter messages. ``config`` gives the configuration in force;
    ``on_param`` applies a validated one; refusals count in ``counters['rx_value']``."""

    def __init__(self, out: Outbox, config: Callable[[], Config],
                 on_param: Callable[[Config], None], counters: dict[str, int]) -> None:
        self.out, self.config, self.on_param, self.counters = out, config, on_param, counters

    def handle(self, msg: Any, src: tuple[str, int]) -> None:
        t = msg.get_type()
        if t == "PARAM_REQUEST_LIST":
            cfg = self.config()
            for i in range(len(PARAMS)):
                self._value(cfg, i)
                if self.out.pending() >= 8:
                    self.out.flush(src)
        elif t == "PARAM_REQUEST_READ":
            idx = msg.param_index
            if idx < 0:
                idx = PARAM_INDEX.get(msg_name(msg.param_id), -1)
            if 0 <= idx < len(PARAMS):
                self._value(self.config(), idx)
            else:
                self.counters["rx_value"] += 1
        elif t == "PARAM_SET":
            self._set(msg)

    def _value(self, cfg: Config, i: int) -> None:
        p = PARAMS[i]
        self.out.queue(mavlink.MAVLink_param_value_message(
            p.name.encode(), param_get(cfg, p), mavlink.MAV_PARAM_TYPE_REAL32, len(PARAMS), i))

    def _set(self, msg: Any) -> None:
        name = msg_name(msg.param_id)
        i = PARAM_INDEX.get(name)
        if i is None:
            self.counters["rx_value"] += 1
            self.out.statustext(mavlink.MAV_SEVERITY_WARNING, f"PARAM_SET: unknown {name}")
            return
        cfg = self.config()
        try:
            new = param_set(cfg, PARAMS[i], float(msg.param_value))
            if new is not cfg:
                self.on_param(new)
                cfg = new
        except ConfigError as exc:
            self.counters["rx_value"] += 1
            reason = str(exc).split("` ", 1)[-1].split(", got")[0]
            self.out.statustext(mavlink.MAV_SEVERITY_WARNING,
                                f"{name}={float(msg.param_value):g} refused: {reason}")
        self._value(cfg, i)
