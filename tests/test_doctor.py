"""``vigil doctor`` proves each real component with a real operation."""

from __future__ import annotations

import numpy as np

from vigil import doctor


def test_doctor_passes_on_this_machine(vigil):
    out = vigil("doctor")
    assert out.returncode == 0, out.stdout + out.stderr
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith(("ok", "FAIL"))]
    assert len(lines) == len(doctor.CHECKS)
    assert all(ln.startswith("ok") and ln.endswith(" ms]") for ln in lines)


def test_corner_error_matches_nearest_corners():
    truth = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    shifted = truth[[1, 2, 3, 0]] + [0.01, 0.0]
    assert abs(doctor.corner_error(shifted, truth) - 0.01) < 1e-12


def test_a_failing_check_is_reported_not_raised(monkeypatch):
    def broken():
        raise RuntimeError("libfoo.so: cannot open shared object file")

    monkeypatch.setattr(doctor, "CHECKS", [broken])
    [result] = doctor.run_all()
    assert not result.ok
    assert "cannot open shared object file" in result.detail
    assert "make setup" in result.fix
