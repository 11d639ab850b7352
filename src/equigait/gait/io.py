"""Gait files: TOML a person can read and edit.

Layout (angles in degrees, phases as fractions of the cycle)::

    name = "walk_seed"
    period_s = 1.15

    [limb_phases]            # all four hooves, each in [0, 1)
    LF = 0.25
    RF = 0.75
    LH = 0.0
    RH = 0.5

    [curves.fore_elbow]      # one table per channel (anatomy.names.gait_channels())
    offset_deg = 4.2
    terms = [
        { amplitude_deg = 21.0, harmonic = 1.0, phase_rad = 0.3, kind = "sin" },
    ]

A channel the file leaves out holds its standing angle. In a term, `phase_rad` defaults to 0 and
`kind` to "sin"; every other field is required. Floats are written with `repr`, so a save/load
round trip is exact.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import tomli_w

from equigait.anatomy import names
from equigait.errors import InputError
from equigait.gait.model import Curve, Gait, Term

_TOP_KEYS = ("name", "period_s", "limb_phases", "curves")
_CURVE_KEYS = ("offset_deg", "terms")
_TERM_KEYS = ("amplitude_deg", "harmonic", "phase_rad", "kind")


def gait_to_toml(gait: Gait, *, header: str | None = None) -> str:
    """TOML text of `gait`; `header` lines are written first as `# ` comments (provenance)."""
    for channel in gait.curves:
        if channel not in names.gait_channels():
            raise ValueError(f"gait {gait.name!r} has unknown channel {channel!r}")
    top = {
        "name": gait.name,
        "period_s": _finite(float(gait.period_s), "period_s"),
        "limb_phases": {h: _finite(float(gait.limb_phases[h]), f"limb_phases.{h}") for h in names.HOOVES},
    }
    parts = [tomli_w.dumps(top)]
    # channel order of the names contract, so files diff cleanly; terms one inline table per line
    # (tomli_w would switch between inline and [[...]] by line length)
    for ch in names.gait_channels():
        if ch not in gait.curves:
            continue
        curve = gait.curves[ch]
        lines = [f"[curves.{ch}]", f"offset_deg = {_float(curve.offset_deg, f'curves.{ch}.offset_deg')}"]
        if curve.terms:
            lines.append("terms = [")
            for i, t in enumerate(curve.terms):
                w = f"curves.{ch}.terms[{i}]"
                lines.append(
                    f"    {{ amplitude_deg = {_float(t.amplitude_deg, w)}, harmonic = {_float(t.harmonic, w)}, "
                    f'phase_rad = {_float(t.phase_rad, w)}, kind = "{t.kind}" }},'
                )
            lines.append("]")
        else:
            lines.append("terms = []")
        parts.append("\n".join(lines) + "\n")
    text = "\n".join(parts)
    if header:
        text = "".join(f"# {line}".rstrip() + "\n" for line in header.splitlines()) + "\n" + text
    return text


def save_gait(gait: Gait, path: str | Path, *, header: str | None = None) -> None:
    text = gait_to_toml(gait, header=header)
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write gait file: {exc.strerror}", source=str(path)) from exc


def load_gait(path: str | Path) -> Gait:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read gait file: {exc.strerror}", source=str(p)) from exc
    except UnicodeDecodeError as exc:
        raise InputError("gait file is not UTF-8 text", source=str(p)) from exc
    return gait_from_toml(text, str(p))


def gait_from_toml(text: str, source: str) -> Gait:
    """Parse and validate a gait; every problem is an InputError naming `source` and the field."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"invalid TOML: {exc}", source=source) from exc
    _no_unknown(doc, _TOP_KEYS, "", source)

    name = doc.get("name", "gait")
    if not isinstance(name, str):
        raise InputError(f"name: expected a string, got {_show(name)}", source=source)
    period = _number(doc, "period_s", "", source)
    if not period > 0:
        raise InputError(f"period_s: expected a period > 0 s, got {period!r}", source=source)

    phases_tab = _table(doc, "limb_phases", "", source)
    _no_unknown(phases_tab, names.HOOVES, "limb_phases.", source)
    limb_phases: dict[str, float] = {}
    for hoof in names.HOOVES:
        value = _number(phases_tab, hoof, "limb_phases.", source)
        if not 0.0 <= value < 1.0:
            raise InputError(f"limb_phases.{hoof}: expected a phase in [0, 1), got {value!r}", source=source)
        limb_phases[hoof] = value

    curves_tab = _table(doc, "curves", "", source) if "curves" in doc else {}
    _no_unknown(curves_tab, names.gait_channels(), "curves.", source, what="channel")
    curves = {ch: _curve(curves_tab, ch, source) for ch in names.gait_channels() if ch in curves_tab}
    return Gait(period_s=period, curves=curves, limb_phases=limb_phases, name=name)


