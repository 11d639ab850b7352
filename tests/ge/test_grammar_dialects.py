"""Grammar dialects (GEVA's and PonyGE2's readers) and GEVA's recursion flags.

The expected answers were obtained by running the systems' own readers: GEVA 1.2's
`ContextFreeGrammar.readBNFString` (geva-clj d380495, compiled with javac) and PonyGE2's
`representation.grammar.Grammar` (f337171) on the same text.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from equigait.errors import InputError
from equigait.ge import Grammar, load_grammar, parse_grammar
from equigait.ge.bnf import dialect_for, parse_rules
from equigait.ge.grammar_analysis import geva_recursive_marks
from equigait.ge.initialise import grow_genome, ramped_full_grow
from equigait.ge.problems import quartic_grammar_path


def texts(g: Grammar, rule: str) -> list[str]:
    return [p.text for p in g.rule(rule).productions]


def test_geva_dialect_matches_gevas_reader():
    # GEVA printed: <s> -> ['a'] [b c] [\n] [w] [a b] [x#y] [a"b] [a|b]; <t> -> [abcd] [e];
    # <u> -> [x][#][not][a][comment]
    text = (
        '<s> ::= \'a\' | "b c" | \\n | \\w | a\\ b | x#y | "a\\"b" | a\\|b | <t> | <u>\n'
        "<t> ::= ab\\\ncd | e\n"
        "# comment\n"
        "<u> ::= x # not a comment\n"
    )
    g = parse_grammar(text, dialect="geva")
    assert texts(g, "<s>")[:8] == ["'a'", "b c", "\n", "w", "a b", "x#y", 'a"b', "a|b"]
    assert texts(g, "<t>") == ["abcd", "e"]
    assert texts(g, "<u>") == ["x#notacomment"]
    assert parse_grammar(text) == g  # GEVA's is the default


def test_ponyge2_dialect_matches_ponyge2s_reader():
    # PonyGE2 printed: ['a', 'b c', '\n', '\\w', '\\', 'x', 'A\xc3\xa9' (UTF-8 garbled), 'ab cd']
    text = "<s> ::= 'a' | \"b c\" | \\n | \\w | \\\\ | x # comment\n      | \"\\x41é\" | a'b c'd\n"
    g = parse_grammar(text, dialect="ponyge2")
    assert texts(g, "<s>") == ["a", "b c", "\n", "\\w", "\\", "x", "Aé", "ab cd"]


def test_ponyge2_backslash_before_whitespace_is_a_backslash():
    # PonyGE2 read "a\ b" as the terminal 'a\ b' (it keeps spaces); spaces are dropped here
    g = parse_grammar("<s> ::= a\\ b | c\\\\ d\n", dialect="ponyge2")
    assert texts(g, "<s>") == ["a\\b", "c\\d"]


def test_same_text_reads_differently_per_dialect():
    text = "<s> ::= '+' | \\t | x #y\n"
    assert texts(parse_grammar(text, dialect="geva"), "<s>") == ["'+'", "\t", "x#y"]
    assert texts(parse_grammar(text, dialect="ponyge2"), "<s>") == ["+", "\t", "x"]


@pytest.mark.parametrize(
    ("text", "pos", "words"),
    [
        ('<s> ::= "\\x4"\n', (1, 9), "bad backslash escape"),
        ("<s> ::= a\\\n", (1, 9), "bad backslash escape"),
        ("<s> ::= 'a\n", (1, 9), "unterminated"),
        ('<s> ::= a\\"b"\n', (1, 9), "bad backslash escape"),
        ("<s> ::= a\\|b\n", (1, 9), "bad backslash escape"),
        ('<s> ::= "\\ud800"\n', (1, 9), "surrogate"),
        ("<s> ::= a\n<t> ::= \ud800\n", (2, 9), "surrogate"),
    ],
)
def test_ponyge2_dialect_errors_name_the_position(text, pos, words):
    with pytest.raises(InputError) as ei:
        parse_grammar(text, "g.bnf", dialect="ponyge2")
    assert str(ei.value).startswith(f"g.bnf:{pos[0]}:{pos[1]}:") and words in str(ei.value)


def test_geva_dialect_errors():
    with pytest.raises(InputError, match=r"g.bnf:1:9: .*backslash at the end"):
        parse_grammar("<s> ::= a\\", "g.bnf")
    with pytest.raises(InputError, match="unterminated"):
        parse_grammar('<s> ::= "a\n', "g.bnf")
    with pytest.raises(InputError, match="dialect"):
        parse_grammar("<s> ::= a\n", dialect="lark")  # type: ignore[arg-type]


def test_dialect_follows_consumption():
    assert dialect_for("geva") == "geva" and dialect_for("eager") == "ponyge2"


_ALPHABET = st.sampled_from(list("<>abc:=|\"'#\\ \n\txnu0()GE_RANGE0123456789.-+/"))


@settings(max_examples=300, deadline=None)
@given(st.text(_ALPHABET, max_size=80) | st.text(max_size=60), st.sampled_from(["geva", "ponyge2"]))
def test_any_text_gives_grammar_or_input_error_in_both_dialects(text, dialect):
    try:
        g = parse_grammar(text, dialect=dialect)
    except InputError:
        return
    assert isinstance(g, Grammar) and g.rules


def _yearling_grammars() -> dict[str, str]:
    from equigait.anatomy import build_spec
    from equigait.optimise import grammar_writer as gw
    from equigait.optimise.calibration_data import load_base_gait
    from equigait.optimise.default_walk import ADULT_AGE_DAYS, scaled_gait
    from equigait.optimise.space import gait_space, sd_space

    y, a = build_spec(365), build_spec(ADULT_AGE_DAYS)
    gs = gait_space(scaled_gait(load_base_gait(), y.hip_height_m, a.hip_height_m))
    ss = sd_space(np.linspace(50.0, 400.0, 12), np.linspace(2.0, 20.0, 12))
    return {"gait": gw.gait_grammar(gs), "sd": gw.sd_grammar(ss), "combined": gw.combined_grammar(ss, gs)}


def test_shipped_and_written_grammars_read_the_same_in_both_dialects():
    """What equigait ships and writes holds no single quote, backslash or mid-line '#', so the
    dialect cannot change it (the default, GEVA's, included)."""
    shipped = quartic_grammar_path()
    assert load_grammar(shipped, dialect="geva") == load_grammar(shipped, dialect="ponyge2")
    for name, text in _yearling_grammars().items():
        body = "\n".join(line for line in text.splitlines() if not line.startswith("#"))
        assert "'" not in body and "\\" not in body and "#" not in body, name
        geva, pony = parse_grammar(text, dialect="geva"), parse_grammar(text, dialect="ponyge2")
        assert geva == pony, name
        assert len(geva.rules) > 30
    # every rule the writer defines is read (the count follows the shipped base gait's terms: 207
    # rules for the gait calibrated before the credible-walk fitness)
    gait_text = _yearling_grammars()["gait"]
    defined = sum(1 for line in gait_text.splitlines() if "::=" in line and not line.startswith("#"))
    assert len(parse_grammar(gait_text).rules) == defined


# ----------------------------------------------------------------- GEVA's recursion flags


SR_GRAMMAR = (  # GEVA's own sr_grammar_gr.bnf
    "<prog> ::= <expr>\n"
    "<expr> ::= <expr> <op> <expr> | ( <expr> <op> <expr> ) | <pre-op> ( <expr> ) | <protected-op> |<var>\n"
    "<op> ::= + | * | -\n"
    "<protected-op> ::= div( <expr>, <expr>)\n"
    "<pre-op> ::= sin | cos | exp | inv | log\n"
    "<var> ::= X | 1.0\n"
)


def _flags(g: Grammar) -> dict[str, str]:
    return {r.name: "".join("R" if p.geva_recursive else "-" for p in r.productions) for r in g.rules}


def test_geva_marks_match_gevas_own_flags_on_sr_grammar():
    # GEVA printed the production flags of its sr_grammar_gr.bnf as below
    g = parse_grammar(SR_GRAMMAR)
    # <expr>'s 4th production is marked while testing <protected-op> (the path back runs through it)
    assert _flags(g) == {
        "<prog>": "-",
        "<expr>": "R--R-",
        "<op>": "---",
        "<protected-op>": "R",
        "<pre-op>": "-----",
        "<var>": "--",
    }
    assert [p.recursive for p in g.rule("<expr>").productions] == [True, True, True, True, False]


def test_geva_marks_follow_the_first_path_found():
    # <a>: productions 0 and 1 both lead back to <a>; GEVA marks only the first.
    # <b> ::= <c> | <a>: testing <b> goes <b> -> <c> (dead end) -> <a> -> <b>: marks <b>[1], <a>[1]
    g = parse_grammar("<a> ::= <a> x | <b> | y\n<b> ::= <c> | <a>\n<c> ::= z | w\n")
    assert _flags(g) == {"<a>": "RR-", "<b>": "-R", "<c>": "--"}
    assert geva_recursive_marks([[[0], [1], []], [[2], [0]], [[], []]]) == {(0, 0), (0, 1), (1, 1)}
    g2 = parse_grammar("<a> ::= <a> x | ( <a> ) | y\n")
    assert _flags(g2) == {"<a>": "R--"}


def test_full_initialiser_picks_only_gevas_marked_production():
    """Full at depth 3 on <a> ::= <a> x | ( <a> ) | y: GEVA allows only production 0 while a
    recursive one fits (two levels), so the tree is <a> -> <a> x -> (<a> x) x -> y x x."""
    g = parse_grammar("<a> ::= <a> x | ( <a> ) | y\n")
    seen = set()
    for seed in range(40):
        genome, ok = grow_genome(g, np.random.default_rng(seed), 3, full=True)
        assert ok
        seen.add(tuple(int(c) % 3 for c in genome))
    assert seen == {(0, 0, 0, 2)}


def test_ramped_full_grow_matches_gevas_initialiser_on_sr_grammar():
    """GEVA 1.2's RampedFullGrowInitialiser (geva-clj d380495; FullInitialiser + GrowInitialiser,
    population 100, max depth 10, grow probability 0.5, MersenneTwisterFast seeds 1..200) built
    20,000 valid genomes of mean length 49.48 (sd 72.7; no tails, so length = used codons). Here
    10,000 of them; marking every recursive production instead of GEVA's first gives 44.5."""
    g = parse_grammar(SR_GRAMMAR)
    lengths = [
        len(ind.genome)
        for seed in range(100)
        for ind in ramped_full_grow(g, np.random.default_rng(seed), 100, 10, 0.5)
        if ind.ok
    ]
    assert len(lengths) == 10_000
    # standard error of the difference: 72.7 * sqrt(1/10000 + 1/20000) = 0.89
    assert abs(np.mean(lengths) - 49.48) < 2.5


def _joined(alt: tuple, strip_ws: bool) -> list[list[str]]:
    out: list[list[str]] = []
    for s in alt:
        text = s.text.replace(" ", "").replace("\t", "") if strip_ws and not s.is_nt else s.text
        if s.is_nt:
            out.append(["N", text])
        elif text:
            if out and out[-1][0] == "T":
                out[-1][1] += text
            else:
                out.append(["T", text])
    return out


@pytest.mark.parametrize("dialect", ["geva", "ponyge2"])
def test_random_texts_read_as_the_systems_own_readers_read_them(dialect):
    """60 random grammar-like texts per dialect (quotes, backslashes, '#', bars, tabs), with the
    rules GEVA's / PonyGE2's own reader produced (tests/ge/data/grammar_reader_cases.json says
    how they were made). Across 3,000 such texts no accepted one read differently."""
    cases = json.loads((Path(__file__).parent / "data" / "grammar_reader_cases.json").read_text())[dialect]
    assert len(cases) == 60
    for case in cases:
        raw = parse_rules(case["text"], "case", dialect)
        ours = {r.name: [_joined(alt, dialect == "ponyge2") for alt in r.alternatives] for r in raw}
        assert ours == case["rules"], case["text"]
