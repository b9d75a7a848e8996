"""Camera and footprint files mutated as a careless user would, fed to their readers under a
process limit (4 GiB of address space, 60 s): each mutant is either read, with finite numbers in
range, or refused with an error naming the file — never a panic, another exception or the limit.
The scene files' counterpart is ``planner/tests/scene_mutations.rs``.

The readers: ``vigil._core.camera.Camera.load`` (ViSP XML, OpenCV YAML; Rust) and
``vigil.walk.read_footprints`` (a footprint list, a plan, a ``vigil synth --json`` path).
Mutations: a number replaced by an extreme value or scaled, a line deleted or duplicated, a bit
flipped, a number turned into a string, the file truncated; 1 to 3 of them per mutant, from a
fixed seed."""

from __future__ import annotations

import json
import random
import re
import subprocess
import sys
import textwrap
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
CAMERAS = ["visp_camera.xml", "opencv_calib.yml", "apriltag_benchmark.xml"]
PER_FILE = 1500
EXTREMES = ["0", "-0", "1e308", "-1e308", "1e-300", "nan", "NaN", "inf", "-inf", "-1", "1e999"]
EXTREMES += ["99999999999999999999", ".", "-", "1e", "0x10"]
NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")


def mutate(rng: random.Random, text: str) -> str:
    """One careless edit of ``text``."""
    lines = text.splitlines(keepends=True)
    numbers = [m.span() for m in NUMBER.finditer(text)]
    while True:
        op = rng.randrange(7)
        if op in (0, 1) and numbers:
            a, b = rng.choice(numbers)
            if op == 0:
                new = rng.choice(EXTREMES)
            else:
                v = float(text[a:b])
                new = repr(v * rng.choice([1000.0, 1e-3, -1.0, 1.5, 1e6]))
            return text[:a] + new + text[b:]
        if op == 2 and lines:
            i = rng.randrange(len(lines))
            return "".join(lines[:i] + lines[i + 1 :])
        if op == 3 and lines:
            i = rng.randrange(len(lines))
            return "".join(lines[: i + 1] + lines[i:])
        if op == 4 and text:
            raw = bytearray(text.encode())
            raw[rng.randrange(len(raw))] ^= 1 << rng.randrange(8)
            return raw.decode("utf-8", errors="replace")
        if op == 5 and numbers:
            a, b = rng.choice(numbers)
            return text[:a] + '"twenty"' + text[b:]
        if op == 6:
            return text[: rng.randrange(len(text) + 1)]


def mutants(text: str, n: int, seed: int) -> list[str]:
    rng = random.Random(seed)
    out = []
    for _ in range(n):
        t = text
        for _ in range(rng.randint(1, 3)):
            t = mutate(rng, t)
        out.append(t)
    return out


# The child: reads every mutant in-process and prints one JSON line of counts and problems.
CHILD = textwrap.dedent(
    """
    import json, math, resource, sys
    from pathlib import Path
    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
    from vigil._core import camera
    from vigil.errors import UserError
    from vigil.walk import COORDINATE_LIMIT, read_footprints
    work = Path(sys.argv[1])
    counts = {"read": 0, "refused": 0}
    problems = []
    for path in sorted(work.iterdir()):
        try:
            if path.suffix == ".json":
                steps = read_footprints(path)
                for foot, x, y, theta in steps:
                    assert foot in ("left", "right")
                    assert all(math.isfinite(v) for v in (x, y, theta))
                    assert abs(x) <= COORDINATE_LIMIT and abs(y) <= COORDINATE_LIMIT
            else:
                cam = camera.Camera.load(path)
                d = cam.to_dict()
                numbers = [v for v in d.values() if isinstance(v, float)]
                assert all(math.isfinite(v) for v in numbers), d
                assert d["px"] > 0 and d["py"] > 0, d
            counts["read"] += 1
        except (UserError, ValueError, OSError) as e:
            if str(path) not in str(e) and path.name not in str(e):
                problems.append(f"{path.name}: the error does not name the file: {e}")
            counts["refused"] += 1
        except BaseException as e:  # a Rust panic arrives as PanicException
            problems.append(f"{path.name}: {type(e).__name__}: {e}")
    print(json.dumps({**counts, "problems": problems[:20], "n_problems": len(problems)}))
    """
)


def test_mutated_camera_and_footprint_files_are_read_or_refused_by_name(tmp_path, repo):
    work = tmp_path / "mutants"
    work.mkdir()
    sources = [(repo / "tests/data/cameras" / name) for name in CAMERAS]
    plan = tmp_path / "plan.json"
    res = subprocess.run(
        [sys.executable, "-m", "vigil", "plan", "datasets/scenes/paper_fig7_free.toml"]
        + ["-o", str(plan)],
        cwd=repo,
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 0, res.stderr
    doc = json.loads(plan.read_text())
    footprints = tmp_path / "footprints.json"
    footprints.write_text(json.dumps({"footprints": doc["footprints"][:12]}, indent=1))
    sources += [footprints]
    total = 0
    for k, src in enumerate(sources):
        for i, text in enumerate(mutants(src.read_text(), PER_FILE, seed=k)):
            (work / f"{src.stem}-{i:04d}{src.suffix}").write_text(text, errors="replace")
            total += 1
    assert total == PER_FILE * len(sources) == 6000
    child = subprocess.run(
        [sys.executable, "-c", CHILD, str(work)],
        cwd=repo,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert child.returncode == 0, f"the child died ({child.returncode}): {child.stderr[-2000:]}"
    report = json.loads(child.stdout.strip().splitlines()[-1])
    print(f"{total} mutants: {report['read']} read, {report['refused']} refused by name")
    assert report["n_problems"] == 0, report["problems"]
    assert report["read"] + report["refused"] == total
    # both outcomes occur: the mutations are neither all harmless nor all fatal
    assert report["read"] > 0.05 * total and report["refused"] > 0.05 * total, report
