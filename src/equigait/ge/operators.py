"""GEVA's variation and selection operators on integer genomes (numpy int64 arrays).

Draw orders (all from the one Generator passed in):

* `tournament_select`: one `integers(0, N, (n, k))` block; row i is tournament i.
* `crossover_population`: pairs (0,1), (2,3), ...; per pair `random()` < p decides crossover, then
  `random()` < 0.5 is GEVA's `nextBoolean` picking which parent is c1, then the point(s):
  fixed: one `integers(min(m1, m2))`; variable: `integers(m1)`, `integers(m2)`, where m is the
  genome length (or, with codons_used_sensitive, used % length when that is > 0). With an odd
  count N >= 3, GEVA's quirk: one `integers(N - 1)` draw (the "random other" partner GEVA picks
  and never uses), then the pair (N - 3, N - 2) goes through the crossover a second time (all of
  its draws again) and the last genome is never crossed.
* `int_flip_mutation`: one `random(total codons)` block over all genomes in order, then one
  `integers(0, 2**31 - 1, flips)` block for the new values.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from equigait.ge.initialise import CODON_LIMIT


def tournament_select(rng: np.random.Generator, fitness: np.ndarray, n: int, k: int) -> np.ndarray:
    """Indices of `n` winners of size-`k` tournaments drawn with replacement.

    Lowest fitness wins; on ties the earlier-drawn contestant wins (GEVA's stable sort).
    """
    draws = rng.integers(0, len(fitness), size=(n, k))
    return draws[np.arange(n), np.argmin(fitness[draws], axis=1)]


def _max_point(g: np.ndarray, used: int | None) -> int:
    if used is not None and len(g) > 0:
        m = used % len(g)
        if m > 0:
            return m
    return len(g)


def crossover_pair(
    rng: np.random.Generator,
    a: np.ndarray,
    b: np.ndarray,
    probability: float,
    fixed_point: bool,
    used: tuple[int | None, int | None] = (None, None),
) -> tuple[np.ndarray, np.ndarray]:
    """GEVA `SinglePointCrossover.doOperation` on one pair; returns new arrays (a', b')."""
    if not rng.random() < probability:
        return a, b
    ma, mb = _max_point(a, used[0]), _max_point(b, used[1])
    swap = not rng.random() < 0.5
    c1, c2, m1, m2 = (b, a, mb, ma) if swap else (a, b, ma, mb)
    if fixed_point:
        lim = min(m1, m2)
        if lim == 0:
            return a, b
        p = int(rng.integers(lim))
        n1 = np.concatenate([c2[:p], c1[p:]])
        n2 = np.concatenate([c1[:p], c2[p:]])
    else:
        if m1 == 0 or m2 == 0:
            return a, b
        p1, p2 = int(rng.integers(m1)), int(rng.integers(m2))
        n1 = np.concatenate([c1[:p1], c2[p2:]])
        n2 = np.concatenate([c2[:p2], c1[p1:]])
    return (n2, n1) if swap else (n1, n2)


def crossover_population(
    rng: np.random.Generator,
    genomes: Sequence[np.ndarray],
    probability: float,
    fixed_point: bool,
    used: Sequence[int] | None = None,
) -> list[np.ndarray]:
    """GEVA `CrossoverModule.perform`: consecutive pairs (0, 1), (2, 3), ...

    With an odd count GEVA means to cross the last individual with a random other, but the list
    it hands to `SinglePointCrossover.doOperation` is not cleared after the loop, so it holds
    [N-3, N-2, last, other] and only the first two are crossed (again); `getRandomNotThis` still
    draws the partner. This is copied as is (GEVA v1.2 `Operator/CrossoverModule.java`), so the
    last of an odd population goes to mutation as a plain copy of its tournament winner.
    (Population 1 never reaches here: GEParams needs at least 2.)
    """
    out = list(genomes)
    u: list[int | None] = list(used) if used is not None else [None] * len(out)
    n = len(out)
    for i in range(0, n - 1, 2):
        out[i], out[i + 1] = crossover_pair(
            rng, out[i], out[i + 1], probability, fixed_point, (u[i], u[i + 1])
        )
    if n % 2 == 1 and n > 1:
        rng.integers(n - 1)  # GEVA's unused random partner for the last individual
        a, b = n - 3, n - 2
        out[a], out[b] = crossover_pair(rng, out[a], out[b], probability, fixed_point, (u[a], u[b]))
    return out


def int_flip_mutation(
    rng: np.random.Generator, genomes: Sequence[np.ndarray], probability: float
) -> list[np.ndarray]:
    """Each codon of every whole genome becomes a fresh random codon with `probability`."""
    lengths = np.array([len(g) for g in genomes], dtype=np.int64)
    total = int(lengths.sum())
    flat = np.concatenate(list(genomes)) if total else np.zeros(0, dtype=np.int64)
    mask = rng.random(total) < probability
    flat = flat.copy()
    flat[mask] = rng.integers(0, CODON_LIMIT, size=int(mask.sum()), dtype=np.int64)
    return [part.copy() for part in np.split(flat, np.cumsum(lengths)[:-1])] if len(genomes) else []
