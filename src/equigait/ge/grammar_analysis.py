"""Semantic checks and GEVA's rule fields (min depth, recursiveness) for parsed rules.

All passes are iterative (fixed points, explicit stacks) over small integer tables, so a hostile
grammar cannot exhaust the Python stack.

Two recursion flags per production:

* `Production.recursive`: the production can derive its own rule again (true recursion);
* `Production.geva_recursive`: GEVA's flag, the one its Full initialiser reads. GEVA's
  `ContextFreeGrammar.isRecursive`, run once per rule in file order, searches depth first (one
  visited set, never unwound) from the rule's productions for a way back to the rule, and marks
  recursive only the productions on the first path it finds: the first production (file order)
  of the rule that leads back to it, and the productions of the intermediate rules on that path.
  So a rule with two recursive productions (``<e> ::= <e> + <e> | ( <e> ) | x``) has only the
  first one marked, unless another rule's search happens to pass through the second.
"""

from __future__ import annotations

from equigait.errors import InputError
from equigait.ge.bnf import RawRule
from equigait.ge.grammar import Grammar, Production, Rule, Symbol

_INF = 1 << 60


def analyse(raw: list[RawRule], source: str) -> Grammar:
    names = {r.name: i for i, r in enumerate(raw)}
    # children[i][p] = rule indices of the NTs of production p of rule i
    children: list[list[list[int]]] = []
    has_t: list[list[bool]] = []
    for r in raw:
        rc, rt = [], []
        for alt in r.alternatives:
            ids = []
            for s in alt:
                if s.is_nt:
                    if s.text not in names:
                        raise InputError(
                            f"undefined non-terminal {s.text} (used in rule {r.name})",
                            source=f"{source}:{s.line}:{s.column}",
                        )
                    ids.append(names[s.text])
            rc.append(ids)
            rt.append(any(not s.is_nt for s in alt))
        children.append(rc)
        has_t.append(rt)

    n = len(raw)
    reach = [False] * n
    reach[0] = True
    todo = [0]
    while todo:
        i = todo.pop()
        for ids in children[i]:
            for j in ids:
                if not reach[j]:
                    reach[j] = True
                    todo.append(j)
    for i, ok in enumerate(reach):
        if not ok:
            r = raw[i]
            raise InputError(
                f"rule {r.name} is unreachable from the start rule {raw[0].name}",
                source=f"{source}:{r.line}:{r.column}",
            )

    # Least fixed point of: rule depth = min over productions of max(1 if terminal, child + 1).
    depth = [_INF] * n
    changed = True
    while changed:
        changed = False
        for i in range(n):
            best = depth[i]
            for ids, t in zip(children[i], has_t[i], strict=True):
                d = max([1 if t else 0] + [depth[j] + 1 for j in ids])
                if d < best:
                    best = d
            if best < depth[i]:
                depth[i] = best
                changed = True
    for i, d in enumerate(depth):
        if d >= _INF:
            r = raw[i]
            raise InputError(
                f"rule {r.name} can never finish: every alternative leads back into unfinished rules",
                source=f"{source}:{r.line}:{r.column}",
            )

    # reaches[i] = set of rules derivable from rule i in one or more steps.
    direct = [{j for ids in children[i] for j in ids} for i in range(n)]
    reaches: list[set[int]] = []
    for i in range(n):
        seen: set[int] = set()
        stack = list(direct[i])
        while stack:
            j = stack.pop()
            if j not in seen:
                seen.add(j)
                stack.extend(direct[j])
        reaches.append(seen)

    geva_marks = geva_recursive_marks(children)
    rules = []
    for i, r in enumerate(raw):
        prods = []
        for p, (alt, ids) in enumerate(zip(r.alternatives, children[i], strict=True)):
            syms = tuple(Symbol(s.text, s.is_nt) for s in alt)
            rec = any(j == i or i in reaches[j] for j in ids)
            pmin = max([0] + [depth[j] for j in ids])
            prods.append(Production(syms, pmin, rec, geva_recursive=(i, p) in geva_marks))
        rules.append(Rule(r.name, tuple(prods), depth[i], any(p.recursive for p in prods), r.line, r.column))
    return Grammar(tuple(rules), source)


def geva_recursive_marks(children: list[list[list[int]]]) -> set[tuple[int, int]]:
    """The (rule, production) pairs GEVA's `updateRuleFields` marks recursive.

    `children[i][p]`: the rule indices of the non-terminals of production p of rule i, in
    symbol order. A transcription of `ContextFreeGrammar.isRecursive` with an explicit stack:
    a frame is (rule whose productions are scanned, production, symbol); meeting a rule not yet
    visited adds it to the visited list and, if it is the rule under test, marks the production
    of every frame on the stack (the path back), else descends into it.
    """
    marks: set[tuple[int, int]] = set()
    for target in range(len(children)):
        visited: set[int] = set()
        stack = [[target, 0, 0]]
        while stack:
            frame = stack[-1]
            rule, p, k = frame
            if p >= len(children[rule]):
                stack.pop()  # isRecursive returns false for this rule's productions
                continue
            ids = children[rule][p]
            if k >= len(ids):
                frame[1], frame[2] = p + 1, 0
                continue
            frame[2] = k + 1
            j = ids[k]
            if j in visited:
                continue
            visited.add(j)
            if j == target:
                marks.update((f[0], f[1]) for f in stack)
                break
            stack.append([j, 0, 0])
    return marks