def _curve(curves_tab: Mapping[str, Any], channel: str, source: str) -> Curve:
    where = f"curves.{channel}."
    tab = _table(curves_tab, channel, "curves.", source)
    _no_unknown(tab, _CURVE_KEYS, where, source)
    offset = _number(tab, "offset_deg", where, source)
    if "terms" not in tab:
        raise InputError(f"{where}terms: missing (an array of terms, may be empty)", source=source)
    raw_terms = tab["terms"]
    if not isinstance(raw_terms, list):
        raise InputError(f"{where}terms: expected an array of tables, got {_show(raw_terms)}", source=source)
    terms = []
    for i, raw in enumerate(raw_terms):
        tw = f"{where}terms[{i}]"
        if not isinstance(raw, dict):
            raise InputError(
                f"{tw}: expected a table {{amplitude_deg, harmonic, ...}}, got {_show(raw)}", source=source
            )
        _no_unknown(raw, _TERM_KEYS, f"{tw}.", source)
        amplitude = _number(raw, "amplitude_deg", f"{tw}.", source)
        harmonic = _number(raw, "harmonic", f"{tw}.", source)
        if not harmonic > 0:
            raise InputError(
                f"{tw}.harmonic: expected a harmonic number > 0, got {harmonic!r}", source=source
            )
        phase = _number(raw, "phase_rad", f"{tw}.", source) if "phase_rad" in raw else 0.0
        kind = raw.get("kind", "sin")
        if kind not in ("sin", "cos"):
            raise InputError(f'{tw}.kind: expected "sin" or "cos", got {_show(kind)}', source=source)
        terms.append(Term(amplitude_deg=amplitude, harmonic=harmonic, phase_rad=phase, kind=kind))
    return Curve(offset_deg=offset, terms=tuple(terms))


def _float(value: float, where: str) -> str:
    # repr is the shortest text that reads back to the same double, and is valid TOML
    return repr(_finite(float(value), where))


def _finite(value: float, where: str) -> float:
    if not math.isfinite(value):
        raise ValueError(f"{where}: cannot write a non-finite value {value!r}")
    return value


def _table(doc: Mapping[str, Any], key: str, where: str, source: str) -> Mapping[str, Any]:
    if key not in doc:
        raise InputError(f"{where}{key}: missing table", source=source)
    value = doc[key]
    if not isinstance(value, dict):
        raise InputError(f"{where}{key}: expected a table, got {_show(value)}", source=source)
    return value


def _number(doc: Mapping[str, Any], key: str, where: str, source: str) -> float:
    if key not in doc:
        raise InputError(f"{where}{key}: missing (expected a number)", source=source)
    value = doc[key]
    # bool is an int subclass; `true` is never a sensible angle
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where}{key}: expected a number, got {_show(value)}", source=source)
    out = float(value)
    if not math.isfinite(out):
        raise InputError(f"{where}{key}: expected a finite number, got {out!r}", source=source)
    return out


def _no_unknown(
    doc: Mapping[str, Any], allowed: tuple[str, ...], where: str, source: str, *, what: str = "key"
) -> None:
    for key in doc:
        if key not in allowed:
            raise InputError(
                f"{where}{key}: unknown {what} (expected one of {', '.join(allowed)})", source=source
            )


def _show(value: object) -> str:
    text = repr(value)
    return f"{type(value).__name__} {text[:40] + '...' if len(text) > 40 else text}"
