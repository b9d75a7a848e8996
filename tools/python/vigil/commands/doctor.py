"""``vigil doctor``: check each real component of the stack with a real, timed operation."""

from __future__ import annotations

import sys

from vigil.doctor import run_all


def run(args) -> int:
    results = run_all()
    for r in results:
        mark = "ok  " if r.ok else "FAIL"
        print(f"{mark} {r.name}: {r.detail} [{r.seconds * 1e3:.0f} ms]")
    failed = [r for r in results if not r.ok]
    if failed:
        print(f"\nvigil doctor: {len(failed)} of {len(results)} checks failed:", file=sys.stderr)
        for r in failed:
            print(f"  - {r.name}: fix: {r.fix}", file=sys.stderr)
        return 1
    print(f"vigil doctor: all {len(results)} checks passed")
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "doctor",
        help="check AprilTag, ViSP, MuJoCo and OpenCV with real operations",
        description="Prove that each real component works: libapriltag through vigil's Rust FFI on "
        "ViSP's AprilTag benchmark, the ViSP model-based tracker on the mbt/cube sequence, a "
        "headless MuJoCo render of a textured tag found by the detector, and OpenCV.",
    )
    p.set_defaults(func=run)
