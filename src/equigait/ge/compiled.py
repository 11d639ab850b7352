"""A grammar precompiled into integer tables for the mappers (built once per grammar).

Rules are numbered by their position in the grammar. A "leaf" rule is one whose every
production is terminals only (numeric ranges, operator sets).

* `leaf` / `plans` drive the plain reference mapper (`mapper.map_genome_reference`): each
  production of a non-leaf rule is a plan, executed left to right: terminal strings are written,
  leaf rules are expanded in place, and at the first non-leaf non-terminal the rest of the
  production is pushed (reversed) and the mapper descends.
* `fast[min_choices]` drive the fast mapper (`mapper.map_genome`): productions flattened through
  single-production rules, one table set per codon-consumption mode (see `flatten`).
"""

from __future__ import annotations

from dataclasses import dataclass

from equigait.ge.flatten import FlatPlans, flatten_grammar
from equigait.ge.grammar import Grammar

# Plan step kinds.
TERMINAL = 0  # (TERMINAL, text, None)
LEAF = 1  # (LEAF, n_choices, tuple of strings)
DESCEND = 2  # (DESCEND, rule index, reversed rest: tuple of str | int)

Step = tuple[int, object, object]


@dataclass(frozen=True)
class CompiledGrammar:
    n_choices: tuple[int, ...]
    # leaf[i]: the production strings of a leaf rule, else None
    leaf: tuple[tuple[str, ...] | None, ...]
    # plans[i][c]: the steps of production c of a non-leaf rule, else None
    plans: tuple[tuple[tuple[Step, ...], ...] | None, ...]
    # fast[min_choices]: fast[1] for GEVA codon consumption, fast[0] for eager
    fast: tuple[FlatPlans, FlatPlans]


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


_CACHE_ATTR = "_equigait_compiled"


def compiled_of(g: Grammar) -> CompiledGrammar:
    """The tables of `g`, built on first use and kept on the grammar object.

    Kept in the instance's ``__dict__`` (the way `functools.cached_property` stores its value)
    rather than as a property of `Grammar`, so the data model does not import its compiler;
    a dict keyed by grammar would hash every rule on each lookup.
    """
    cg: CompiledGrammar | None = g.__dict__.get(_CACHE_ATTR)
    if cg is None:
        cg = compile_grammar(g)
        object.__setattr__(g, _CACHE_ATTR, cg)  # frozen dataclass: bypass its __setattr__
    return cg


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
    fast = (flatten_grammar(g, leaves, 0), flatten_grammar(g, leaves, 1))
    return CompiledGrammar(n_choices, leaves, tuple(plans), fast)
