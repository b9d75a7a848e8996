"""The ``vigil`` command line: every subcommand has help."""

from __future__ import annotations

from vigil.cli import build_parser


def subcommands() -> list[str]:
    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return sorted(action.choices)


def test_every_subcommand_has_help(vigil):
    names = subcommands()
    assert {"doctor", "check-scene", "plan", "simulate", "world"} <= set(names)
    for name in names:
        out = vigil(name, "--help")
        assert out.returncode == 0, name
        assert out.stdout.startswith("usage: vigil " + name), name


def test_version(vigil):
    out = vigil("--version")
    assert out.returncode == 0 and out.stdout.startswith("vigil ")
