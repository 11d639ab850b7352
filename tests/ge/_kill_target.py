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


def slow_fitness(phenotypes):
    time.sleep(float(sys.argv[3]))
    return quartic_fitness(phenotypes)


def stall_after_generation_3(engine, stats):
    # The checkpoint of generation 3 is on disk when callbacks run: stalling here makes a kill sent
    # once the test sees it land mid-run, however slowly the test process polls.
    if float(sys.argv[3]) > 0 and stats.generation == 3:
        time.sleep(120.0)


if __name__ == "__main__":
    params = dataclasses.replace(load_params(table1_params_path()), generations=12, population_size=30)
    res = run_ge(
        parse_grammar(GRAMMAR),
        params,
        slow_fitness,
        seed=int(sys.argv[2]),
        out_dir=sys.argv[1],
        resume=True,
        callbacks=[stall_after_generation_3],
    )
    print(json.dumps({"best": res.best_fitness, "phen": res.best_phenotype, "evals": res.total_evaluations}))
