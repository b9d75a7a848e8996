"""The AprilTag detector on degraded images: it never crashes, never reports a false tag, and
keeps finding every tag under moderate noise, blur and gamma (bench/apriltag_robustness.py)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from vigil._core import vision

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def table():
    spec = importlib.util.spec_from_file_location(
        "apriltag_robustness", REPO / "bench/apriltag_robustness.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return {
        (kind, level): (found, total, false)
        for kind, level, found, total, false, _ in module.rows()
    }


def test_no_degradation_produces_a_false_detection(table):
    assert all(false == 0 for _, _, false in table.values())


def test_every_tag_survives_noise_up_to_sigma_20_blur_up_to_7px_and_any_gamma(table):
    for (kind, level), (found, total, _) in table.items():
        mild_blur = kind == "motion blur" and level in ("3 px", "7 px")
        if kind in ("none", "Gaussian noise", "gamma") or mild_blur:
            assert found == total, (kind, level)


def test_a_half_occluded_tag_is_dropped_not_misread(table):
    assert table[("occlusion of tag 0", "50 %")][:2] == (4, 5)


@pytest.mark.parametrize("shape", [(0, 0), (1, 1), (3, 5), (7, 7)])
def test_tiny_and_empty_images_give_no_detection_or_a_clear_error(shape):
    image = np.zeros(shape, np.uint8)
    try:
        assert vision.detect_apriltags(image) == []
    except ValueError as err:
        assert "image" in str(err)


def test_pure_noise_gives_no_detection():
    rng = np.random.default_rng(3)
    for _ in range(5):
        image = rng.integers(0, 256, (480, 640), dtype=np.uint8)
        assert vision.detect_apriltags(image) == []
