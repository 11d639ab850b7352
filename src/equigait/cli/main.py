"""The `equigait` command. Each sub-command lives in its own module of this package.

Errors a user caused (`InputError`) are printed on one line with exit code 2 and no traceback.
"""

from __future__ import annotations

import importlib
import sys

import typer

from equigait.errors import InputError

app = typer.Typer(
    name="equigait",
    help="Physics-based horses of any age, walked by spring-damper muscles, gaits evolved with GE.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)

# (module, attribute, kind): "app" attributes are typer sub-apps (command groups), "command"
# attributes are single commands registered under the module's COMMAND_NAME.
_COMMANDS: tuple[tuple[str, str], ...] = (
    ("equigait.cli.model_cmd", "register"),
    ("equigait.cli.gait_cmd", "register"),
    ("equigait.cli.simulate_cmd", "register"),
    ("equigait.cli.ge_cmd", "register"),
    ("equigait.cli.optimise_cmd", "register"),
    ("equigait.cli.calibrate_cmd", "register"),
    ("equigait.cli.experiment_cmd", "register"),
    ("equigait.cli.herd_cmd", "register"),
    ("equigait.cli.export_cmd", "register"),
    ("equigait.cli.demo_cmd", "register"),
)


def _register_all() -> None:
    # Every command module must import: one that fails is a broken install, and is reported as
    # such (the error names it) rather than leaving a command silently missing from the CLI.
    for module_name, attr in _COMMANDS:
        try:
            module = importlib.import_module(module_name)
        except ImportError as exc:
            raise ImportError(f"equigait: command module {module_name} failed to import: {exc}") from exc
        getattr(module, attr)(app)


_register_all()


def _click_exception_types() -> tuple[tuple[type[Exception], ...], tuple[type[Exception], ...]]:
    """(usage errors, other click errors): typer >= 0.20 vendors its own click, older ones use click."""
    usage: list[type[Exception]] = []
    other: list[type[Exception]] = []
    for mod_name in ("typer._click.exceptions", "click.exceptions"):
        try:
            mod = importlib.import_module(mod_name)
        except ImportError:
            continue
        usage.append(mod.UsageError)
        other.append(mod.ClickException)
    return tuple(usage), tuple(other)


_USAGE_ERRORS, _CLICK_ERRORS = _click_exception_types()


def main(argv: list[str] | None = None) -> int:
    try:
        result = app(args=argv, standalone_mode=False)
    except InputError as exc:
        print(f"equigait: error: {exc}", file=sys.stderr)
        return 2
    except _USAGE_ERRORS as exc:
        print(f"equigait: error: {exc.format_message()}", file=sys.stderr)  # type: ignore[attr-defined]
        return 2
    except _CLICK_ERRORS as exc:
        print(f"equigait: error: {exc.format_message()}", file=sys.stderr)  # type: ignore[attr-defined]
        return int(exc.exit_code)  # type: ignore[attr-defined]
    except KeyboardInterrupt:
        print("equigait: interrupted; run the same command again to resume", file=sys.stderr)
        return 130
    except Exception as exc:
        # typer.Exit / Abort (their classes differ between typer versions): honour the exit code.
        if type(exc).__name__ == "Exit":
            return int(getattr(exc, "exit_code", 0) or 0)
        if type(exc).__name__ == "Abort":
            print("equigait: aborted", file=sys.stderr)
            return 130
        raise
    # standalone_mode=False returns a command's exit code when it calls ctx.exit(n) / typer.Exit(n)
    return int(result) if isinstance(result, int) else 0


if __name__ == "__main__":
    sys.exit(main())
