"""Subcommands that later issues will implement; they say so and exit 2."""

from __future__ import annotations

import sys

PENDING = {
    "simulate": "closed-loop walk with visual servoing in MuJoCo",
}


def _not_yet(args) -> int:
    print(f"vigil {args.command}: not implemented yet", file=sys.stderr)
    return 2


def register(sub) -> None:
    for name, help_text in PENDING.items():
        p = sub.add_parser(name, help=f"{help_text} [not implemented yet]")
        p.add_argument("rest", nargs="*", help="arguments (ignored until implemented)")
        p.set_defaults(func=_not_yet)
