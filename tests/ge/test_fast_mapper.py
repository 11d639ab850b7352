"""The flattened mapper (`map_genome`, `map_genomes`) against the plain one (`map_genome_reference`).

The grammars exercise what the flattening does: inlined single-production rules (chains, unit
rules around choice points, a start rule that is one), glued and unglued tables, rules too large
to inline, and right-recursive lists; genomes are short enough that most mappings wrap.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from equigait.ge import MapResult, map_genome, map_genomes, parse_grammar
from equigait.ge.flatten import GLUE_MAX, INLINE_MAX
from equigait.ge.mapper import map_genome_reference


def gait_like() -> str:
    joints = [f"<j{i}>" for i in range(4)]
    return "\n".join(
        [
            "<gait> ::= <sd> ; <cycle> | <pad0> <pad1> <pad2>",
            "<sd> ::= k= <k> ,b= <b>",
            "<cycle> ::= " + " ; ".join(joints),
            *[f"{j} ::= a= <amp> ,p= <phase> <harm>" for j in joints],
            "<harm> ::= <w> | + <amp> * <phase> <harm>",
            "<w> ::= .",
            "<amp> ::= GE_RANGE:0.5..1.5/7",
            "<phase> ::= GE_RANGE:5",
            "<k> ::= GE_RANGE:3",
            "<b> ::= GE_RANGE:1..4",
            *[f"<pad{i}> ::= <amp> | <k> <b>" for i in range(3)],
        ]
    )


GRAMMARS = {
    "gait_like": parse_grammar(gait_like()),
    "expr": parse_grammar("<e> ::= <e> <op> <e> | <v>\n<op> ::= + | *\n<v> ::= x | 1\n"),
    # unit chains around choice points, a unit start rule, single-terminal leaf rules
    "units": parse_grammar(
        "<s> ::= <a>\n<a> ::= [ <b> <c> ]\n<b> ::= <u> | <a> <c>\n<u> ::= <q> x\n<q> ::= q\n"
        "<c> ::= <d> <d>\n<d> ::= y | <n>\n<n> ::= GE_RANGE:3\n"
    ),
    "lists": parse_grammar(
        "<p> ::= <j> ; <j> | <p> , <p> | [ <k> ]\n<j> ::= a= <n> <h> | <k>\n<h> ::= + <n> <h> | <w>\n"
        "<w> ::= .\n<k> ::= <n> * <n> | ( <p> )\n<n> ::= GE_RANGE:7\n"
    ),
    # empty terminals: a production and a single-production rule that write nothing
    "empty": parse_grammar('<s> ::= <u> | "" | <s> <e> <s>\n<u> ::= ""\n<e> ::= "" | - | <u>\n'),
    # a table too large to glue the text before it onto
    "big_table": parse_grammar(
        f"<s> ::= v= <big> ; <t> | <s> <s>\n<t> ::= w= <big> <big>\n<big> ::= GE_RANGE:{GLUE_MAX + 3}\n"
    ),
}


@pytest.mark.parametrize("name", sorted(GRAMMARS))
@pytest.mark.parametrize("consumption", ["geva", "eager"])
@pytest.mark.parametrize("max_wraps", [0, 1, 3])
def test_random_genomes_match_reference(name, consumption, max_wraps):
    g = GRAMMARS[name]
    rng = np.random.default_rng(len(name) * 7 + max_wraps)
    n_valid = 0
    for size in [1, 2, 3, 5, 8, 13, 30, 60]:
        for _ in range(25):
            genome = rng.integers(0, 2**31 - 1, size)
            r = map_genome(g, genome, max_wraps=max_wraps, consumption=consumption)
            ref = map_genome_reference(g, genome, max_wraps=max_wraps, consumption=consumption)
            assert r == ref
            n_valid += ref.valid
    assert 0 < n_valid < 200, n_valid  # both kinds of result were compared


def _has_wrapped_valid(g, consumption):
    rng = np.random.default_rng(3)
    for _ in range(400):
        r = map_genome(g, rng.integers(0, 100, 4), consumption=consumption)
        if r.valid and r.wraps > 0:
            return True
    return False


def test_short_genomes_wrap_and_stay_valid():
    # the wrap checks of inlined rules are exercised, not just skipped
    assert _has_wrapped_valid(GRAMMARS["gait_like"], "geva")
    assert _has_wrapped_valid(GRAMMARS["units"], "eager")


def test_rule_too_large_to_inline():
    # <r0> expands to 2**13 terminals through single-production rules: kept as a choice point
    lines = (
        ["<s> ::= <r0> | z"] + [f"<r{i}> ::= <r{i + 1}> <r{i + 1}>" for i in range(13)] + ["<r13> ::= <t>"]
    )
    lines.append("<t> ::= a | b")
    g = parse_grammar("\n".join(lines) + "\n")
    assert INLINE_MAX < 2**13
    for consumption in ("geva", "eager"):
        for genome in ([0] + [1, 0] * 9000, [0, 1, 1], [1]):
            r = map_genome(g, genome, max_wraps=1, consumption=consumption)
            ref = map_genome_reference(g, genome, max_wraps=1, consumption=consumption)
            assert r == ref
    assert len(map_genome(g, [0] + [1, 0] * 9000).phenotype) == 2**13


def test_genome_types_and_batch_agree():
    g = GRAMMARS["lists"]
    rng = np.random.default_rng(5)
    genomes = [rng.integers(0, 1000, 12) for _ in range(40)]
    expected = [map_genome_reference(g, x) for x in genomes]
    assert map_genomes(g, genomes) == expected
    assert [map_genome(g, x.tolist()) for x in genomes] == expected
    assert [map_genome(g, tuple(x.tolist())) for x in genomes] == expected
    assert [map_genome(g, list(x)) for x in genomes] == expected  # numpy integer codons
    # non-int codons are converted with int() as before
    assert [map_genome(g, [float(c) + 0.5 for c in x]) for x in genomes] == expected
    assert [map_genome(g, iter(x.tolist())) for x in genomes[:1]] == expected[:1]  # type: ignore[arg-type]
    assert map_genomes(g, [[], np.zeros(0, dtype=np.int64)]) == [map_genome_reference(g, [])] * 2


def test_bad_settings_rejected():
    g = GRAMMARS["expr"]
    with pytest.raises(ValueError):
        map_genome(g, [1], max_wraps=-1)
    with pytest.raises(ValueError):
        map_genomes(g, [[1]], consumption="lazy")  # type: ignore[arg-type]


@settings(max_examples=300, deadline=None)
@given(
    st.sampled_from(sorted(GRAMMARS)),
    st.lists(st.integers(0, 2**31 - 2), max_size=30),
    st.integers(0, 3),
    st.booleans(),
)
def test_fast_equals_reference_property(name, genome, wraps, eager):
    g = GRAMMARS[name]
    mode = "eager" if eager else "geva"
    r = map_genome(g, genome, max_wraps=wraps, consumption=mode)
    ref = map_genome_reference(g, genome, max_wraps=wraps, consumption=mode)
    assert isinstance(r, MapResult)
    assert r == ref
