"""Grammar parsing, checks with positions, numeric ranges, GEVA analysis fields."""

from __future__ import annotations

import contextlib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from equigait.errors import InputError
from equigait.ge import Grammar, load_grammar, parse_grammar


def test_multiline_comments_quotes():
    # PonyGE2's dialect: trailing comments and single-quoted literals (see test_grammar_dialects)
    g = parse_grammar(
        "# a comment\n"
        "<e> ::= <e> <op> <e>   # trailing comment\n"
        "      | <v>\n"
        '<op> ::= "+" | " * " | \'|\' | "#"\n'
        "<v> ::= x |\n"
        "        1\n",
        dialect="ponyge2",
    )
    assert [r.name for r in g.rules] == ["<e>", "<op>", "<v>"]
    assert [p.text for p in g.rule("<op>").productions] == ["+", " * ", "|", "#"]
    assert [p.text for p in g.rule("<v>").productions] == ["x", "1"]
    assert g.start.name == "<e>"


def test_min_depth_and_recursion_follow_geva_convention():
    g = parse_grammar("<e> ::= <e> <op> <e> | <v>\n<op> ::= + | *\n<v> ::= x | 1\n")
    e, op, v = g.rules
    assert (e.min_depth, op.min_depth, v.min_depth) == (2, 1, 1)
    assert e.recursive and not op.recursive and not v.recursive
    assert [p.min_depth for p in e.productions] == [2, 1]
    assert [p.recursive for p in e.productions] == [True, False]
    # mutual recursion: <a> -> <b> -> <a>
    g2 = parse_grammar("<a> ::= <b> | z\n<b> ::= ( <a> )\n")
    assert g2.rule("<a>").recursive and g2.rule("<b>").recursive
    assert g2.rule("<a>").min_depth == 1 and g2.rule("<b>").min_depth == 2


@pytest.mark.parametrize(
    ("spec", "values"),
    [
        ("GE_RANGE:5", ["0", "1", "2", "3", "4"]),
        ("GE_RANGE:-2..2", ["-2", "-1", "0", "1", "2"]),
        ("GE_RANGE:0.5..1.25:0.25", ["0.50", "0.75", "1.00", "1.25"]),
        ("GE_RANGE:0..10:5", ["0", "5", "10"]),
        ("GE_RANGE:0..1/5", ["0", "0.25", "0.5", "0.75", "1"]),
    ],
)
def test_numeric_ranges(spec, values):
    g = parse_grammar(f"<s> ::= k= <n>\n<n> ::= {spec}\n")
    assert [p.text for p in g.rule("<n>").productions] == values


def test_range_of_50_and_quoted_range_is_literal():
    g = parse_grammar('<s> ::= <n> | "GE_RANGE:3"\n<n> ::= GE_RANGE:50\n')
    assert len(g.rule("<n>").productions) == 50
    assert g.rule("<s>").productions[1].text == "GE_RANGE:3"


@pytest.mark.parametrize(
    ("text", "pos", "words"),
    [
        ("<a> ::= x | <b>\n", (1, 13), "undefined non-terminal <b>"),
        ("<a> ::= x\n<b> ::= y\n", (2, 1), "unreachable"),
        ("<a> ::= <b> | x\n<b> ::= ( <b> )\n", (2, 1), "never finish"),
        ("# nothing\n\n", (1, 1), "empty grammar"),
        ("<a> ::= x | | y\n", (1, 13), "empty alternative"),
        ("<a> ::= x <= y\n", (1, 11), "'<'"),
        ('<a> ::= "x\n', (1, 9), "unterminated"),
        ("x ::= y\n", (1, 1), "expected a rule"),
        ("<a> ::= x\n<a> ::= y\n", (2, 1), "defined twice"),
        ("<a> ::= GE_RANGE:0\n", (1, 9), "GE_RANGE"),
        ("<a> ::= GE_RANGE:5 x\n", (1, 9), "alone"),
        ("<a> ::= x ::= y\n", (1, 11), "::="),
    ],
)
def test_errors_name_file_line_column(text, pos, words):
    with pytest.raises(InputError) as ei:
        parse_grammar(text, "g.bnf")
    msg = str(ei.value)
    assert msg.startswith(f"g.bnf:{pos[0]}:{pos[1]}:"), msg
    assert words in msg


def test_load_grammar_file(tmp_path):
    p = tmp_path / "x.bnf"
    p.write_text("<s> ::= a | b\n")
    assert isinstance(load_grammar(p), Grammar)
    with pytest.raises(InputError, match="cannot read"):
        load_grammar(tmp_path / "missing.bnf")


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.sampled_from(["<a>", "<b>", "<c>"]),
            st.lists(st.sampled_from(["<a>", "<b>", "<c>", "x", "y", "GE_RANGE:3"]), min_size=1, max_size=4),
        ),
        min_size=1,
        max_size=6,
    )
)
def test_rule_shaped_text_gives_grammar_or_input_error(rules):
    text = "\n".join(f"{lhs} ::= {' '.join(rhs)} | z" for lhs, rhs in rules)
    with contextlib.suppress(InputError):
        parse_grammar(text)
