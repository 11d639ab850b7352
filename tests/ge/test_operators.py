"""Variation, selection and initialisation operators (GEVA semantics, statistical checks)."""

from __future__ import annotations

from math import comb

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from equigait.ge import map_genome, parse_grammar
from equigait.ge.initialise import CODON_LIMIT, ramp_depths, ramped_full_grow, random_genomes
from equigait.ge.operators import crossover_pair, crossover_population, int_flip_mutation, tournament_select

G1 = parse_grammar("<e> ::= <e> <op> <e> | <v>\n<op> ::= + | *\n<v> ::= x | 1\n")


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32), st.integers(1, 30), st.integers(1, 30))
def test_fixed_point_crossover_keeps_lengths_and_swaps_a_prefix(seed, la, lb):
    rng = np.random.default_rng(seed)
    a, b = np.arange(la), 1000 + np.arange(lb)
    c1, c2 = crossover_pair(rng, a, b, 1.0, True)
    assert (len(c1), len(c2)) == (la, lb)
    p = int(np.sum(c1 >= 1000))  # c1 = b[:p] + a[p:]
    assert np.array_equal(c1, np.concatenate([b[:p], a[p:]]))
    assert np.array_equal(c2, np.concatenate([a[:p], b[p:]]))
    assert p < min(la, lb)


def test_variable_point_crossover_conserves_codons():
    rng = np.random.default_rng(1)
    lengths = set()
    for _ in range(200):
        a, b = np.arange(10), 100 + np.arange(20)
        c1, c2 = crossover_pair(rng, a, b, 1.0, False)
        assert sorted(np.concatenate([c1, c2]).tolist()) == sorted(np.concatenate([a, b]).tolist())
        lengths.add(len(c1))
    assert len(lengths) > 5  # lengths do change with independent points


def test_crossover_probability():
    rng = np.random.default_rng(2)
    genomes = [np.full(50, i) for i in range(6)]
    changed = 0
    trials = 2000
    for _ in range(trials):
        out = crossover_population(rng, genomes, 0.6, True)
        changed += int(not np.array_equal(out[0], genomes[0]))
        assert [len(g) for g in out] == [50] * 6
    # P(changed) = 0.6 * P(point > 0) = 0.6 * 49/50
    assert abs(changed / trials - 0.6 * 49 / 50) < 0.04


def test_odd_population_crossover_is_gevas():
    """GEVA's CrossoverModule with an odd count: the last individual is never crossed and the
    pair before it goes through the crossover twice (the list handed to the operator still holds
    that pair), after GEVA draws the partner it never uses."""
    odd = [np.full(50, i) for i in range(7)]
    sandwiches = 0
    for s in range(200):
        out = crossover_population(np.random.default_rng(s), odd, 1.0, True)
        assert np.array_equal(out[6], odd[6])
        assert all(6 not in set(g.tolist()) for g in out[:6])
        # pairs (0,1) and (2,3) are crossed once: a prefix from the partner, then their own
        for i, j in ((0, 1), (2, 3)):
            v = out[i].tolist()
            p = v.count(j)
            assert v == [j] * p + [i] * (50 - p)
        # pair (4,5) twice: prefixes [0,p1) and [0,p2) swapped in turn leave 4s, 5s, 4s
        v = out[4].tolist()
        lo = next((k for k, x in enumerate(v) if x == 5), 50)
        hi = lo + v[lo:].count(5)
        assert v == [4] * lo + [5] * (hi - lo) + [4] * (50 - hi)
        sandwiches += lo > 0 and hi > lo
        # the draw order, replayed by hand
        rng = np.random.default_rng(s)
        exp = list(odd)
        for i in (0, 2, 4):
            exp[i], exp[i + 1] = crossover_pair(rng, exp[i], exp[i + 1], 1.0, True)
        rng.integers(6)
        exp[4], exp[5] = crossover_pair(rng, exp[4], exp[5], 1.0, True)
        assert all(np.array_equal(a, b) for a, b in zip(out, exp, strict=True))
    # one crossover alone can never leave a 4 before a 5; two do unless a point is 0 or they are
    # equal: P = (49/50)**2 - 49/50**2 = 0.941, 188 of 200 expected (GEVA's own module: 191)
    assert 170 < sandwiches < 200


