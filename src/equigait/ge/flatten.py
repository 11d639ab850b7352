"""Flattened production tables for the fast mapper (`mapper.map_genome`).

One table set per codon-consumption mode; ``min_choices`` is the number of productions a rule
must exceed to read a codon (1 for GEVA, 0 for eager). Every production is flattened as far as
the reading semantics allow:

* a leaf rule (all productions terminals only: numeric ranges, operator sets) becomes a "read":
  one codon picks one of its strings (or, when it reads no codon, its one string is written);
* a rule with a single production is inlined: its symbols are spliced into the parent, keeping
  their level offsets for the depth, and its wrap check (and, eager, its codon read) is kept;
* what is left are choice points: non-leaf rules that pick a production.

A production becomes a list of units, each a run of reads and terminal text followed by at most
one choice point: ``(need, height, reads, levels, tail, cp_rule, cp_offset)``. ``reads`` are
``(strings, k)`` pairs (write ``strings[codon % k]``), the terminal text before a read already
glued onto every string of its table (tables larger than `GLUE_MAX` are shared instead, and the
text before one ends a unit); ``tail`` is the text after the last read; ``cp_rule`` is -1 when
there is no choice point, and ``cp_offset`` its level relative to the production's rule.

Wrap checks (GEVA checks the end of the genome before every non-terminal expansion): with no read
between them two checks are one, for a non-empty genome (after a wrap the reading position is a
genome length away from the end), so a unit keeps only ``need``, one more than the largest
number of its reads that come before a check (0: no check). When ``used + need <= limit`` none
of its checks can fire and the mapper skips them all; otherwise it runs the unit read by read.

Depth (the reference mapper's: each rule that passes its check reaches its level + 1):
``levels[r]`` is the deepest such level offset among the checks made after r reads of the unit,
``height`` the deepest of all; choice points count their own when they are expanded.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from equigait.ge.grammar import Grammar, Symbol

Read = tuple[tuple[str, ...], int]
Unit = tuple[int, int, tuple[Read, ...], tuple[int, ...], str, int, int]
# (later units reversed, *first unit)
FlatProduction = tuple[tuple[Unit, ...], int, int, tuple[Read, ...], tuple[int, ...], str, int, int]

# Tables larger than this are shared with the rule instead of copied with the text before them.
GLUE_MAX = 4096
# A single-production rule whose inlined form would exceed this many nodes stays a choice point.
INLINE_MAX = 4096


@dataclass(frozen=True)
class FlatPlans:
    """The flattened productions of a grammar for one codon-consumption mode."""

    min_choices: int  # a rule reads a codon when it has more productions than this
    n_choices: tuple[int, ...]
    productions: tuple[tuple[FlatProduction, ...], ...]  # [rule][choice]; () for leaf rules


# Flattened nodes; `off` is the node's level relative to the rule whose production holds it.
@dataclass(frozen=True)
class _Text:
    off: int
    text: str


@dataclass(frozen=True)
class _Check:  # a rule that reads no codon: only the end-of-genome check
    off: int


@dataclass(frozen=True)
class _Read:  # a leaf rule that reads a codon (the strings sit one level below)
    off: int
    k: int
    strings: tuple[str, ...]


@dataclass(frozen=True)
class _Choice:
    off: int
    rule: int


_Node = _Text | _Check | _Read | _Choice


def flatten_grammar(g: Grammar, leaf: tuple[tuple[str, ...] | None, ...], min_choices: int) -> FlatPlans:
    """`leaf[i]`: the production strings of rule i if it is a leaf rule, else None."""
    idx = g.index
    n_choices = tuple(len(r.productions) for r in g.rules)
    n = len(g.rules)
    inlined: list[list[_Node] | None] = [None] * n

    def nodes_of(symbols: tuple[Symbol, ...]) -> list[_Node]:
        """The flattened nodes of a production's symbols (which sit at offset 1)."""
        out: list[_Node] = []
        for s in symbols:
            if not s.is_nt:
                out.append(_Text(1, s.text))
                continue
            j = idx[s.text]
            strings = leaf[j]
            sub = inlined[j]
            if strings is not None:
                if n_choices[j] > min_choices:
                    out.append(_Read(1, n_choices[j], strings))
                else:
                    out += [_Check(1), _Text(2, strings[0])]
            elif sub is not None:
                out.append(_Read(1, 1, ("",)) if min_choices == 0 else _Check(1))
                out += [replace(x, off=x.off + 1) for x in sub]
            else:
                out.append(_Choice(1, j))
        return out

    # Inline single-production rules children first, with an explicit stack (no recursion
    # limit). Chains of them are acyclic (a cycle could never finish, which the grammar
    # rejects); a rule met again while in progress would simply stay a choice point.
    single = [leaf[i] is None and n_choices[i] == 1 for i in range(n)]
    state = [0] * n  # 0 new, 1 in progress, 2 done
    for root in range(n):
        if not single[root] or state[root]:
            continue
        todo = [root]
        while todo:
            i = todo[-1]
            if state[i] == 0:
                state[i] = 1
                for s in g.rules[i].productions[0].symbols:
                    j = idx[s.text] if s.is_nt else -1
                    if j >= 0 and single[j] and state[j] == 0:
                        todo.append(j)
                continue
            todo.pop()
            if state[i] == 1:
                nodes = nodes_of(g.rules[i].productions[0].symbols)
                inlined[i] = nodes if len(nodes) <= INLINE_MAX else None
                state[i] = 2

    # Leaf rules are never choice points, except as the start rule.
    productions = tuple(
        tuple(_production(nodes_of(p.symbols)) for p in r.productions) if i == 0 or leaf[i] is None else ()
        for i, r in enumerate(g.rules)
    )
    return FlatPlans(min_choices, n_choices, productions)


def _production(nodes: list[_Node]) -> FlatProduction:
    units: list[Unit] = []
    reads: list[Read] = []
    levels: list[int] = []  # per check position (number of reads before the check)
    text = ""

    def check(depth: int) -> None:
        if len(levels) == len(reads):
            levels.append(depth)
        else:  # a check after as many reads as the last one: the same check
            levels[-1] = max(levels[-1], depth)

    def close(rule: int, off: int) -> None:
        nonlocal text
        if levels or reads or text or rule >= 0:
            units.append((len(levels), max(levels, default=0), tuple(reads), tuple(levels), text, rule, off))
        text = ""
        reads.clear()
        levels.clear()

    for x in nodes:
        match x:
            case _Text():
                text += x.text
            case _Check():
                check(x.off + 1)
            case _Read():
                if text and len(x.strings) > GLUE_MAX:
                    close(-1, 0)
                check(x.off + 1)
                reads.append((tuple(text + s for s in x.strings) if text else x.strings, x.k))
                text = ""
            case _Choice():
                close(x.rule, x.off)
    close(-1, 0)
    first = units[0] if units else (0, 0, (), (), "", -1, 0)  # a production of "" only
    return (tuple(reversed(units[1:])), *first)
