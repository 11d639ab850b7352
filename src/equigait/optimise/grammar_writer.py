"""The GrammarWriter (paper Fig. 2): BNF grammars for the s-d, gait and combined searches.

The grammars are written into the run directory for the user to read and edit. Every value a
phenotype can hold is spelled out as a quoted alternative, ten to a line, so the grammar shows the
exact grid; the phenotypes they derive parse with `equigait.optimise.phenotype`.
"""

from __future__ import annotations

from collections.abc import Iterable

from equigait.optimise.phenotype import format_value
from equigait.optimise.space import EXTRA_HARMONICS, GaitSpace, Grid, SDSpace

_PER_LINE = 10


def _q(text: str) -> str:
    return '"' + text + '"'


def _rule(nt: str, alternatives: Iterable[str]) -> str:
    alts = list(alternatives)
    head = f"<{nt}> ::= "
    lines = []
    for i in range(0, len(alts), _PER_LINE):
        chunk = " | ".join(alts[i : i + _PER_LINE])
        lines.append((head if i == 0 else " " * (len(head) - 2) + "| ") + chunk)
    return "\n".join(lines)


def _grid_rule(nt: str, grid: Grid, *, signed_phase: bool = False) -> str:
    if signed_phase:
        alts = [_q((" - " if v < 0 else " + ") + format_value(abs(v))) for v in grid.values()]
    else:
        alts = [_q(format_value(v)) for v in grid.values()]
    return _rule(nt, alts)


def _sd_rules(space: SDSpace) -> list[str]:
    rules = [_rule("sd", [" ".join(f"<sd_{c}>" for c in space.channels)])]
    for i, c in enumerate(space.channels):
        rules.append(_rule(f"sd_{c}", [f'"k_{c} = " <k_{c}> "; b_{c} = " <b_{c}> "; "']))
        rules.append(_grid_rule(f"k_{c}", space.k[i]))
        rules.append(_grid_rule(f"b_{c}", space.b[i]))
    return rules


def _gait_rules(space: GaitSpace) -> list[str]:
    rules = [
        _rule("gait", ["<period> " + " ".join(f"<ch_{c.channel}>" for c in space.channels)]),
        _rule("period", ['"period = " <period_v> "; "']),
        _grid_rule("period_v", space.period),
    ]
    for cs in space.channels:
        c = cs.channel
        seeds = " ".join(f"<seed_{c}_{i + 1}>" for i in range(len(cs.seed_terms)))
        rules.append(_rule(f"ch_{c}", [f'"{c} = " <off_{c}> {seeds} <extras_{c}>'.replace("  ", " ")]))
        rules.append(_grid_rule(f"off_{c}", cs.offset))
        for i, ts in enumerate(cs.seed_terms):
            n = f"{c}_{i + 1}"
            rules.append(
                _rule(
                    f"seed_{n}",
                    [f'" + " <amp_{n}> "*{ts.kind}({format_value(ts.harmonic)}*w*t" <ph_{n}> ")"'],
                )
            )
            rules.append(_grid_rule(f"amp_{n}", ts.amplitude))
            rules.append(_grid_rule(f"ph_{n}", ts.phase, signed_phase=True))
        # Added terms: a list that ends the statement; each choice point is one codon.
        rules.append(_rule(f"extras_{c}", ['"; "', f"<extra_{c}> <extras_{c}>"]))
        rules.append(_rule(f"extra_{c}", [f'<sign> <eamp_{c}> "*" <fn> "(" <harm> "*w*t)"']))
        rules.append(_grid_rule(f"eamp_{c}", cs.extra_amplitude))
    rules += [
        _rule("sign", ['" + "', '" - "']),
        _rule("fn", ['"sin"', '"cos"']),
        _rule("harm", [_q(str(h)) for h in EXTRA_HARMONICS]),
    ]
    return rules


def sd_genome(space: SDSpace, k: Iterable[float], b: Iterable[float]) -> list[int]:
    """The GEVA genome of the s-d grammar that chooses the grid values nearest k and b (per channel)."""
    out: list[int] = []
    for kg, bg, kv, bv in zip(space.k, space.b, k, b, strict=True):
        out += [kg.nearest(kv), bg.nearest(bv)]
    return out


def gait_centre_genome(space: GaitSpace) -> list[int]:
    """The GEVA genome of the gait grammar whose phenotype is the space's seed gait: each codon is
    the index of a choice, in leftmost derivation order (only rules with several choices read one)."""

    def mid(g: Grid) -> int:
        return g.nearest((g.lo + g.hi) / 2)

    out = [mid(space.period)]
    for cs in space.channels:
        out.append(mid(cs.offset))
        for ts in cs.seed_terms:
            out += [mid(ts.amplitude), mid(ts.phase)]
        out.append(0)  # <extras_c>: choice 0 ends the statement with no added term
    return out


def _header(title: str, lines: Iterable[str]) -> str:
    return "\n".join([f"# {title}", *(f"# {line}" for line in lines), ""])


def sd_grammar(space: SDSpace) -> str:
    head = _header(
        "equigait s-d grammar: per gait channel, k (N m/rad) and b (N m s/rad)",
        ["50 even increments (51 values) over 0.5-1.25x the swept values (paper Section 5.2)."],
    )
    return head + "\n".join(_sd_rules(space)) + "\n"


def gait_grammar(space: GaitSpace) -> str:
    head = _header(
        "equigait gait grammar: seed terms within +-25 %, plus added sines and cosines",
        [
            "Angles in degrees relative to standing; w*t = 2*pi*t/period (harmonics keep the cycle periodic).",
            "Seed amplitudes +-25 %, seed phases +-0.25*pi rad, period +-25 % (the seed's frequency).",
        ],
    )
    return head + "\n".join(_gait_rules(space)) + "\n"


def combined_grammar(sd: SDSpace, gait: GaitSpace) -> str:
    head = _header(
        "equigait combined grammar (parallel approach): s-d constants and gait in one phenotype",
        ["Same value ranges as the s-d and gait grammars."],
    )
    rules = [_rule("phenotype", ["<sd> <gait>"]), *_sd_rules(sd), *_gait_rules(gait)]
    return head + "\n".join(rules) + "\n"
