"""Genotype -> phenotype mapping, GEVA semantics by default.

GEVA (`geva.Mapper.DerivationTree.growNode`), mode ``"geva"``:

* leftmost, depth-first expansion from the start rule;
* a codon is read only when the rule has more than one production; choice = codon % n;
* before every non-terminal expansion (unit rules included) the end of the genome is checked:
  at the end, reading restarts at codon 0 and one wrap is counted; more than `max_wraps` wraps
  makes the individual invalid (so max_wraps=3 lets the genome be read 4 times);
* `used_codons` counts every read, re-reads after a wrap included;
* `depth` is the derivation tree's depth with the root at level 0 (terminals included), GEVA's
  `NimbleTree` depth.

Mode ``"eager"`` reads a codon at every non-terminal, single-production rules included, like
PonyGE2's tree mapper (`map_tree_from_genome`); wrapping and limits are the same as above (not
PonyGE2's linear mapper, which allows one read too many).

Phenotype: terminals concatenated with nothing added between them (GEVA's `getStringNoSpace`);
spaces inside quoted literals are kept. An invalid mapping has phenotype "".

Two implementations with the same results: `map_genome` / `map_genomes` run on productions
flattened through single-production rules (`equigait.ge.flatten`: whole runs of numeric-range
reads per step, wrap checks skipped where none can fire); `map_genome_reference` expands one
rule per step and is the readable specification (tests compare the two). For an invalid
mapping `depth` is how deep the tree had got when mapping stopped.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from equigait.ge.compiled import LEAF, TERMINAL, compiled_of
from equigait.ge.flatten import FlatPlans
from equigait.ge.grammar import Grammar

Consumption = Literal["geva", "eager"]


@dataclass(frozen=True)
class MapResult:
    valid: bool
    phenotype: str
    used_codons: int
    wraps: int
    depth: int


def _check(max_wraps: int, consumption: str) -> int:
    if consumption not in ("geva", "eager"):
        raise ValueError(f"consumption must be 'geva' or 'eager', not {consumption!r}")
    if max_wraps < 0:
        raise ValueError("max_wraps must be >= 0")
    return 0 if consumption == "eager" else 1


def _codons(genome: Sequence[int] | np.ndarray) -> list[int]:
    return genome.tolist() if isinstance(genome, np.ndarray) else [int(c) for c in genome]


def map_genome(
    grammar: Grammar,
    genome: Sequence[int] | np.ndarray,
    *,
    max_wraps: int = 3,
    consumption: Consumption = "geva",
) -> MapResult:
    """Map one genome (any sequence of non-negative ints)."""
    min_choices = _check(max_wraps, consumption)
    return _map_one(grammar, compiled_of(grammar).fast[min_choices], genome, max_wraps)


def map_genomes(
    grammar: Grammar,
    genomes: Iterable[Sequence[int] | np.ndarray],
    *,
    max_wraps: int = 3,
    consumption: Consumption = "geva",
) -> list[MapResult]:
    """Map many genomes with the same settings (same results as `map_genome` on each)."""
    plans = compiled_of(grammar).fast[_check(max_wraps, consumption)]
    return [_map_one(grammar, plans, g, max_wraps) for g in genomes]


def _map_one(
    grammar: Grammar, plans: FlatPlans, genome: Sequence[int] | np.ndarray, max_wraps: int
) -> MapResult:
    if isinstance(genome, np.ndarray):
        codons: list[int] | tuple[int, ...] = genome.tolist()
    elif isinstance(genome, list | tuple):
        # Used as they are: int(c) per codon would cost more than the mapping. A codon that is
        # not an int makes the mapper raise TypeError (a float or str % k cannot index a
        # table); the genome is then converted with int() as before.
        codons = genome
    else:
        codons = [int(c) for c in genome]
    if not codons:  # every check wraps: left to the plain mapper
        return _map_reference(grammar, [], max_wraps, plans.min_choices)
    try:
        return _map_fast(plans, codons, max_wraps)
    except TypeError:
        if codons is not genome:
            raise
    return _map_fast(plans, [int(c) for c in genome], max_wraps)


def map_genome_reference(
    grammar: Grammar,
    genome: Sequence[int] | np.ndarray,
    *,
    max_wraps: int = 3,
    consumption: Consumption = "geva",
) -> MapResult:
    """`map_genome` by the plainer mapper (one rule expansion per step); same results."""
    return _map_reference(grammar, _codons(genome), max_wraps, _check(max_wraps, consumption))


def _map_fast(plans: FlatPlans, genome: list[int] | tuple[int, ...], max_wraps: int) -> MapResult:
    """The mapper on flattened plans (see `flatten`); `genome` must not be empty.

    The stack holds the units still to run of the productions being expanded, each production's
    units above a marker ``~base`` that restores `base` (the level of the rule whose units are
    on top) once they are done; a production of one unit pushes nothing. `level` is the level
    of the choice point being expanded, `at` that of the rule whose unit is running.
    """
    productions, n_choices, min_choices = plans.productions, plans.n_choices, plans.min_choices
    n = len(genome)
    # The genome repeated once per allowed read: index = used codons, no modulo in the loop.
    g = genome * (max_wraps + 1)
    used = 0
    wraps = 0
    limit = n  # used-codon count at which the next check wraps
    out: list[str] = []
    append = out.append
    stack: list[object] = []
    pop = stack.pop
    push = stack.extend
    push1 = stack.append
    depth = 0
    level = 0
    base = 0
    rule = 0
    while True:
        # expand choice point `rule` at `level`
        if used == limit:
            wraps += 1
            if wraps > max_wraps:
                return MapResult(False, "", used, wraps - 1, depth)
            limit += n
        if level >= depth:
            depth = level + 1
        k = n_choices[rule]
        if k > min_choices:
            rest, need, height, reads, levels, tail, rule, off = productions[rule][g[used] % k]
            used += 1
        else:
            rest, need, height, reads, levels, tail, rule, off = productions[rule][0]
        at = level
        if rest:
            push1(~base)
            push(rest)
            base = level
        while True:
            # run a unit of the production at level `at`
            if need:
                if used + need <= limit:
                    if at + height > depth:
                        depth = at + height
                    for strings, k in reads:
                        append(strings[g[used] % k])
                        used += 1
                else:  # the end of the genome falls inside this unit: check at every read
                    for (strings, k), lv in zip(reads, levels, strict=False):  # levels may hold one more
                        if used == limit:
                            wraps += 1
                            if wraps > max_wraps:
                                return MapResult(False, "", used, wraps - 1, depth)
                            limit += n
                        if at + lv > depth:
                            depth = at + lv
                        append(strings[g[used] % k])
                        used += 1
                    if need > len(reads):
                        if used == limit:
                            wraps += 1
                            if wraps > max_wraps:
                                return MapResult(False, "", used, wraps - 1, depth)
                            limit += n
                        if at + levels[-1] > depth:
                            depth = at + levels[-1]
            if tail:
                append(tail)
            if rule >= 0:
                level = at + off
                break
            while True:
                if not stack:
                    return MapResult(True, "".join(out), used, wraps, depth)
                x = pop()
                if x.__class__ is int:
                    base = ~x  # type: ignore[operator]
                else:
                    break
            need, height, reads, levels, tail, rule, off = x  # type: ignore[misc]
            at = base


def _map_reference(grammar: Grammar, genome: list[int], max_wraps: int, min_choices: int) -> MapResult:
    cg = compiled_of(grammar)
    n_choices, leaf, plans = cg.n_choices, cg.leaf, cg.plans
    n = len(genome)
    # The genome repeated once per allowed read: index = used codons, no modulo in the loop.
    g = genome * (max_wraps + 1)
    used = 0
    wraps = 0
    limit = n  # used-codon count at which the next NT expansion must wrap
    stack: list[object] = []
    out: list[str] = []
    append = out.append
    pop = stack.pop
    push = stack.extend
    push1 = stack.append
    depth = 0
    level = 0
    item = 0
    try:
        while True:
            # expand rule `item` at `level`
            if used == limit:
                wraps += 1
                if wraps > max_wraps:
                    return MapResult(False, "", used, wraps - 1, depth)
                limit += n
            k = n_choices[item]
            if k > min_choices:
                c = g[used] % k
                used += 1
            else:
                c = 0
            if level >= depth:
                depth = level + 1
            strings = leaf[item]
            if strings is not None:
                append(strings[c])
            else:
                plan = plans[item][c]  # type: ignore[index]
                nxt = -1
                for kind, a, b in plan:
                    if kind == TERMINAL:
                        append(a)  # type: ignore[arg-type]
                    elif kind == LEAF:
                        if used == limit:
                            wraps += 1
                            if wraps > max_wraps:
                                return MapResult(False, "", used, wraps - 1, depth)
                            limit += n
                        if a > min_choices:  # type: ignore[operator]
                            append(b[g[used] % a])  # type: ignore[index,operator]
                            used += 1
                        else:
                            append(b[0])  # type: ignore[index]
                        if level + 2 > depth:
                            depth = level + 2
                    else:  # DESCEND: park the rest of the production under a level marker
                        push1(~level)
                        push(b)  # type: ignore[arg-type]
                        nxt = a  # type: ignore[assignment]
                if nxt >= 0:
                    item = nxt
                    level += 1
                    continue
            while stack:
                x = pop()
                if x.__class__ is str:
                    append(x)  # type: ignore[arg-type]
                elif x < 0:  # type: ignore[operator]
                    level = ~x  # type: ignore[operator]
                else:  # a parked sibling: same level as the items above its marker
                    item = x  # type: ignore[assignment]
                    break
            else:
                return MapResult(True, "".join(out), used, wraps, depth)
    except IndexError:  # only an empty genome can index past g
        return MapResult(False, "", used, wraps, depth)
