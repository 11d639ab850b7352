"""The mapper against GEVA/PonyGE2 cases checked by running both, and a plain reference mapper."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from equigait.ge import Grammar, MapResult, map_genome, map_genomes, parse_grammar

G1 = parse_grammar("<e> ::= <e> <op> <e> | <v>\n<op> ::= + | *\n<v> ::= x | 1\n")
G2 = parse_grammar("<s> ::= <t>\n<t> ::= <u> | y\n<u> ::= z\n")


# "Checked by running both mappers" table of ge-semantics.md
@pytest.mark.parametrize(
    ("grammar", "genome", "wraps", "mode", "valid", "phen", "used", "nwraps"),
    [
        (G1, [2, 5, 3, 4, 7], 3, "geva", True, "1+x", 6, 1),
        (G1, [2, 5, 3, 4, 7], 3, "eager", True, "1+x", 6, 1),
        (G1, [0], 3, "geva", False, "", 4, 3),
        (G1, [0], 3, "eager", False, "", 4, 3),  # PonyGE2 tree mapper: 4 reads
        (G1, [1, 1], 3, "geva", True, "1", 2, 0),
        (G1, [1, 1], 3, "eager", True, "1", 2, 0),
        (G1, [2, 5, 3, 4, 7], 0, "geva", False, "", 5, 0),
        (G1, [2, 5, 3, 4, 7], 0, "eager", False, "", 5, 0),  # tree mapper: 5
        (G2, [0, 1], 3, "geva", True, "z", 1, 0),
        (G2, [0, 1], 3, "eager", True, "y", 2, 0),
        (G2, [0], 0, "geva", False, "", 1, 0),  # needs a wrap at <u>, which reads no codon
        (G1, [0, 1, 1], 1, "geva", True, "1+1", 6, 1),
        (G1, [0, 1, 1], 2, "geva", True, "1+1", 6, 1),
        (G1, [0, 1, 1], 1, "eager", True, "1+1", 6, 1),  # tree mapper (linear one says invalid)
    ],
)
def test_reference_table(grammar, genome, wraps, mode, valid, phen, used, nwraps):
    r = map_genome(grammar, genome, max_wraps=wraps, consumption=mode)
    assert (r.valid, r.phenotype, r.used_codons) == (valid, phen, used)
    if valid:
        assert r.wraps == nwraps


def test_depth_root_at_level_zero():
    assert map_genome(G1, [1, 1]).depth == 2  # <e>0 <v>1 '1'2
    assert map_genome(G1, [2, 5, 3, 4, 7]).depth == 3
    assert map_genome(parse_grammar("<s> ::= a\n"), []).depth == 1


def test_quoted_spaces_kept_bare_whitespace_dropped():
    g = parse_grammar('<s> ::= a  b " c " <t>\n<t> ::= "d e"\n')
    assert map_genome(g, []).phenotype == "ab c d e"


def test_empty_genome():
    assert not map_genome(G1, []).valid
    r = map_genome(G2, [])  # the first NT check already wraps; then <t> needs a codon
    assert not r.valid
    # GEVA wraps at every NT expansion of an empty genome: 2 NTs need 2 wraps
    unit = parse_grammar("<s> ::= <t> q\n<t> ::= p\n")
    assert not map_genome(unit, [], max_wraps=1).valid
    ok = map_genome(unit, [], max_wraps=2)
    assert ok.valid and ok.phenotype == "pq" and ok.wraps == 2


def test_numpy_genomes_and_batch():
    gs = [np.array([2, 5, 3, 4, 7]), [1, 1]]
    assert [r.phenotype for r in map_genomes(G1, gs)] == ["1+x", "1"]


def reference_map(g: Grammar, genome: list[int], max_wraps: int, eager: bool) -> MapResult:
    """Direct transcription of GEVA's recursive growNode (with an explicit stack)."""
    n = len(genome)
    state = {"pos": 0, "wrap": 1, "used": 0}
    out: list[str] = []
    depth = 0
    stack = [(g.start.name, 0)]
    while stack:
        sym, level = stack.pop()
        if not sym.startswith("<") or sym not in g.index:
            out.append(sym)
            depth = max(depth, level)
            continue
        rule = g.rule(sym)
        depth = max(depth, level)
        if state["pos"] >= n:
            state["wrap"] += 1
            state["pos"] = 0
        if state["wrap"] > max_wraps + 1:
            return MapResult(False, "", state["used"], state["wrap"] - 2, depth)
        k = len(rule.productions)
        if k > 1 or eager:
            if n == 0:
                return MapResult(False, "", state["used"], state["wrap"] - 1, depth)
            c = genome[state["pos"]] % k
            state["pos"] += 1
            state["used"] += 1
        else:
            c = 0
        syms = rule.productions[c].symbols
        for s in reversed(syms):
            stack.append((s.text if s.is_nt else "\0" + s.text, level + 1))
    text = "".join(s[1:] for s in out)
    return MapResult(True, text, state["used"], state["wrap"] - 1, depth)


GRAMMARS = [
    G1,
    G2,
    parse_grammar(
        "<p> ::= <j> ; <j> | <p> , <p> | [ <k> ]\n<j> ::= a= <n> <h> | <k>\n<h> ::= + <n> <h> | <w>\n"
        "<w> ::= .\n<k> ::= <n> * <n> | ( <p> )\n<n> ::= GE_RANGE:7\n"
    ),
]


@settings(max_examples=400, deadline=None)
@given(
    st.sampled_from(range(len(GRAMMARS))),
    st.lists(st.integers(0, 2**31 - 2), max_size=40),
    st.integers(0, 4),
    st.booleans(),
)
def test_fast_mapper_equals_reference(gi, genome, wraps, eager):
    g = GRAMMARS[gi]
    r = map_genome(g, genome, max_wraps=wraps, consumption="eager" if eager else "geva")
    ref = reference_map(g, genome, wraps, eager)
    assert isinstance(r, MapResult)
    assert r.valid == ref.valid
    if r.valid:
        assert (r.phenotype, r.used_codons, r.wraps, r.depth) == (
            ref.phenotype,
            ref.used_codons,
            ref.wraps,
            ref.depth,
        )
    else:
        assert r.used_codons == ref.used_codons
