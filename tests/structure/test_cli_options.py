"""Shared CLI options: one spelling per concept in every command's --help; old spellings still read."""

from __future__ import annotations

from pathlib import Path

import pytest
import typer

from equigait.cli.main import app, main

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
