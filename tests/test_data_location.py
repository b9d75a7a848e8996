"""The package finds its data (robots, scenes) without assuming where the checkout is: in the
package (``vigil/data``, what a wheel carries), or through ``$VIGIL_DATA``."""

from __future__ import annotations

import subprocess
import sys


def where(env_extra: dict[str, str], cwd) -> subprocess.CompletedProcess:
    import os

    env = {k: v for k, v in os.environ.items() if k != "VIGIL_DATA"} | env_extra
    return subprocess.run(
        [
            sys.executable,
            "-c",
            "from vigil import data; print(data.root()); print(data.robot_mjcf())",
        ],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        check=False,
    )


def test_the_data_is_found_from_any_working_directory(repo, tmp_path):
    out = where({}, tmp_path)
    assert out.returncode == 0, out.stderr
    root, mjcf = out.stdout.split()
    assert (repo / "datasets").samefile(root)
    assert (repo / "datasets/robots/hrp2c/hrp2c.xml").samefile(mjcf)


def test_vigil_data_overrides_the_location(repo, tmp_path):
    (tmp_path / "robots" / "hrp2c").mkdir(parents=True)
    (tmp_path / "robots" / "hrp2c" / "hrp2c.xml").write_text("<mujoco/>")
    out = where({"VIGIL_DATA": str(tmp_path)}, repo)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[0] == str(tmp_path)


def test_a_wrong_vigil_data_names_the_folder_and_what_is_missing(repo, tmp_path):
    out = where({"VIGIL_DATA": str(tmp_path)}, repo)
    assert out.returncode != 0
    assert f"VIGIL_DATA={tmp_path}: no robots/hrp2c/hrp2c.xml in it" in out.stderr
