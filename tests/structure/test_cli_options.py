"""Shared CLI options: one spelling per concept in every command's --help; old spellings still read."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
import typer

from equigait.cli import options
from equigait.cli.main import app, main
from equigait.cli.options import SHARED_NAMES

OLD = {"--breed", "--sweep-steps", "--budget"}  # hidden aliases: accepted, never shown


def _commands() -> dict[str, object]:
    group = typer.main.get_command(app)
    out: dict[str, object] = {}

    def walk(cmd: object, path: str) -> None:
        subs = getattr(cmd, "commands", None)
        if subs:
            for name, sub in subs.items():
                walk(sub, f"{path} {name}".strip())
        else:
            out[path] = cmd

    walk(group, "")
    return out


def test_every_command_shows_one_spelling_per_concept() -> None:
    seen: dict[str, set[str]] = {}
    for name, cmd in _commands().items():
        for p in cmd.params:  # type: ignore[attr-defined]
            for opt in getattr(p, "opts", []):
                if not getattr(p, "hidden", False):
                    assert opt not in OLD, f"{name} shows the old spelling {opt}"
                    seen.setdefault(opt, set()).add(name)
    # the shared concepts are spelled one way wherever they appear
    for opt in ("--executor", "--workers", "--address", "--cycles", "--growth", "--sweep", "--generations"):
        assert len(seen[opt]) >= 2, opt
    assert {"optimise", "herd", "experiment paper"} <= seen["--executor"]
    assert {"optimise", "herd", "model"} <= seen["--growth"] and "experiment paper" in seen["--sweep"]


def test_old_spellings_are_read_and_clash_with_the_new(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    breed = tmp_path / "missing.toml"
    assert main(["model", "--age", "300", "--breed", str(breed)]) == 2  # the old --breed (base model)
    assert "missing.toml" in capsys.readouterr().err
    assert main(["model", "--age", "300", "--base-model", str(breed), "--breed", str(breed)]) == 2
    assert "old spelling of --base-model" in capsys.readouterr().err
    herd = ["herd", "--out", str(tmp_path / "h"), "--count", "1"]
    assert main([*herd, "--budget", "2x4", "--generations", "2"]) == 2
    assert "old spelling of --generations/--population" in capsys.readouterr().err
    assert main([*herd, "--generations", "0"]) == 2
    assert "--generations: must be >= 1" in capsys.readouterr().err
    assert main(["experiment", "paper", "--out", str(tmp_path / "e"), "--sweep", "8,1"]) == 2
    assert "--sweep: expected KxB with both >= 2" in capsys.readouterr().err
    assert main(["simulate", "--age", "abc"]) == 2
    assert "--age: age must be a number of days" in capsys.readouterr().err


def _declared_names(source: str) -> set[str]:
    """The option names a module declares itself: string arguments of its `typer.Option(...)` calls."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Call):
            f = node.func
            if (isinstance(f, ast.Attribute) and f.attr == "Option") or (
                isinstance(f, ast.Name) and f.id == "Option"
            ):
                names |= {
                    a.value for a in node.args if isinstance(a, ast.Constant) and isinstance(a.value, str)
                }
    return names


def test_no_command_spells_a_shared_option_itself() -> None:
    # A shared concept is declared once, in options.py (its type, or its factory where a command words
    # the help its own way), so its spelling and parsing cannot drift apart between commands.
    cli = Path(options.__file__).parent
    # the check sees a declaration, and options.py makes one factory per shared name
    assert _declared_names('x: Annotated[int, typer.Option("--seed", help="h")] = 1') == {"--seed"}
    factories = [
        n.args[0].value  # type: ignore[attr-defined]
        for n in ast.walk(ast.parse(Path(options.__file__).read_text()))
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "_shared"
    ]
    assert sorted(factories) == sorted(SHARED_NAMES)
    for path in sorted(cli.glob("*.py")):
        if path.name != "options.py":
            own = _declared_names(path.read_text()) & set(SHARED_NAMES)
            assert not own, f"{path.name} declares {sorted(own)}: use cli/options.py's"
    # and every command's help still shows them where they were
    helps = {
        name: {o for p in getattr(cmd, "params", []) for o in getattr(p, "opts", [])}
        for name, cmd in _commands().items()
    }
    assert {
        "--generations",
        "--population",
        "--cycles",
        "--seed",
        "--executor",
        "--workers",
        "--address",
    } <= helps["experiment paper"]
    assert {"--generations", "--population", "--cycles"} <= helps["experiment estimate"]
    assert {"--generations", "--population", "--seed"} <= helps["herd"] and "--age" in helps["model"]
