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
    ("equigait.cli.experiment_cmd", "register"),
    ("equigait.cli.herd_cmd", "register"),
    ("equigait.cli.export_cmd", "register"),
    ("equigait.cli.demo_cmd", "register"),
)


def _register_all() -> None:
    for module_name, attr in _COMMANDS:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:
                continue  # that command is not built yet
            raise
        getattr(module, attr)(app)


_register_all()


def main(argv: list[str] | None = None) -> int:
    try:
        app(args=argv, standalone_mode=False)
    except InputError as exc:
        print(f"equigait: error: {exc}", file=sys.stderr)
        return 2
    except typer.Exit as exc:
        return int(exc.exit_code or 0)
    except typer.Abort:
        print("equigait: aborted", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("equigait: interrupted; run the same command again to resume", file=sys.stderr)
        return 130
    except Exception as exc:  # click usage errors come through here
        import click

        if isinstance(exc, click.exceptions.UsageError):
            print(f"equigait: error: {exc.format_message()}", file=sys.stderr)
            return 2
        if isinstance(exc, click.exceptions.ClickException):
            print(f"equigait: error: {exc.format_message()}", file=sys.stderr)
            return exc.exit_code
        raise
    return 0


if __name__ == "__main__":
    sys.exit(main())
