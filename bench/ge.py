"""GE engine throughput: mappings per second and engine time per generation (fitness excluded).

Gait-sized grammar: 40 rules, numeric ranges of 50 values, genomes of ~100 codons, one core.
Mappings per second: the best of several passes over 20,000 genomes (lists), the fast mapper
(`map_genome`) and, as a baseline measured in the same run and interleaved with it, the plain
reference mapper (`map_genome_reference`); also `map_genomes` on numpy genomes (the engine's
path). Engine time: Table 1 settings (pop 75, 50 generations) with a trivial fitness; everything
but the fitness call (selection, variation, mapping, bookkeeping, stats, checkpoint + CSV writes).
Last line: ``mappings_per_s=<n> engine_ms_per_generation=<x>`` (n: `map_genome`, best pass).
"""

from __future__ import annotations

import tempfile
import time

import numpy as np

from equigait.ge import Engine, load_params, map_genome, map_genomes, parse_grammar
from equigait.ge.mapper import map_genome_reference
from equigait.ge.problems import table1_params_path

REPEATS = 5


def gait_grammar() -> str:
    joints = [f"<j{i}>" for i in range(12)]
    lines = ["<gait> ::= <sd> ; <cycle>", "<sd> ::= k= <k> ,b= <b>", "<cycle> ::= " + " ; ".join(joints)]
    for j in joints:
        lines.append(f"{j} ::= a= <amp> ,p= <phase> ,o= <off> <harm>")
    lines += [
        "<harm> ::= <w> | + <amp> * <phase> <harm>",
        "<w> ::= .",
    ]
    for i, name in enumerate(["amp", "phase", "off", "k", "b"]):
        lines.append(f"<{name}> ::= GE_RANGE:{0.5 + i}..{1.25 + i}/50")
    # unit rules and small choice rules so the grammar has ~40 rules like a generated one
    for i in range(19):
        lines.append(f"<pad{i}> ::= <amp> | <off>")
    lines[0] = lines[0] + " | " + " ".join(f"<pad{i}>" for i in range(19))
    return "\n".join(lines) + "\n"


def main() -> None:
    g = parse_grammar(gait_grammar(), "gait-bench")
    rng = np.random.default_rng(0)
    genomes = [rng.integers(0, 2**31 - 1, 100) for _ in range(20_000)]
    lists = [x.tolist() for x in genomes]
    used = [map_genome(g, x).used_codons for x in lists[:500]]

    def one_by_one(fn):
        def run():
            for x in lists:
                fn(g, x)

        return run

    passes = {
        "map_genome": one_by_one(map_genome),
        "map_genome_reference": one_by_one(map_genome_reference),
        "map_genomes(numpy)": lambda: map_genomes(g, genomes),
    }
    best = dict.fromkeys(passes, float("inf"))
    for _ in range(REPEATS):  # interleaved, so machine load hits every mapper alike
        for name, run in passes.items():
            t = time.perf_counter()
            run()
            best[name] = min(best[name], time.perf_counter() - t)
    rate = {name: len(lists) / s for name, s in best.items()}
    mps = rate["map_genome"]
    print(f"grammar rules={len(g.rules)} mean used codons={np.mean(used):.1f} mappings/s={mps:.0f}")
    for name, r in rate.items():
        print(
            f"  {name}: {r:.0f} mappings/s (best of {REPEATS}); x{r / rate['map_genome_reference']:.2f} vs reference"
        )

    params = load_params(table1_params_path())
    quartic = parse_grammar(
        "<expr> ::= <expr> <op> <expr> | ( <expr> <op> <expr> ) | <var>\n<op> ::= + | - | * | /\n<var> ::= x\n"
    )
    fit_time = 0.0

    def trivial(ph):
        nonlocal fit_time
        t0 = time.perf_counter()
        out = [float(len(p)) for p in ph]
        fit_time += time.perf_counter() - t0
        return out

    per = []
    for name, grammar in (("gait", g), ("quartic", quartic)):
        with tempfile.TemporaryDirectory() as d:
            fit_time = 0.0
            t = time.perf_counter()
            res = Engine(grammar, params, seed=1, out_dir=d).run(trivial)
            total = time.perf_counter() - t
        ms = (total - fit_time) * 1000 / (res.generations + 1)
        per.append(ms)
        print(f"engine {name}: {res.generations + 1} generations, {ms:.2f} ms/generation without fitness")
    print(f"mappings_per_s={mps:.0f} engine_ms_per_generation={per[0]:.2f}")


if __name__ == "__main__":
    main()
