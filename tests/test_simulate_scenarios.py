"""End to end on the paper's scenarios (one, two and four landmarks): the plan walked by the
whole body while the gaze is servoed on the rendered head-camera frames. Each run must reach the
goal within 5 cm and 5°, detect the guiding landmark in at least 99 % of the frames where the
ground truth says it is visible, keep the visual error bounded, keep the multibody ZMP inside
the support polygon and cross no joint limit. Videos and the Rerun recording are skipped here
(``tests/test_simulate.py`` checks them)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

SCENES = ["obstacles.toml", "two_landmarks.toml", "four_landmarks.toml"]
# The centroid error, in normalised image coordinates (x = X/Z, y = Y/Z; the image's half-width
# at 320×240 and 60° vertical field of view is 0.77). Where the landmark is seen, the error is
# bounded by the image. Right after a change of guiding landmark the new one is servoed on its
# map-predicted centroid until it enters the image: that error is bounded by the angle between
# the two landmarks, which the planner keeps within its field of view's aperture (60°:
# tan 60° = 1.73). Settled (3 s after the start and after each detection that follows frames
# without one) it stays below SETTLED_BOUND (≈ 10 px).
IMAGE_BOUND = 0.8
PREDICTED_BOUND = math.tan(math.radians(60.0))
SETTLE = 3.0
SETTLED_BOUND = 0.05


@pytest.mark.parametrize("name", SCENES)
def test_closed_loop_on_the_paper_scenario(tmp_path, name, simulate, settled):
    out = tmp_path / "run"
    m, frames = simulate(f"datasets/scenes/{name}", out)
    assert m["goal"]["position_error"] <= 0.05, m["goal"]
    assert m["goal"]["heading_error_deg"] <= 5.0, m["goal"]
    assert m["frames_visible"] >= 0.5 * m["frames"], "the guiding landmark is mostly visible"
    assert m["detection_ratio"] >= 0.99, (m["frames_detected_of_visible"], m["frames_visible"])
    assert m["visual_error"]["max"] <= IMAGE_BOUND, m["visual_error"]
    assert (m["visual_error"]["max_predicted"] or 0.0) <= PREDICTED_BOUND, m["visual_error"]
    # the settling clock restarts at each (re-)acquisition: the first detection after a change
    # of guiding landmark or after frames without a detection
    after = settled(frames, SETTLE)
    assert len(after) > 0.5 * len(frames)
    assert max(after) <= SETTLED_BOUND, max(after)
    assert m["zmp_margin"]["multibody_min"] > 0.0, m["zmp_margin"]
    assert m["joint_limit_clearance_min"] > 0.0
    tr = np.load(out / "trajectory.npz")
    assert np.all(tr["guiding"] >= 0), "a guiding landmark at every tick"
    plan = json.loads((out / "plan.json").read_text())
    used = list(dict.fromkeys(tr["guiding"].tolist()))
    names = [g["landmark"] for g in plan["gaze"]]
    assert len(used) == len(dict.fromkeys(names)), "the walk uses the plan's landmarks"
