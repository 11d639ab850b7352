"""Phenotypes: the readable text GE produces, and the small safe parser that turns it into simulator
parameters (never Python eval).

A phenotype is a list of statements separated by `;`:

    k_fore_elbow = 1234.5; b_fore_elbow = 61.7;
    period = 1.1;
    fore_elbow = 2.5 + 22.1*sin(1*w*t + 0.52) + 3.0*sin(2*w*t - 1.1) - 1.2*cos(3*w*t);

`w*t` is 2*pi*t/T: every term is a harmonic of the gait cycle. A term with a phase is a (scaled)
seed term; a term without one is an added sine or cosine. Angles are degrees relative to standing.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from equigait.anatomy import names
from equigait.errors import InputError
from equigait.gait import Curve, Gait, Term
from equigait.optimise.space import EXTRA_HARMONICS, GaitSpace, SDSpace, positive_amplitude

_NAME = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(.*?)\s*$", re.S)
_TOKEN = re.compile(
    r"\s*(?:(\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)|([A-Za-z_]\w*)|([-+*()]))"
)
_NUMBER = re.compile(r"^[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?$")


@dataclass(frozen=True)
class ParsedTerm:
    amplitude_deg: float  # signed: a subtracted term is negative
    harmonic: float
    kind: str
    phase_rad: float | None  # None for an added term (written without a phase)


@dataclass(frozen=True)
class ParsedCurve:
    offset_deg: float
    terms: tuple[ParsedTerm, ...]

    def to_curve(self) -> Curve:
        return Curve(
            offset_deg=self.offset_deg,
            terms=tuple(Term(t.amplitude_deg, t.harmonic, t.phase_rad or 0.0, t.kind) for t in self.terms),
        )


@dataclass(frozen=True)
class Phenotype:
    period_s: float | None = None
    curves: Mapping[str, ParsedCurve] = field(default_factory=dict)
    k: Mapping[str, float] = field(default_factory=dict)
    b: Mapping[str, float] = field(default_factory=dict)

    def has_gait(self) -> bool:
        return self.period_s is not None or bool(self.curves)

    def has_sd(self) -> bool:
        return bool(self.k) or bool(self.b)


class _Tokens:
    def __init__(self, text: str, where: str) -> None:
        self.where = where
        self.items: list[tuple[str, str, int]] = []
        pos = 0
        while pos < len(text):
            if text[pos:].strip() == "":
                break
            m = _TOKEN.match(text, pos)
            if not m:
                raise InputError(f"{where}: unexpected {text[pos:].strip()[:12]!r} at column {pos + 1}")
            kind = "num" if m.group(1) else "word" if m.group(2) else "op"
            self.items.append((kind, m.group(m.lastindex or 0), m.start(m.lastindex or 0) + 1))
            pos = m.end()
        self.i = 0

    def peek(self) -> tuple[str, str, int] | None:
        return self.items[self.i] if self.i < len(self.items) else None

    def take(self, kind: str, value: str | None = None) -> str:
        tok = self.peek()
        want = value if value is not None else kind
        if tok is None:
            raise InputError(f"{self.where}: expected {want!r} but the expression ended")
        if tok[0] != kind or (value is not None and tok[1] != value):
            raise InputError(f"{self.where}: expected {want!r} at column {tok[2]}, found {tok[1]!r}")
        self.i += 1
        return tok[1]

    def sign(self) -> float | None:
        tok = self.peek()
        if tok is not None and tok[0] == "op" and tok[1] in "+-":
            self.i += 1
            return -1.0 if tok[1] == "-" else 1.0
        return None


def _parse_curve(text: str, where: str) -> ParsedCurve:
    toks = _Tokens(text, where)
    lead = toks.sign() or 1.0
    offset = lead * float(toks.take("num"))
    terms = []
    while toks.peek() is not None:
        s = toks.sign()
        if s is None:
            tok = toks.peek()
            assert tok is not None
            raise InputError(
                f"{where}: expected '+' or '-' before a term at column {tok[2]}, found {tok[1]!r}"
            )
        amp = s * float(toks.take("num"))
        toks.take("op", "*")
        fn = toks.take("word")
        if fn not in ("sin", "cos"):
            raise InputError(f"{where}: expected 'sin' or 'cos', found {fn!r}")
        toks.take("op", "(")
        harmonic = float(toks.take("num"))
        toks.take("op", "*")
        toks.take("word", "w")
        toks.take("op", "*")
        toks.take("word", "t")
        phase: float | None = None
        ps = toks.sign()
        if ps is not None:
            phase = ps * float(toks.take("num"))
        toks.take("op", ")")
        terms.append(ParsedTerm(amp, harmonic, fn, phase))
    return ParsedCurve(offset, tuple(terms))


def parse_phenotype(text: str, *, source: str = "phenotype") -> Phenotype:
    """Parse phenotype text. Syntax errors name the statement and column."""
    channels = set(names.gait_channels())
    period: float | None = None
    curves: dict[str, ParsedCurve] = {}
    k: dict[str, float] = {}
    b: dict[str, float] = {}
    for n, stmt in enumerate(s for s in text.split(";") if s.strip()):
        m = _NAME.match(stmt)
        where = f"{source}: statement {n + 1} ({stmt.strip()[:40]!r})"
        if not m:
            raise InputError(f"{where}: expected 'name = value'")
        name, rhs = m.group(1), m.group(2)
        if name == "period" or name.startswith(("k_", "b_")):
            if not _NUMBER.match(rhs):
                raise InputError(f"{where}: expected a number after '{name} =', found {rhs[:20]!r}")
            value = float(rhs)
            if name == "period":
                dup = period is not None
                period = value
            else:
                ch = name[2:]
                if ch not in channels:
                    raise InputError(
                        f"{where}: {name!r} names no gait channel; expected one of {sorted(channels)}"
                    )
                table = k if name[0] == "k" else b
                dup = ch in table
                table[ch] = value
        elif name in channels:
            dup = name in curves
            curves[name] = _parse_curve(rhs, where)
        else:
            raise InputError(
                f"{where}: unknown name {name!r}; expected period, a gait channel, k_<channel> or b_<channel>"
            )
        if dup:
            raise InputError(f"{where}: {name!r} is given twice")
    return Phenotype(period, curves, k, b)


def _out_of_bounds(where: str, what: str, value: float, lo: float, hi: float) -> InputError:
    return InputError(f"{where}: {what} = {value:g} is outside the grammar's bounds [{lo:g}, {hi:g}]")


def check_gait(ph: Phenotype, space: GaitSpace, *, source: str = "phenotype", partial: bool = False) -> None:
    """Reject a gait phenotype that the gait grammar of `space` could not have produced.
    `partial`: check only the statements present (a hand-written change to a known gait)."""
    if ph.period_s is None and not partial:
        raise InputError(f"{source}: missing 'period = ...'")
    if ph.period_s is not None and not space.period.contains(ph.period_s):
        raise _out_of_bounds(source, "period", ph.period_s, space.period.lo, space.period.hi)
    for cs in space.channels:
        where = f"{source}: {cs.channel}"
        curve = ph.curves.get(cs.channel)
        if curve is None:
            if partial:
                continue
            raise InputError(f"{source}: missing the curve of channel {cs.channel!r}")
        if not cs.offset.contains(curve.offset_deg):
            raise _out_of_bounds(where, "offset", curve.offset_deg, cs.offset.lo, cs.offset.hi)
        n_seed = len(cs.seed_terms)
        seeded = curve.terms[:n_seed]
        if len(seeded) < n_seed or any(t.phase_rad is None for t in seeded):
            raise InputError(f"{where}: expected its {n_seed} seed terms (with phases) first")
        for i, (t, ts) in enumerate(zip(seeded, cs.seed_terms, strict=True)):
            label = f"seed term {i + 1}"
            if t.kind != ts.kind or t.harmonic != ts.harmonic:
                raise InputError(f"{where}: {label} must be {ts.kind}({ts.harmonic:g}*w*t + phase)")
            if not ts.amplitude.contains(t.amplitude_deg):
                raise _out_of_bounds(
                    where, f"{label} amplitude", t.amplitude_deg, ts.amplitude.lo, ts.amplitude.hi
                )
            assert t.phase_rad is not None
            if not ts.phase.contains(t.phase_rad):
                raise _out_of_bounds(where, f"{label} phase", t.phase_rad, ts.phase.lo, ts.phase.hi)
        for i, t in enumerate(curve.terms[n_seed:]):
            label = f"added term {i + 1}"
            if t.phase_rad is not None:
                raise InputError(f"{where}: {label} has a phase; only seed terms have phases")
            if t.harmonic not in EXTRA_HARMONICS:
                raise InputError(f"{where}: {label} harmonic {t.harmonic:g} is not one of 1-8")
            amp = abs(t.amplitude_deg)
            if not cs.extra_amplitude.contains(amp):
                raise _out_of_bounds(
                    where, f"{label} amplitude", amp, cs.extra_amplitude.lo, cs.extra_amplitude.hi
                )
    extra = set(ph.curves) - {c.channel for c in space.channels}
    if extra:
        raise InputError(f"{source}: curves for channels outside the search space: {sorted(extra)}")


def check_sd(ph: Phenotype, space: SDSpace, *, source: str = "phenotype", partial: bool = False) -> None:
    """Reject s-d constants the s-d grammar of `space` could not have produced.
    `partial`: check only the constants present."""
    for i, ch in enumerate(space.channels):
        for label, table, grid in (("k", ph.k, space.k[i]), ("b", ph.b, space.b[i])):
            if ch not in table:
                if partial:
                    continue
                raise InputError(f"{source}: missing '{label}_{ch} = ...'")
            if not grid.contains(table[ch]):
                raise _out_of_bounds(source, f"{label}_{ch}", table[ch], grid.lo, grid.hi)


def gait_of(ph: Phenotype, *, limb_phases: Mapping[str, float], fallback: Gait | None = None) -> Gait:
    """The Gait a phenotype describes; channels it leaves out come from `fallback`."""
    curves = dict(fallback.curves) if fallback is not None else {}
    curves.update({ch: c.to_curve() for ch, c in ph.curves.items()})
    period = ph.period_s if ph.period_s is not None else (fallback.period_s if fallback else None)
    if period is None:
        raise InputError("phenotype: no period and no fallback gait")
    return Gait(period_s=period, curves=curves, limb_phases=dict(limb_phases), name="phenotype")


def sd_of(ph: Phenotype, channels: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Per-channel k and b arrays in `channels` order; InputError naming a channel it lacks
    (a hand-edited grammar or phenotype may leave one out)."""
    for table, name in ((ph.k, "k"), (ph.b, "b")):
        missing = [c for c in channels if c not in table]
        if missing:
            raise InputError(
                f"phenotype has no {name} value for channel(s) {', '.join(missing)}; "
                f"expected {name}.<channel> for each of {', '.join(channels)}"
            )
    return (
        np.array([ph.k[c] for c in channels], dtype=np.float64),
        np.array([ph.b[c] for c in channels], dtype=np.float64),
    )


