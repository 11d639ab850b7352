"""Classic benchmark (quartic symbolic regression), the safe expression evaluator, the CLI."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from equigait.cli.main import main
from equigait.errors import InputError
from equigait.ge import Engine, load_grammar, load_params
from equigait.ge.expr import evaluate_expression
from equigait.ge.problems import SOLVED_ERROR, quartic_fitness, quartic_grammar_path, table1_params_path


def test_expression_evaluator_is_exact_and_safe():
    x = np.linspace(-1, 1, 5)
    assert np.allclose(evaluate_expression("x*x*x*x+x*x*x+(x*x+x)", {"x": x}), x**4 + x**3 + x**2 + x)
    assert np.allclose(evaluate_expression("-(x-1.0)/2*3", {"x": x}), -(x - 1.0) / 2 * 3)
    assert evaluate_expression("x/(x-x)", {"x": x}).tolist() == [1.0] * 5  # protected division
    for bad in ["__import__('os')", "x**2", "x+", "(x", "x)", "y"]:
        with pytest.raises(InputError):
            evaluate_expression(bad, {"x": x})
    assert quartic_fitness(["x*x*x*x+x*x*x+x*x+x"])[0] < SOLVED_ERROR


def test_quartic_mostly_solved_with_table1_like_settings():
    """Table 1 with GEVA's variable crossover point; 10 of the 30 seeds of bench/ge_quartic.py."""
    g = load_grammar(quartic_grammar_path())
    p = dataclasses.replace(
        load_params(table1_params_path()),
        fixed_point_crossover=False,
        stop_when_solved=True,
        solved_fitness=SOLVED_ERROR,
    )
    solved = sum(Engine(g, p, seed=s).run(quartic_fitness).best_fitness < SOLVED_ERROR for s in range(10))
    assert solved >= 6


def test_cli_map_json(tmp_path, capsys):
    g = tmp_path / "g.bnf"
    g.write_text("<e> ::= <e> <op> <e> | <v>\n<op> ::= + | *\n<v> ::= x | 1\n")
    assert main(["ge", "map", "--grammar", str(g), "--genome", "2,5,3,4,7", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == {"valid": True, "phenotype": "1+x", "used_codons": 6, "wraps": 1, "depth": 3}
    assert (
        main(["ge", "map", "--grammar", str(g), "--genome", "2,5,3,4,7", "--max-wraps", "0", "--json"]) == 0
    )
    assert json.loads(capsys.readouterr().out)["valid"] is False
    g2 = tmp_path / "g2.bnf"
    g2.write_text("<s> ::= <t>\n<t> ::= <u> | y\n<u> ::= z\n")
    assert (
        main(["ge", "map", "--grammar", str(g2), "--genome", "0,1", "--consumption", "eager", "--json"]) == 0
    )
    assert json.loads(capsys.readouterr().out)["phenotype"] == "y"


def test_cli_errors_are_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.bnf"
    bad.write_text("<a> ::= <b>\n")
    assert main(["ge", "map", "--grammar", str(bad), "--genome", "1"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:1:9" in err and len(err.strip().splitlines()) == 1
    assert main(["ge", "map", "--grammar", str(bad), "--genome", "1,x"]) == 2


def test_cli_run_and_resume(tmp_path, capsys):
    out = tmp_path / "run"
    args = [
        "ge",
        "run",
        "--problem",
        "quartic",
        "--seed",
        "1",
        "--out",
        str(out),
        "--generations",
        "3",
        "--population",
        "20",
        "--quiet",
    ]
    assert main(args) == 0
    first = json.loads(capsys.readouterr().out)
    assert (out / "stats.csv").read_text().count("\n") == 5 and (out / "checkpoint.json").exists()
    assert main(args) == 0  # a rerun of the finished run resumes it: nothing left to do
    assert json.loads(capsys.readouterr().out) == first
    assert main([*args, "--resume"]) == 0  # the old spelling is still accepted
    assert json.loads(capsys.readouterr().out) == first
    assert main([*args, "--seed", "2"]) == 2  # another run on the same folder is refused
    assert "different seed or parameters" in capsys.readouterr().err
    empty = [str(tmp_path / "empty") if a == str(out) else a for a in args]
    assert main([*empty, "--resume"]) == 2
    assert "to resume from" in capsys.readouterr().err
