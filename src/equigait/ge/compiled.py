"""A grammar precompiled into flat tables for the mappers.

Rules are numbered by their position in the grammar. A "leaf" rule is one whose every
production is terminals only (numeric ranges, operator sets).

Two table sets are built:

* `leaf` / `plans`, run by the plain reference mapper (`mapper.map_genome_reference`): each
  production of a non-leaf rule is a plan, executed left to right: terminal strings are written,
  leaf rules are expanded in place, and at the first non-leaf non-terminal the rest of the
  production is pushed (reversed) and the mapper descends.
* `fast[mode]`, run by the fast mapper, one per codon-consumption mode (index = the number of
  productions a rule needs before it reads a codon: 1 for GEVA, 0 for eager). Here every
  production is flattened as far as the codon-reading semantics allow: leaf rules become
  "reads", and rules with one production that read no codon in that mode are inlined (their
  symbols spliced into the parent, with their level offsets kept for the depth). What is left
  are "choice points" (non-leaf rules that pick a production). A production becomes a list of
  `Unit`s, each a run of reads and terminal text followed by at most one choice point.

A unit's reads are a tuple of moduli and a tuple of string tables; the terminal text written
before a read is already glued onto every entry of its table, so running a unit is
``out.extend(map(getitem, tables, map(mod, codons, moduli)))`` plus its tail text (very large
tables are not glued, to bound memory: the text before one ends a unit instead).

Wrap checks (GEVA checks the end of the genome before every non-terminal expansion): between
two codon reads the check is idempotent for a non-empty genome (after a wrap, reading position
and end differ by the genome length), so a unit only records `need`, one more than the largest
number of its reads that precede a check. If ``used + need <= limit`` no check in the unit can
fire and the unit runs without any; otherwise the mapper runs it read by read.
"""

from __future__ import annotations

from dataclasses import dataclass

from equigait.ge.grammar import Grammar

# Plan step kinds (reference mapper).
TERMINAL = 0  # (TERMINAL, text, None)
LEAF = 1  # (LEAF, n_choices, tuple of strings)
DESCEND = 2  # (DESCEND, rule index, reversed rest: tuple of str | int)

Step = tuple[int, object, object]

# Fast plans. Unit: (need, reads, tail, cp_rule, cp_offset): reads are (strings, modulus) pairs;
# cp_rule -1 = none; cp_offset is the choice point's level relative to the production's rule.
Read = tuple[tuple[str, ...], int]
Unit = tuple[int, tuple[Read, ...], str, int, int]
# FastProduction: (height, reversed later units, first unit...) flattened: height is the deepest
# level offset the production's own (inlined) nodes reach.
FastProduction = tuple[
    int, tuple[Unit, ...], int, tuple[int, ...], tuple[tuple[str, ...], ...], str, int, int
]

# Tables larger than this are shared with the rule instead of copied with the text before them.
GLUE_MAX = 4096
# A single-production rule whose inlined form would exceed this many nodes stays a choice point.
INLINE_MAX = 4096


@dataclass(frozen=True)
class FastPlans:
    """Flattened tables for one codon-consumption mode (see the module docstring)."""

    min_choices: int  # a rule reads a codon when it has more productions than this
    n_choices: tuple[int, ...]
    # productions[i][c]: production c of rule i, flattened
    productions: tuple[tuple[FastProduction, ...], ...]


@dataclass(frozen=True)
class CompiledGrammar:
    n_choices: tuple[int, ...]
    # leaf[i]: the production strings of a leaf rule, else None
    leaf: tuple[tuple[str, ...] | None, ...]
    # plans[i][c]: the steps of production c of a non-leaf rule, else None
    plans: tuple[tuple[tuple[Step, ...], ...] | None, ...]
    # fast[min_choices]: fast[1] for GEVA consumption, fast[0] for eager
    fast: tuple[FastPlans, FastPlans]


def _merge_terminals(items: list[str | int]) -> list[str | int]:
    out: list[str | int] = []
    for x in items:
        if isinstance(x, str):
            if not x:
                continue
            if out and isinstance(out[-1], str):
                out[-1] = out[-1] + x
                continue
        out.append(x)
    return out


