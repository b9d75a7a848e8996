"""Image-based visual servoing on NumPy arrays: the point interaction matrix and the IBVS camera
velocity of the Rust servo crate (``vigil._core.servo``; this module only converts the inputs).

Normalised image coordinates ``(x, y) = (X/Z, Y/Z)`` in the optical frame (x right, y down,
z forward), depths Z in metres, the camera velocity screw ``(vx, vy, vz, ωx, ωy, ωz)`` in m/s and
rad/s in that frame (ViSP's order). ``docs/servo.md`` has the formulas. Bad input (a wrong
shape, a non-finite entry, a depth ≤ 0, an unknown option) raises ``ValueError`` naming the
argument.
"""

from __future__ import annotations

import numpy as np

__all__ = ["interaction_matrix", "velocity"]


def _floats(name: str, value) -> np.ndarray:
    try:
        return np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: not an array of numbers ({e})") from None


def interaction_matrix(points, depths) -> np.ndarray:
    """The (2N, 6) interaction matrix of N points ``points`` (N, 2) at depths ``depths`` (N,):
    rows x₀, y₀, x₁, …, so that ``ṡ = L @ (v, ω)``."""
    from vigil._core import servo

    return servo.interaction_matrix(_floats("points", points), _floats("depths", depths))


def velocity(
    s,
    s_star,
    depths,
    depths_star,
    gain: float,
    law: str = "current",
    inverse: str = "pinv",
) -> np.ndarray:
    """The camera velocity (6,) ``v = −λ L̂⁺ (s − s*)`` for current features ``s`` (N, 2) at
    ``depths`` (N,) and desired ``s_star`` (N, 2) at ``depths_star`` (N,), constant gain
    ``gain`` (1/s). ``law``: ``"current"`` (L̂ = L(s)), ``"desired"`` (L(s*)) or ``"mean"``;
    ``inverse``: ``"pinv"`` (pseudo-inverse, singular values below 1e-6 σ_max dropped) or
    ``"transpose"``."""
    from vigil._core import servo

    try:
        gain = float(gain)
    except (TypeError, ValueError):
        raise ValueError(f"gain: {gain!r} is not a number") from None
    return servo.velocity(
        _floats("s", s),
        _floats("s_star", s_star),
        _floats("depths", depths),
        _floats("depths_star", depths_star),
        gain,
        law=str(law),
        inverse=str(inverse),
    )
