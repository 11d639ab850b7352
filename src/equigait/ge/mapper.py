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
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from equigait.ge.compiled import LEAF, TERMINAL
from equigait.ge.grammar import Grammar

Consumption = Literal["geva", "eager"]


@dataclass(frozen=True)
class MapResult:
    valid: bool
    phenotype: str
    used_codons: int
    wraps: int
    depth: int


def map_genome(
    grammar: Grammar,
    genome: Sequence[int] | np.ndarray,
    *,
    max_wraps: int = 3,
    consumption: Consumption = "geva",
) -> MapResult:
    """Map one genome (any sequence of non-negative ints)."""
    if consumption not in ("geva", "eager"):
        raise ValueError(f"consumption must be 'geva' or 'eager', not {consumption!r}")
    if max_wraps < 0:
        raise ValueError("max_wraps must be >= 0")
    codons = genome.tolist() if isinstance(genome, np.ndarray) else [int(c) for c in genome]
    return _map(grammar, codons, max_wraps, 0 if consumption == "eager" else 1)


def map_genomes(
    grammar: Grammar,
    genomes: Iterable[Sequence[int] | np.ndarray],
    *,
    max_wraps: int = 3,
    consumption: Consumption = "geva",
) -> list[MapResult]:
    """Map many genomes with the same settings."""
    return [map_genome(grammar, g, max_wraps=max_wraps, consumption=consumption) for g in genomes]


def _map(grammar: Grammar, genome: list[int], max_wraps: int, min_choices: int) -> MapResult:
    cg = grammar.compiled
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
