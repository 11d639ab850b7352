"""Every command's --help shows its bracketed text: typer renders help through rich, whose markup
eats an unescaped `[gait]` or `[joints.<name>]` silently (the help said "(, ; every key ...")."""

from __future__ import annotations

import re
from collections.abc import Iterator

import click
import typer.main
from typer.testing import CliRunner

from equigait.cli.main import app

_BRACKETED = re.compile(r"\\?\[[^\]\s]+\]")


def _commands(cmd: click.Command, path: list[str]) -> Iterator[tuple[list[str], click.Command]]:
    yield path, cmd
    for name, sub in getattr(cmd, "commands", {}).items():
        yield from _commands(sub, [*path, name])


def test_bracketed_help_text_survives_rendering() -> None:
    root = typer.main.get_command(app)
    runner = CliRunner()
    checked = 0
    for path, cmd in _commands(root, []):
        wanted = [
            m.removeprefix("\\")
            for text in [cmd.help or "", *(getattr(p, "help", None) or "" for p in cmd.params)]
            for m in _BRACKETED.findall(text)
        ]
        if not wanted:
            continue
        out = runner.invoke(app, [*path, "--help"], env={"COLUMNS": "400", "NO_COLOR": "1"})
        assert out.exit_code == 0, out.output
        # rich wraps and pads the panel; compare with all whitespace removed
        flat = re.sub(r"[\s│]+", "", out.output)
        for token in wanted:
            assert re.sub(r"\s+", "", token) in flat, f"equigait {' '.join(path)} --help lost {token!r}"
            checked += 1
    assert checked >= 5  # the help texts above hold at least these: [joints.<name>], [gait], [sd], [mjx]
