"""``vigil.servo`` (the Rust servo crate through the extension) against NumPy formulas written
here: the point interaction matrix of Chaumette & Hutchinson (2006) and the IBVS law
``v = −λ L̂⁺ (s − s*)`` with every choice of L̂ and of the inverse; bad input is a ValueError
naming the argument."""

from __future__ import annotations

import numpy as np
import pytest
from servo_oracle import point_interaction

from vigil import servo


def random_set(rng: np.random.Generator, n: int):
    s = np.column_stack([rng.uniform(-0.5, 0.5, n), rng.uniform(-0.4, 0.4, n)])
    s_star = s + rng.uniform(-0.1, 0.1, (n, 2))
    return s, s_star, rng.uniform(0.4, 3.0, n), rng.uniform(0.4, 3.0, n)


def test_the_interaction_matrix_is_the_point_formula():
    rng = np.random.default_rng(11)
    worst = 0.0
    for n in range(1, 9):
        xy = rng.uniform(-0.6, 0.6, (n, 2))
        z = rng.uniform(0.3, 4.0, n)
        got = servo.interaction_matrix(xy, z)
        assert got.shape == (2 * n, 6) and got.dtype == np.float64
        worst = max(worst, np.abs(got - point_interaction(xy, z)).max())
    assert worst < 1e-14, worst


def test_the_interaction_matrix_predicts_the_motion_of_projected_points():
    # ṡ = L (v, ω): move the camera by a small screw and project again (central differences).
    rng = np.random.default_rng(3)
    points = np.column_stack(
        [rng.uniform(-0.5, 0.5, 5), rng.uniform(-0.4, 0.4, 5), rng.uniform(1, 3, 5)]
    )
    xy, z = points[:, :2] / points[:, 2:], points[:, 2]
    L = servo.interaction_matrix(xy, z)
    h = 1e-6
    for k in range(6):
        screw = np.zeros(6)
        screw[k] = h

        def seen(sign: float, screw: np.ndarray = screw) -> np.ndarray:
            v, w = sign * screw[:3], sign * screw[3:]
            # A point fixed in the world, seen from a camera moved by (v, ω) for unit time:
            # P' = P − v − ω × P to first order (second order is below h²).
            moved = points - v - np.cross(w, points)
            return (moved[:, :2] / moved[:, 2:]).ravel()

        numeric = (seen(1.0) - seen(-1.0)) / (2 * h)
        np.testing.assert_allclose(L[:, k], numeric, atol=1e-8)


@pytest.mark.parametrize("law", ["current", "desired", "mean"])
@pytest.mark.parametrize("inverse", ["pinv", "transpose"])
def test_the_velocity_is_the_ibvs_law(law: str, inverse: str):
    rng = np.random.default_rng(
        {"current": 1, "desired": 2, "mean": 3}[law] + 10 * (inverse == "pinv")
    )
    worst = 0.0
    for _ in range(200):
        n = int(rng.integers(3, 9))
        s, s_star, z, z_star = random_set(rng, n)
        gain = float(rng.uniform(0.1, 3.0))
        Lc, Ld = point_interaction(s, z), point_interaction(s_star, z_star)
        L = {"current": Lc, "desired": Ld, "mean": (Lc + Ld) / 2}[law]
        e = (s - s_star).ravel()
        inv = np.linalg.pinv(L, rcond=1e-6) if inverse == "pinv" else L.T
        expected = -gain * inv @ e
        got = servo.velocity(s, s_star, z, z_star, gain, law=law, inverse=inverse)
        assert got.shape == (6,)
        worst = max(worst, np.abs(got - expected).max() / max(1.0, np.abs(expected).max()))
    assert worst < 1e-9, worst


def test_three_points_give_the_exact_exponential_decay():
    # 2N = 6 rows: L is square and invertible, so L v = −λ e exactly.
    s = np.array([[0.1, 0.05], [-0.2, 0.1], [0.05, -0.15]])
    s_star = np.zeros((3, 2)) + [[0.0, 0.0], [-0.25, 0.1], [0.05, -0.2]]
    z = np.array([1.0, 1.5, 2.0])
    v = servo.velocity(s, s_star, z, z, 0.8)
    L = point_interaction(s, z)
    np.testing.assert_allclose(L @ v, -0.8 * (s - s_star).ravel(), atol=1e-12)


def test_lists_are_accepted():
    got = servo.interaction_matrix([[0.1, 0.2]], [2.0])
    np.testing.assert_allclose(got, point_interaction(np.array([[0.1, 0.2]]), np.array([2.0])))


@pytest.mark.parametrize(
    ("change", "argument"),
    [
        (lambda a: a.update(s=np.array([[np.nan, 0.0], [0.1, 0.1], [0.2, 0.0]])), "s"),
        (lambda a: a.update(s_star=a["s_star"][:2]), "s_star"),
        (lambda a: a.update(depths=np.array([1.0, -1.0, 1.0])), "depths"),
        (lambda a: a.update(depths=np.array([1.0, 1.0])), "depths"),
        (lambda a: a.update(depths_star=np.array([1.0, 0.0, 1.0])), "depths_star"),
        (lambda a: a.update(depths_star=np.array([1.0, np.inf, 1.0])), "depths_star"),
        (lambda a: a.update(s=np.zeros((3, 3))), "s"),
        (lambda a: a.update(gain=-1.0), "gain"),
        (lambda a: a.update(gain=float("nan")), "gain"),
        (lambda a: a.update(law="median"), "law"),
        (lambda a: a.update(inverse="svd"), "inverse"),
    ],
)
def test_bad_velocity_input_names_the_argument(change, argument: str):
    args = {
        "s": np.array([[0.0, 0.0], [0.1, 0.1], [0.2, 0.0]]),
        "s_star": np.array([[0.0, 0.1], [0.1, 0.2], [0.2, 0.1]]),
        "depths": np.ones(3),
        "depths_star": np.ones(3),
        "gain": 0.5,
    }
    change(args)
    with pytest.raises(ValueError, match=rf"^{argument}\b"):
        servo.velocity(**args)


@pytest.mark.parametrize(
    ("points", "depths", "argument"),
    [
        (np.zeros((2, 3)), np.ones(2), "points"),
        (np.zeros((0, 2)), np.ones(0), "points"),
        (np.array([[0.0, np.nan]]), np.ones(1), "points"),
        (np.zeros((2, 2)), np.ones(3), "depths"),
        (np.zeros((2, 2)), np.array([1.0, 0.0]), "depths"),
        ([["a", "b"]], [1.0], "points"),
    ],
)
def test_bad_interaction_input_names_the_argument(points, depths, argument: str):
    with pytest.raises(ValueError, match=rf"^{argument}\b"):
        servo.interaction_matrix(points, depths)
