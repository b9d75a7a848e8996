"""Prints the pinned PyPI requirements of vigil's pyproject.toml, one argument per requirement.

    python3 tools/pins.py tools/pyproject.toml run dev     # [project] dependencies + the dev extra

`run` names ``[project] dependencies``; any other word names an optional-dependency group. Every
requirement must be pinned exactly (``name==version``) so that a set-up is reproducible; the
Makefile re-installs when this list changes. Standard library only (it runs before the venv exists).
"""

from __future__ import annotations

import sys
import tomllib


def pins(pyproject: str, groups: list[str]) -> list[str]:
    with open(pyproject, "rb") as f:
        project = tomllib.load(f)["project"]
    extras = project.get("optional-dependencies", {})
    out: list[str] = []
    for group in groups:
        if group == "run":
            reqs = project.get("dependencies", [])
        elif group in extras:
            reqs = extras[group]
        else:
            raise SystemExit(f"{pyproject}: project.optional-dependencies: no group {group!r}")
        for req in reqs:
            if "==" not in req:
                raise SystemExit(f"{pyproject}: {req!r} is not pinned (write name==version)")
            out.append(req)
    return out


if __name__ == "__main__":
    if len(sys.argv) < 3:
        raise SystemExit("usage: pins.py PYPROJECT GROUP...")
    print(" ".join(pins(sys.argv[1], sys.argv[2:])))
