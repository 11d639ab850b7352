"""Context-free grammars for GE: the data model (built by `grammar_reader.parse_grammar`).

A `Grammar` is immutable and fully checked when it exists: every non-terminal is defined, every
rule is reachable from the start rule (the first rule in the file), every rule has a terminating
derivation, and each rule carries GEVA's analysis fields (minimum depth, recursiveness).

Depth convention (GEVA's, `ContextFreeGrammar.updateRuleFields`): the root non-terminal of a
derivation tree sits at level 0 and each child one level below its parent. `Rule.min_depth` is
the height of the shallowest complete tree rooted at that rule: a rule with an all-terminal
production has min_depth 1. `Production.min_depth` is GEVA's production field used by the
initialiser: the largest `min_depth` among the production's non-terminals (0 if it has none), so
a production fits at level L under `max_depth` when ``L + production.min_depth <= max_depth``;
non-terminals then sit at levels <= max_depth and terminals at levels <= max_depth + 1. GEVA
computes these numbers with a visited-set recursion that can overestimate them for some
recursive grammars; here they are the exact least fixed point, which agrees with GEVA wherever
GEVA's is right.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property


@dataclass(frozen=True)
class Symbol:
    """One grammar symbol: a non-terminal such as ``<expr>`` (brackets kept) or a terminal."""

    text: str
    is_nt: bool


@dataclass(frozen=True)
class Production:
    """One alternative of a rule."""

    symbols: tuple[Symbol, ...]
    min_depth: int
    recursive: bool  # the production can derive its own rule again
    geva_recursive: bool = False  # GEVA's flag for its Full initialiser (see grammar_analysis)

    @property
    def text(self) -> str:
        """The symbols concatenated as the mapper would write them (non-terminals unexpanded)."""
        return "".join(s.text for s in self.symbols)


@dataclass(frozen=True)
class Rule:
    """A non-terminal with its alternatives, in file order (codon % len(productions) picks one)."""

    name: str
    productions: tuple[Production, ...]
    min_depth: int
    recursive: bool
    line: int
    column: int


@dataclass(frozen=True)
class Grammar:
    """A checked context-free grammar; `rules[0]` is the start rule."""

    rules: tuple[Rule, ...]
    source: str

    @property
    def start(self) -> Rule:
        return self.rules[0]

    @cached_property
    def index(self) -> dict[str, int]:
        """Rule name -> position in `rules`."""
        return {r.name: i for i, r in enumerate(self.rules)}

    def rule(self, name: str) -> Rule:
        return self.rules[self.index[name]]