def format_value(v: float) -> str:
    """Six significant digits: enough to keep 50 grid values distinct, short enough to read."""
    s = f"{v:.6g}"
    return "0" if s == "-0" else s


def format_curve(channel: str, curve: Curve, *, n_seed: int) -> str:
    parts = [f"{channel} = {format_value(curve.offset_deg)}"]
    for i, t in enumerate(curve.terms):
        amp, phase = t.amplitude_deg, t.phase_rad
        if i < n_seed:  # seed terms are added: a negative amplitude becomes a phase shift of pi
            amp, phase = positive_amplitude(amp, phase)
        sign = "-" if amp < 0 else "+"
        arg = f"{format_value(t.harmonic)}*w*t"
        if i < n_seed:
            ps = "-" if phase < 0 else "+"
            arg += f" {ps} {format_value(abs(phase))}"
        parts.append(f"{sign} {format_value(abs(amp))}*{t.kind}({arg})")
    return " ".join(parts) + ";"


def format_gait(gait: Gait, space: GaitSpace) -> str:
    lines = [f"period = {format_value(gait.period_s)};"]
    for cs in space.channels:
        lines.append(format_curve(cs.channel, gait.curve(cs.channel), n_seed=len(cs.seed_terms)))
    return "\n".join(lines)


def format_sd(k: np.ndarray, b: np.ndarray, channels: tuple[str, ...]) -> str:
    return "\n".join(
        f"k_{c} = {format_value(float(kv))}; b_{c} = {format_value(float(bv))};"
        for c, kv, bv in zip(channels, k, b, strict=True)
    )