def compile_grammar(g: Grammar) -> CompiledGrammar:
    idx = g.index
    n_choices = tuple(len(r.productions) for r in g.rules)
    leaf: list[tuple[str, ...] | None] = []
    for r in g.rules:
        if all(not s.is_nt for p in r.productions for s in p.symbols):
            leaf.append(tuple(p.text for p in r.productions))
        else:
            leaf.append(None)
    plans: list[tuple[tuple[Step, ...], ...] | None] = []
    for r in g.rules:
        if leaf[idx[r.name]] is not None:
            plans.append(None)
            continue
        rplans = []
        for p in r.productions:
            items: list[str | int] = [idx[s.text] if s.is_nt else s.text for s in p.symbols]
            steps: list[Step] = []
            for j, x in enumerate(items):
                if isinstance(x, str):
                    if x:
                        if steps and steps[-1][0] == TERMINAL:
                            steps[-1] = (TERMINAL, str(steps[-1][1]) + x, None)
                        else:
                            steps.append((TERMINAL, x, None))
                elif leaf[x] is not None:
                    steps.append((LEAF, n_choices[x], leaf[x]))
                else:
                    rest = _merge_terminals(items[j + 1 :])
                    steps.append((DESCEND, x, tuple(reversed(rest))))
                    break
            rplans.append(tuple(steps))
        plans.append(tuple(rplans))
    leaves = tuple(leaf)
    fast = (_fast_plans(g, leaves, 0), _fast_plans(g, leaves, 1))
    return CompiledGrammar(n_choices, leaves, tuple(plans), fast)


# ------------------------------------------------------------------------------- fast plans
# Flattened node events, offsets relative to the rule whose production holds them:
# ("t", off, text) terminal; ("c", off, None) wrap check only (a rule that reads no codon);
# ("r", off, (k, strings)) a codon read choosing one of `strings`; ("p", off, rule) choice point.
Event = tuple[str, int, object]


def _fast_plans(g: Grammar, leaf: tuple[tuple[str, ...] | None, ...], min_choices: int) -> FastPlans:
    idx = g.index
    n_choices = tuple(len(r.productions) for r in g.rules)
    n = len(g.rules)
    inlinable = [leaf[i] is None and n_choices[i] == 1 for i in range(n)]
    inlined: list[list[Event] | None] = [None] * n

    def events_of(symbols: object, off: int) -> list[Event]:
        """The flattened events of a symbol sequence whose symbols sit at level offset `off`."""
        ev: list[Event] = []
        for s in symbols:  # type: ignore[attr-defined]
            if not s.is_nt:
                ev.append(("t", off, s.text))
                continue
            j = idx[s.text]
            strings = leaf[j]
            if strings is not None:
                if n_choices[j] > min_choices:
                    ev.append(("r", off, (n_choices[j], strings)))
                else:
                    ev.append(("c", off, None))
                    ev.append(("t", off + 1, strings[0]))
            elif inlinable[j] and inlined[j] is not None:
                ev.append(("r", off, (1, ("",))) if min_choices == 0 else ("c", off, None))
                ev.extend((kind, o + off, a) for kind, o, a in inlined[j])  # type: ignore[union-attr]
            else:
                ev.append(("p", off, j))
        return ev

    # Inline single-production rules children first (an explicit stack: no recursion limit).
    # Chains of such rules are acyclic (a cycle could never finish, which the grammar rejects);
    # a rule met again while in progress simply stays a choice point.
    state = [0] * n  # 0 new, 1 in progress, 2 done
    for root in range(n):
        if not inlinable[root] or state[root]:
            continue
        todo = [root]
        while todo:
            i = todo[-1]
            if state[i] == 0:
                state[i] = 1
                for s in g.rules[i].productions[0].symbols:
                    j = idx[s.text] if s.is_nt else -1
                    if j >= 0 and inlinable[j] and state[j] == 0:
                        todo.append(j)
                continue
            todo.pop()
            if state[i] == 2:
                continue
            ev = events_of(g.rules[i].productions[0].symbols, 1)
            state[i] = 2
            if len(ev) <= INLINE_MAX:
                inlined[i] = ev
            else:
                inlinable[i] = False

    productions = tuple(tuple(_production(events_of(p.symbols, 1)) for p in r.productions) for r in g.rules)
    return FastPlans(min_choices, n_choices, productions)


def _production(events: list[Event]) -> FastProduction:
    units: list[Unit] = []
    need = 0
    reads: list[Read] = []
    text = ""
    height = 0

    def close(rule: int, off: int) -> None:
        nonlocal need, text
        if need or reads or text or rule >= 0:
            units.append((need, tuple(reads), text, rule, off))
        need, text = 0, ""
        reads.clear()

    for kind, off, a in events:
        if kind == "t":
            text += a  # type: ignore[operator]
            height = max(height, off)
        elif kind == "c":
            need = max(need, len(reads) + 1)
            height = max(height, off)
        elif kind == "r":
            k, strings = a  # type: ignore[misc]
            if text and len(strings) > GLUE_MAX:
                close(-1, 0)
            need = max(need, len(reads) + 1)
            reads.append((tuple(text + s for s in strings) if text else strings, k))
            text = ""
            height = max(height, off + 1)
        else:
            height = max(height, off)
            close(a, off)  # type: ignore[arg-type]
    close(-1, 0)
    if not units:  # cannot happen (productions are never empty), kept for a total function
        units.append((0, (), "", -1, 0))
    first = units[0]
    return (height, tuple(reversed(units[1:])), *first)
