"""``vigil check-scene FILE...``: validate scene files."""

from __future__ import annotations

import sys

from vigil import scene


def run(args) -> int:
    failed = False
    for path in args.files:
        problems = scene.check(path)
        if problems:
            failed = True
            for line in problems:
                print(line, file=sys.stderr)
        else:
            print(f"{path}: ok" if len(args.files) > 1 else "ok")
    return 2 if failed else 0


def register(sub) -> None:
    p = sub.add_parser(
        "check-scene",
        help="validate scene files (prints 'ok' or every problem; exit 2 if any)",
        description="Validate scene TOML files. Each problem is printed as "
        "'file:line:column: field: reason'. Exit status 2 if any file is invalid.",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="scene file (TOML)")
    p.set_defaults(func=run)
