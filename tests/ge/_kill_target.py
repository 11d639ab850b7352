"""Subprocess target for the SIGKILL/resume test: a GE run whose fitness is slow enough to kill."""

from __future__ import annotations

import dataclasses
import json
import sys
import time

from equigait.ge import load_params, parse_grammar, run_ge
from equigait.ge.problems import quartic_fitness, table1_params_path

GRAMMAR = (
    "<expr> ::= <expr> <op> <expr> | ( <expr> <op> <expr> ) | <var>\n<op> ::= + | - | * | /\n<var> ::= x\n"
)


CALLS = [0]


def slow_fitness(phenotypes):
    # With a delay, the fifth evaluation (generation 4) blocks for a long time, so a kill sent once
    # the checkpoint shows generation 3 lands mid-run however slowly the test process polls.
    delay = float(sys.argv[3])
    CALLS[0] += 1
    if delay > 0:
        time.sleep(delay if CALLS[0] < 5 else 120.0)
    return quartic_fitness(phenotypes)


if __name__ == "__main__":
    params = dataclasses.replace(load_params(table1_params_path()), generations=12, population_size=30)
    res = run_ge(
        parse_grammar(GRAMMAR), params, slow_fitness, seed=int(sys.argv[2]), out_dir=sys.argv[1], resume=True
    )
    print(json.dumps({"best": res.best_fitness, "phen": res.best_phenotype, "evals": res.total_evaluations}))
