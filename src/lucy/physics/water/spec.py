"""``[wavemaker]`` and ``[damping]`` (DualSPHysics' ``<wavepaddles>`` and ``<damping>`` names):
parsed and checked here (InputError, exit 2, one line naming the file, key and value) into the
frozen specs that ``lucy.physics.water.wavemaker`` moves the paddle and damps the fluid by."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from lucy.errors import InputError
from lucy.physics.water.wavemaker import PADDLE_TYPES, wavenumber


@dataclass(frozen=True)
class WavemakerConfig:
    """``[wavemaker]`` (DualSPHysics' ``<wavepaddles>`` names): ``type`` piston | flap,
    ``waveorder`` 1 | 2 (Madsen's term: piston only), still-water ``depth``, ``waveheight``,
    ``waveperiod``, ``ramp`` (periods), ``phase`` (rad), ``xpos`` (the flap's hinge x; the
    paddle's face at rest), ``bottom`` (the hinge's height, the tank's floor), ``motion`` (the
    name that marks the paddle's wall boxes)."""

    enabled: bool = False
    type: str = "piston"
    waveorder: int = 1
    depth: float = 0.0
    waveheight: float = 0.0
    waveperiod: float = 0.0
    ramp: float = 2.0
    phase: float = 0.0
    xpos: float = 0.0
    bottom: float = 0.0
    motion: str = "paddle"


@dataclass(frozen=True)
class DampingConfig:
    """``[damping]`` (DualSPHysics' ``<damping>``): the fluid's velocity reduced along x
    from ``limitmin`` to ``limitmax`` (quadratic ramp) and beyond, at most by ``redumax``."""

    enabled: bool = False
    limitmin: float = 0.0
    limitmax: float = 0.0
    redumax: float = 10.0


def _number(raw, key, section, source, cond, desc, default, kind=float):
    v = raw.get(key, default)
    ok = isinstance(v, int | float) and not isinstance(v, bool)
    if kind is int:
        ok = isinstance(v, int) and not isinstance(v, bool)
    if not ok or not math.isfinite(v) or not cond(v):
        raise InputError(desc, file=source, key=f"[{section}] {key}", value=v)
    return kind(v)


def _unknown(raw: dict, cls: type, section: str, source: str) -> None:
    known = sorted(cls.__dataclass_fields__)
    for key in raw:
        if key not in known:
            raise InputError(f"unknown key (known: {', '.join(known)})", file=source,
                             key=f"[{section}] {key}", value=raw[key])  # fmt: skip


def _table(raw: Any, cls: type, section: str, source: str) -> bool:
    # whether the section is given (a table of known keys: InputError otherwise)
    if not raw:
        return False
    if not isinstance(raw, dict):
        raise InputError("must be a table", file=source, key=f"[{section}]", value=raw)
    _unknown(raw, cls, section, source)
    return True


def _flag(raw: dict, section: str, source: str) -> bool:
    v = raw.get("enabled", True)  # (a section that is given is on unless enabled = false)
    if not isinstance(v, bool):
        raise InputError("must be true or false", file=source, key=f"[{section}] enabled", value=v)
    return v


def parse_wavemaker(raw: Any, source: str) -> WavemakerConfig:
    """``[wavemaker]`` -> :class:`WavemakerConfig`, checked (InputError, exit 2)."""
    sec = "wavemaker"
    if not _table(raw, WavemakerConfig, sec, source):
        return WavemakerConfig()
    kind = raw.get("type", "piston")
    if kind not in PADDLE_TYPES:
        raise InputError(f"must be one of {', '.join(PADDLE_TYPES)}", file=source,
                         key="[wavemaker] type", value=kind)  # fmt: skip
    order = _number(raw, "waveorder", sec, source, lambda v: v in (1, 2), "must be 1 or 2", 1, int)
    if order == 2 and kind != "piston":
        raise InputError("waveorder 2 (Madsen 1971) is the piston's only", file=source,
                         key="[wavemaker] waveorder", value=order)  # fmt: skip
    pos = lambda v: v > 0.0  # noqa: E731
    depth = _number(raw, "depth", sec, source, pos, "must be > 0 (the still-water depth)", 0.0)
    height = _number(raw, "waveheight", sec, source, pos, "must be > 0", 0.0)
    period = _number(raw, "waveperiod", sec, source, pos, "must be > 0", 0.0)
    ramp = _number(raw, "ramp", sec, source, lambda v: v >= 0.0, "must be >= 0 (periods)", 2.0)
    phase = _number(raw, "phase", sec, source, lambda v: True, "must be a number", 0.0)
    xpos = _number(raw, "xpos", sec, source, lambda v: True, "must be a number", 0.0)
    bottom = _number(raw, "bottom", sec, source, lambda v: True, "must be a number", 0.0)
    motion = raw.get("motion", "paddle")
    if not isinstance(motion, str) or not motion:
        raise InputError("must be a name", file=source, key="[wavemaker] motion", value=motion)
    k = wavenumber(period, depth)
    # (the Miche limit of a breaking wave, H/L = 0.142 tanh kh)
    hmax = 0.142 * math.tanh(k * depth) * 2.0 * math.pi / k
    if height >= hmax:
        raise InputError(f"breaks: above the Miche limit {hmax:.4g} m of this period and depth",
                         file=source, key="[wavemaker] waveheight", value=height)  # fmt: skip
    return WavemakerConfig(enabled=_flag(raw, sec, source), type=kind, waveorder=order,
                           depth=depth, waveheight=height, waveperiod=period, ramp=ramp,
                           phase=phase, xpos=xpos, bottom=bottom, motion=motion)  # fmt: skip


def parse_damping(raw: Any, source: str) -> DampingConfig:
    """``[damping]`` -> :class:`DampingConfig`, checked (limitmax > limitmin, redumax > 0)."""
    sec = "damping"
    if not _table(raw, DampingConfig, sec, source):
        return DampingConfig()
    lo = _number(raw, "limitmin", sec, source, lambda v: True, "must be a number (x)", None)
    hi = _number(raw, "limitmax", sec, source, lambda v: v > lo, "must be a number > limitmin",
                 None)  # fmt: skip
    red = _number(raw, "redumax", sec, source, lambda v: v > 0.0, "must be > 0", 10.0)
    return DampingConfig(enabled=_flag(raw, sec, source), limitmin=lo, limitmax=hi, redumax=red)
