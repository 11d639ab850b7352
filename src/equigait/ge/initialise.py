"""Initial populations: random genomes and GEVA's RampedFullGrow.

Codon values live in GEVA's range [0, 2**31 - 1). RampedFullGrow follows
`geva.Operator.RampedFullGrowInitialiser` with its quirks:

* the depth ramps from the start rule's min depth d0 (max_depth is raised to d0 if smaller);
  interval k = max(1, pop // (max_depth - d0 + 1)); at every i % k == 0 the depth goes up by one,
  so with integer division the last individuals can be built one or more levels past max_depth;
* per individual one uniform draw u: u > grow_probability -> Grow, else Full
  (so P(grow) = 1 - grow_probability);
* at a non-terminal on level L (root = 0) fail if L > depth; otherwise the candidates are the
  productions with L + production.min_depth <= depth (Full: only the recursive ones if any
  candidate is recursive, "recursive" meaning GEVA's flag `Production.geva_recursive`, which
  marks only the first recursive production of a rule, see `grammar_analysis`); draw the candidate uniformly, then draw t in [0, 2**31 - 1 - n) and
  write t - t % n + choice, so codon % n == choice. The second draw happens for unit rules too
  but their codon is not written (in "eager" consumption it is, so the genome still lines up);
* no tail codons, no duplicate removal; a failed branch stops the individual, which is invalid.

The same initialiser serves both codon-consumption modes ("eager" only adds the unit-rule
codons). PonyGE2 has no RampedFullGrow: its ramped half-and-half (`rhh`) differs in ramp, split,
depth convention and tails, and calls a production recursive when any of its non-terminals
reaches a cycle, so there is no PonyGE2 behaviour to copy here; eager mode uses GEVA's flag too.

Draw order per individual: u, then for each non-terminal in leftmost depth-first order
(choice index, t).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from equigait.ge.grammar import Grammar

CODON_LIMIT = 2**31 - 1  # codons are drawn in [0, CODON_LIMIT)


@dataclass(frozen=True)
class InitialIndividual:
    genome: np.ndarray
    ok: bool  # False when the tree could not be finished within its depth
    grow: bool
    depth_limit: int


def random_genomes(rng: np.random.Generator, n: int, length: int) -> list[np.ndarray]:
    """`n` genomes of `length` codons, uniform in [0, 2**31 - 1) (GEVA's `Initialiser`)."""
    block = rng.integers(0, CODON_LIMIT, size=(n, length), dtype=np.int64)
    return [row.copy() for row in block]


def ramp_depths(grammar: Grammar, population_size: int, max_depth: int) -> list[int]:
    """The depth limit GEVA gives each individual, in population order."""
    d0 = grammar.start.min_depth
    top = max(max_depth, d0)
    interval = max(1, population_size // (top - d0 + 1))
    depths, current = [], d0
    for i in range(population_size):
        if i % interval == 0:
            depth = current
            current += 1
        depths.append(depth)
    return depths


def grow_genome(
    grammar: Grammar, rng: np.random.Generator, depth_limit: int, *, full: bool, eager: bool = False
) -> tuple[np.ndarray, bool]:
    """One GEVA Grow (or Full) derivation to `depth_limit`; returns (codons, finished)."""
    codons: list[int] = []
    idx = grammar.index
    stack: list[tuple[int, int]] = [(0, 0)]  # (rule index, level)
    while stack:
        ri, level = stack.pop()
        if level > depth_limit:
            return np.asarray(codons, dtype=np.int64), False
        rule = grammar.rules[ri]
        cands = [j for j, p in enumerate(rule.productions) if level + p.min_depth <= depth_limit]
        if full:
            rec = [j for j in cands if rule.productions[j].geva_recursive]
            if rec:
                cands = rec
        if not cands:
            return np.asarray(codons, dtype=np.int64), False
        n = len(rule.productions)
        choice = cands[int(rng.integers(len(cands)))]
        t = int(rng.integers(CODON_LIMIT - n))
        if n > 1 or eager:
            codons.append(t - t % n + choice)
        kids = [(idx[s.text], level + 1) for s in rule.productions[choice].symbols if s.is_nt]
        stack.extend(reversed(kids))
    return np.asarray(codons, dtype=np.int64), True


def ramped_full_grow(
    grammar: Grammar,
    rng: np.random.Generator,
    population_size: int,
    max_depth: int,
    grow_probability: float,
    *,
    eager: bool = False,
) -> list[InitialIndividual]:
    out = []
    for depth in ramp_depths(grammar, population_size, max_depth):
        grow = bool(rng.random() > grow_probability)
        genome, ok = grow_genome(grammar, rng, depth, full=not grow, eager=eager)
        out.append(InitialIndividual(genome, ok, grow, depth))
    return out
