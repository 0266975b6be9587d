"""The `learn-hil` command line.

Each area of the tool owns one module here with a `register(app, bench)` function that adds its
commands (and its `learn-hil bench NAME` entry). Commands only parse and print: they import the
library lazily inside the command body so `learn-hil --help` never loads torch, cflib or rerun.
"""

from __future__ import annotations

import importlib
import sys

import typer

from learn_hil.errors import LearnHilError

# Area modules, in the order their commands appear in --help. A module that is not there yet
# is skipped so the CLI keeps working while the tool grows.
AREAS = (
    "mission", "plan", "sim", "fleet", "fly", "view", "replay", "analyze", "experiment",
    "policy", "firmware", "train", "control",
)


def build_app() -> typer.Typer:
    app = typer.Typer(
        name="learn-hil",
        help="Ground control and hardware-in-the-loop testbed for Crazyflie swarms flying LEARN.",
        no_args_is_help=True,
        pretty_exceptions_enable=False,
        add_completion=False,
    )
    bench = typer.Typer(help="Benchmarks: each prints ratios against a baseline measured in the same run.",
                        no_args_is_help=True)
    app.add_typer(bench, name="bench")
    for area in AREAS:
        try:
            module = importlib.import_module(f"learn_hil.cli.{area}")
        except ModuleNotFoundError as exc:
            if exc.name == f"learn_hil.cli.{area}":
                continue
            raise
        module.register(app, bench)
    return app


def main(argv: list[str] | None = None) -> None:
    """Entry point: user mistakes become one line on stderr and exit code 2."""
    app = build_app()
    try:
        code = app(args=argv, standalone_mode=False)
        # In non-standalone mode click returns the code of a typer.Exit instead of exiting.
        if isinstance(code, int) and code != 0:
            sys.exit(code)
    except LearnHilError as exc:
        print(f"learn-hil: error: {exc}", file=sys.stderr)
        sys.exit(exc.exit_code)
    except KeyboardInterrupt:
        print("learn-hil: interrupted", file=sys.stderr)
        sys.exit(130)
    except SystemExit:
        raise
    except typer.Abort:
        print("learn-hil: aborted", file=sys.stderr)
        sys.exit(130)
    except Exception as exc:  # usage errors (unknown option, bad value) arrive here in non-standalone mode
        # typer vendors its own click: match its ClickException, and the installed click's too
        if _is_click_exception(exc):
            exc.show()
            sys.exit(2)
        raise


def _is_click_exception(exc: Exception) -> bool:
    """A click usage error, from the installed click or the copy typer vendors (matched by name)."""
    return any(cls.__name__ == "ClickException" for cls in type(exc).__mro__) and hasattr(exc, "show")
