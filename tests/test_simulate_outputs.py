"""``vigil simulate``'s recording beside the loop (``vigil.recording``): the worker's outputs are
the ones the recorder gives in the loop's process, and an output folder that fills up or
disappears mid-run stops the run with an error naming the file, keeps what was complete and
leaves no half-written video under its final name."""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
SCENE = "datasets/scenes/two_landmarks.toml"
TIMINGS = ("time_per_stage", "wall_seconds", "real_time_factor")


def test_the_worker_records_what_the_loop_would(tmp_path):
    """3 s recorded by the worker process and by the same recorder in the loop's process:
    the same frames.json and metrics.json (timings aside)."""
    from vigil import simulate

    for name, inline in (("worker", False), ("inline", True)):
        opt = simulate.Options(
            seconds=3.0, quiet=True, occluder=(1.0, 2.0), frames=True, record_inline=inline
        )
        simulate.run(REPO / SCENE, tmp_path / name, opt)
    a, b = tmp_path / "worker", tmp_path / "inline"
    assert json.loads((a / "frames.json").read_text()) == json.loads(
        (b / "frames.json").read_text()
    )
    ma, mb = (json.loads((d / "metrics.json").read_text()) for d in (a, b))
    assert set(ma["time_per_stage"]["recording"]) >= {"truth", "body", "outside_render"}
    for m in (ma, mb):
        for k in TIMINGS:
            m.pop(k)
    assert ma == mb
    assert (a / "sequence/timestamps.txt").read_text() == (
        b / "sequence/timestamps.txt"
    ).read_text()
    for d in (a, b):
        assert {"camera.mp4", "outside.mp4", "run.rrd", "plots.png"} <= {
            p.name for p in d.iterdir()
        }


def _limit_file_size(limit: int):
    def apply() -> None:
        import resource
        import signal

        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails (EFBIG)

    return apply


def _no_partial_video(out: Path) -> None:
    from vigil.video import probe

    for name in ("camera.mp4", "outside.mp4"):
        if (out / name).exists():  # only if complete: it decodes, with frames
            assert probe(out / name)["frames"] > 0, name
    if out.exists():
        assert not [p.name for p in out.iterdir() if p.name.startswith(".")], "partial files"


def test_an_output_folder_that_fills_up_stops_the_run_and_keeps_what_is_complete(tmp_path):
    out = tmp_path / "run"
    res = subprocess.run(
        [sys.executable, "-m", "vigil", "simulate", SCENE, "-o", str(out)]
        + ["--seconds", "20", "--quiet"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
        preexec_fn=_limit_file_size(1_000_000),
    )
    assert res.returncode == 2, res.stderr
    err = res.stderr
    assert "File too large" in err, err
    named = [n for n in ("run.rrd", "camera.mp4", "outside.mp4", "trajectory.npz") if n in err]
    assert named, err
    assert "Traceback" not in err
    assert "kept in" in err and "plan.json" in err, err
    assert (out / "plan.json").exists() and (out / "world.xml").exists()
    assert not (out / named[0]).exists(), "the file that failed is not left"
    assert not (out / "metrics.json").exists()
    _no_partial_video(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"], "staging left behind"


def test_an_output_folder_that_disappears_stops_the_run(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "vigil", "simulate", SCENE, "-o", str(out)]
        + ["--seconds", "30", "--quiet"],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    removed: list[Path] = []

    def remove_staging() -> None:
        import shutil

        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            # the loop and the recorder running: the camera video begun
            found = [
                p for p in tmp_path.glob(".run.partial-*") if (p / ".camera.partial.mp4").exists()
            ]
            if found:
                time.sleep(1.0)
                shutil.rmtree(found[0])
                removed.append(found[0])
                return
            time.sleep(0.05)

    thread = threading.Thread(target=remove_staging)
    thread.start()
    try:
        _, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
        thread.join()
    assert removed, "the staging folder was never seen"
    assert proc.returncode == 2, err
    assert "disappeared" in err and str(removed[0]) in err, err
    assert "Traceback" not in err
    assert not (out / "camera.mp4").exists() and not (out / "outside.mp4").exists()
    _no_partial_video(out)


@pytest.mark.parametrize("seconds", [2.0])
def test_the_recording_wait_is_in_the_stage_times(tmp_path, seconds):
    from vigil import simulate

    m = simulate.run(
        REPO / SCENE, tmp_path / "run", simulate.Options(seconds=seconds, quiet=True, rerun=False)
    )
    stages = m["time_per_stage"]
    assert {"render", "detect", "servo", "sot", "record_wait"} <= set(stages)
    assert set(stages["recording"]) >= {"truth", "body", "overlay", "camera_encode"}
    assert all(v >= 0 for v in stages["recording"].values())
