"""The ``vigil`` command line.

Each subcommand lives in its own module under :mod:`vigil.commands` and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a callable taking the
parsed arguments and returning the exit code. Errors meant for the user are raised as
:class:`vigil.errors.UserError` and printed without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import re
import sys

from vigil import __version__, commands
from vigil.errors import UserError


class Parser(argparse.ArgumentParser):
    """argparse, except that a value starting with ``-`` followed by a number — a negative
    coordinate such as ``--goal -2,3,-60`` or ``--fov -20,35`` — is a value, not an option.
    (argparse's own rule accepts only a single negative number; no vigil option name starts
    with a digit, so the wider rule is unambiguous.) Subcommand parsers inherit it."""

    NEGATIVE_VALUE = re.compile(r"^-\.?\d[\d.eE+\-]*(,\s*[-+]?\.?\d[\d.eE+\-]*)*$")

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = self.NEGATIVE_VALUE


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="vigil",
        description="Visually-guided humanoid locomotion: plan, walk, track, servo.",
    )
    parser.add_argument("--version", action="version", version=f"vigil {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"vigil.commands.{info.name}")
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except UserError as err:
        print(f"vigil {args.command}: error: {err}", file=sys.stderr)
        return err.exit_code
    except OSError as err:
        print(f"vigil {args.command}: error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"vigil {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
