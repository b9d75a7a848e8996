"""Coordinates that start with '-' are typed as they are, in every command (no --name=VALUE
needed): the README's own command lines and each coordinate option of each command."""

from __future__ import annotations

import re
import shlex

import pytest

from vigil.cli import build_parser


def readme_commands(repo) -> list[list[str]]:
    """The ``.venv/bin/vigil …`` lines of the README's shell blocks, split as a shell would."""
    text = (repo / "README.md").read_text()
    lines = []
    for block in re.findall(r"```sh\n(.*?)```", text, flags=re.DOTALL):
        for line in block.splitlines():
            line = line.split("#", 1)[0].strip()
            if line.startswith(".venv/bin/vigil ") and "--help" not in line:
                lines.append(shlex.split(line)[1:])
    return lines


def test_the_readme_shows_a_negative_coordinate_without_equals(repo):
    cmds = readme_commands(repo)
    assert cmds, "no vigil command in the README's shell blocks"
    assert any(re.match(r"-\d", tok) for cmd in cmds for tok in cmd)
    assert not any(re.match(r"--\w[\w-]*=-", tok) for cmd in cmds for tok in cmd)


def test_the_readme_commands_run_as_typed(repo, vigil):
    for cmd in readme_commands(repo):
        out = vigil(*cmd)
        assert out.returncode == 0, (cmd, out.stderr)


@pytest.mark.parametrize(
    "argv, field, value",
    [
        (
            ["synth", "--start", "-4,-0.5,-180", "--goal", "1,2,3", "--landmark", "0,0"],
            "start",
            "-4,-0.5,-180",
        ),
        (
            ["synth", "--start", "1,2,3", "--goal", "-2,3,-60", "--landmark", "-1e-1,-2"],
            "landmark",
            "-1e-1,-2",
        ),
        (
            ["synth", "--start", "1,2,3", "--goal", "-2,3,-60", "--landmark", "0,0"],
            "goal",
            "-2,3,-60",
        ),
        (
            [
                "synth",
                "--start",
                "1,2,3",
                "--goal",
                "2,3,4",
                "--landmark",
                "0,0",
                "--fov",
                "-20,35",
            ],
            "fov",
            "-20,35",
        ),
        (["figure", "q-effect", "--start", "-3,0,180", "-o", "x.png"], "start", "-3,0,180"),
        (
            ["figure", "q-effect", "--goal", "-.5,-2.598,-60", "-o", "x.png"],
            "goal",
            "-.5,-2.598,-60",
        ),
    ],
)
def test_a_negative_value_is_parsed_as_the_option_value(argv, field, value):
    extra = [] if argv[0] != "synth" or "--fov" in argv else ["--fov", "30"]
    extra += ["--q", "2.3"] if argv[0] == "synth" else []
    args = build_parser().parse_args(argv + extra)
    assert getattr(args, field) == value


def test_an_unknown_dash_option_is_still_an_error(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["synth", "--start", "-x,1,2", "--goal", "1,2,3"])
    assert "error" in capsys.readouterr().err