def test_mutation_rate_close_to_p():
    rng = np.random.default_rng(4)
    genomes = [np.zeros(1000, dtype=np.int64) for _ in range(100)]
    out = int_flip_mutation(rng, genomes, 0.02)
    flips = sum(int(np.count_nonzero(g)) for g in out)
    n = 100_000
    assert abs(flips - 0.02 * n) < 4 * np.sqrt(n * 0.02 * 0.98)
    assert all(len(g) == 1000 for g in out)
    assert max(int(g.max()) for g in out) < CODON_LIMIT
    assert all(np.count_nonzero(g) == 0 for g in genomes)  # parents untouched


def test_tournament_with_replacement_matches_formula():
    rng = np.random.default_rng(5)
    n, k, draws = 6, 3, 60_000
    fitness = np.array([5.0, 1.0, 3.0, 0.5, 4.0, 2.0])
    rank = np.argsort(np.argsort(fitness))  # 0 = best
    wins = np.bincount(tournament_select(rng, fitness, draws, k), minlength=n) / draws
    # with replacement: P(individual of rank r wins) = ((n-r)^k - (n-r-1)^k) / n^k
    expected = np.array([((n - r) ** k - (n - r - 1) ** k) / n**k for r in rank])
    assert np.allclose(wins, expected, atol=0.01)
    # without replacement the best would win with C(n-1,k-1)/C(n,k) = 0.5, not 0.42
    assert abs(wins[3] - comb(n - 1, k - 1) / comb(n, k)) > 0.05


def test_tournament_ties_go_to_earlier_drawn():
    rng = np.random.default_rng(6)
    fitness = np.zeros(4)
    state = rng.bit_generator.state
    winners = tournament_select(rng, fitness, 1000, 3)
    rng.bit_generator.state = state
    draws = rng.integers(0, 4, size=(1000, 3))
    assert np.array_equal(winners, draws[:, 0])


def test_random_genomes_range_and_shape():
    gs = random_genomes(np.random.default_rng(7), 5, 200)
    assert len(gs) == 5 and all(len(g) == 200 for g in gs)
    assert all(int(g.min()) >= 0 and int(g.max()) < CODON_LIMIT for g in gs)


def test_ramp_follows_geva_including_overshoot():
    # d0 = 2 for G1; k = 75 // (10 - 2 + 1) = 8; depths 2..11, last 3 at 11
    d = ramp_depths(G1, 75, 10)
    assert d[:8] == [2] * 8 and d[8] == 3 and d[-3:] == [11, 11, 11] and max(d) == 11
    assert ramp_depths(G1, 5, 10) == [2, 3, 4, 5, 6]  # k floors at 1


def test_ramped_full_grow_genomes_map_to_trees_within_depth():
    inds = ramped_full_grow(G1, np.random.default_rng(8), 200, 6, 0.5)
    grows = sum(i.grow for i in inds)
    assert 70 < grows < 130
    for ind in inds:
        assert ind.ok
        r = map_genome(G1, ind.genome, max_wraps=0)
        assert r.valid and r.used_codons == len(ind.genome)  # no tail codons
        assert r.depth <= ind.depth_limit + 1  # NTs at levels <= limit, terminals one below
        assert all(int(c) < CODON_LIMIT for c in ind.genome)
    full_deep = [i for i in inds if not i.grow and i.depth_limit == 6]
    assert full_deep and all(map_genome(G1, i.genome).depth == 7 for i in full_deep)


def test_grow_probability_is_inverted_like_geva():
    inds = ramped_full_grow(G1, np.random.default_rng(9), 400, 5, 0.9)
    assert sum(i.grow for i in inds) < 80  # P(grow) = 1 - 0.9


def test_eager_init_writes_codon_for_unit_rules():
    g = parse_grammar("<s> ::= <t>\n<t> ::= <u> | y\n<u> ::= z\n")
    inds = ramped_full_grow(g, np.random.default_rng(10), 20, 4, 0.5, eager=True)
    for ind in inds:
        assert map_genome(g, ind.genome, max_wraps=0, consumption="eager").used_codons == len(ind.genome)
