"""`equigait ge ...`: map one genome, or run GE on a built-in benchmark problem."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Annotated, Any

import typer

from equigait import limits
from equigait.cli.checks import flag_errors, writable_dir
from equigait.cli.options import Generations, Population, Seed
from equigait.errors import InputError
from equigait.ge.checkpoint import CHECKPOINT_NAME

ge_app = typer.Typer(
    help="Grammatical Evolution (GEVA semantics): map genomes, run benchmark problems.", no_args_is_help=True
)


def _parse_genome(text: str) -> list[int]:
    parts = [p.strip() for p in text.split(",") if p.strip()]
    try:
        codons = [int(p) for p in parts]
    except ValueError as exc:
        raise InputError(f"--genome: expected comma-separated integers, got {text!r}") from exc
    if any(c < 0 for c in codons):
        raise InputError("--genome: codons must be >= 0")
    return codons


@ge_app.command("map")
def map_cmd(
    grammar: Annotated[Path, typer.Option("--grammar", help="BNF grammar file.")],
    genome: Annotated[str, typer.Option("--genome", help="Codons, comma-separated, e.g. 12,7,300.")],
    max_wraps: Annotated[
        int, typer.Option("--max-wraps", help="Extra passes over the genome (GEVA max_wraps).")
    ] = 3,
    consumption: Annotated[
        str, typer.Option("--consumption", help="geva (no codon for unit rules) or eager (PonyGE2).")
    ] = "geva",
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Map one genome with a grammar and print validity, phenotype, used codons, wraps and depth."""
    from equigait.ge import dialect_for, load_grammar, map_genome

    if consumption not in ("geva", "eager"):
        raise InputError(f"--consumption: expected geva or eager, got {consumption!r}")
    limits.check_count(max_wraps, 0, limits.MAX_WRAPS, field="--max-wraps")
    g = load_grammar(grammar, dialect=dialect_for(consumption))  # the reader of the same system
    r = map_genome(g, _parse_genome(genome), max_wraps=max_wraps, consumption=consumption)  # type: ignore[arg-type]
    out = dataclasses.asdict(r)
    if as_json:
        typer.echo(json.dumps(out))
    else:
        for k, v in out.items():
            typer.echo(f"{k}: {v}")


@ge_app.command("run")
def run_cmd(
    out: Annotated[
        Path, typer.Option("--out", help="Output directory: stats.csv, checkpoint.json, best.json.")
    ],
    grammar: Annotated[
        Path | None, typer.Option("--grammar", help="BNF grammar (default: the shipped one for the problem).")
    ] = None,
    params: Annotated[
        Path | None, typer.Option("--params", help="TOML of GEVA keys (default: shipped table1.toml).")
    ] = None,
    problem: Annotated[str, typer.Option("--problem", help="Benchmark problem: quartic.")] = "quartic",
    seed: Seed = 1,
    generations: Generations = None,
    population: Population = None,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume",
            hidden=True,
            help="Accepted for older scripts: a rerun resumes anyway; fails if --out holds no run.",
        ),
    ] = False,
    quiet: Annotated[bool, typer.Option("--quiet", help="No per-generation progress lines.")] = False,
) -> None:
    """Run GE on a benchmark problem, checkpointing every generation. Rerun the same command to resume
    a run that was stopped (like every long command); a different seed or parameters on the same
    --out is refused."""
    from equigait.ge import dialect_for, load_grammar, load_params
    from equigait.ge.problems import PROBLEMS, quartic_grammar_path, table1_params_path

    if problem not in PROBLEMS:
        raise InputError(f"--problem: expected one of {', '.join(PROBLEMS)}, got {problem!r}")
    if seed < 0:
        raise InputError("--seed: expected an integer >= 0")
    p = load_params(params or table1_params_path())
    overrides: dict[str, Any] = {}
    if generations is not None:
        overrides["generations"] = generations
    if population is not None:
        # as `optimise` does: Table 1's 7 elites shrink to fit a smaller population
        overrides["population_size"] = population
        overrides["elite_size"] = min(p.elite_size, population - 1)
    with flag_errors({"'generations'": "--generations", "'population_size'": "--population"}):
        p = dataclasses.replace(p, **overrides)
    g = load_grammar(grammar or quartic_grammar_path(), dialect=dialect_for(p.codon_consumption))
    from equigait.jobs import exclusive_dir

    if resume and not (out / CHECKPOINT_NAME).is_file():
        raise InputError(
            f"--resume: no {CHECKPOINT_NAME} to resume from; run without --resume to start a run there",
            source=str(out),
        )
    writable_dir(out)
    with exclusive_dir(out, "equigait ge run"):
        _run(g, p, seed, out, problem, quiet)


def _run(g: Any, p: Any, seed: int, out: Path, problem: str, quiet: bool) -> None:
    from equigait.ge import Engine, open_run
    from equigait.ge.problems import PROBLEMS

    eng, observers = open_run(g, p, seed, out, resume=True)

    def progress(_e: Engine, s: object) -> None:
        if not quiet:
            st = s  # GenerationStats
            best = getattr(st, "best", math.nan)
            typer.echo(
                f"gen {getattr(st, 'generation', '?'):>4}  best {best:.6g}  invalid {getattr(st, 'invalids', 0):>3}"
                f"  evals {getattr(st, 'evaluations', 0):>4}",
                err=True,
            )

    result = eng.run(PROBLEMS[problem], callbacks=[progress], observers=observers)
    typer.echo(
        json.dumps(
            {
                "best_fitness": result.best_fitness,
                "best_phenotype": result.best_phenotype,
                "generations": result.generations,
                "out": str(out),
            }
        )
    )


def register(app: typer.Typer) -> None:
    app.add_typer(ge_app, name="ge")
