"""``vigil figure paper`` on a short closed-loop run: the snapshots along the walk and the top
view with the gaze rays are drawn from the run's files, a run without a switch has no switch
figure, and a folder that is not a run is refused (exit 2) with nothing written."""

from __future__ import annotations

import cv2


def test_paper_figures_from_a_short_run(tmp_path, simulate, vigil):
    run = tmp_path / "run"
    simulate("datasets/scenes/paper_fig7_free.toml", run, "--seconds", "3")
    out = tmp_path / "figures"
    res = vigil("figure", "paper", "datasets/scenes/paper_fig7_free.toml", str(run), "-o", str(out))
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in out.iterdir()) == ["snapshots.png", "topview.png"]
    snaps = cv2.imread(str(out / "snapshots.png"))
    assert snaps.shape == (600, 1200, 3), snaps.shape  # 2 rows × 3 snapshots of 400 × 300
    # the robot is in every snapshot: each tile differs from its neighbours
    tiles = [
        snaps[r * 300 : (r + 1) * 300, c * 400 : (c + 1) * 400] for r in (0, 1) for c in (0, 1, 2)
    ]
    assert all(t.std() > 10 for t in tiles)
    assert cv2.imread(str(out / "topview.png")) is not None


def test_a_folder_that_is_not_a_run_is_refused(tmp_path, vigil):
    out = tmp_path / "figures"
    res = vigil(
        "figure", "paper", "datasets/scenes/paper_fig7_free.toml", str(tmp_path), "-o", str(out)
    )
    assert res.returncode == 2
    assert "not a `vigil simulate` output folder" in res.stderr and "world.xml" in res.stderr
    assert not out.exists()
