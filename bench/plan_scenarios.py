"""The paper's planning scenarios (``docs/results.md``): plans each scene's ``[query]`` with
``vigil plan`` and prints the results table; with ``--fig5`` also compares the backward share
of plans with and without the backward fraction f(E) in the roadmap weights (the paper's Fig. 5).

    PYTHONPATH=tools/python python bench/plan_scenarios.py [--png-dir docs/img] [--reps 20]
    PYTHONPATH=tools/python python bench/plan_scenarios.py --fig5 docs/img/results-fig5.png

Times come from the planner's own stage timers (``stats.time_ms``): build = free spaces +
roadmaps + connectors, query = the whole query; medians over ``--reps`` builds and queries.
"""

from __future__ import annotations

import argparse
import json
import math
import random
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SCENES = REPO / "datasets/scenes"

# (label, scene file, paper figure)
SCENARIOS = [
    ("fig7-free", "paper_fig7_free.toml", "Fig. 7, row 1"),
    ("fig7-obstacles", "paper_fig7_obstacles.toml", "Fig. 7, row 2"),
    ("fig7-hard", "paper_fig7_hard.toml", "Fig. 7, row 3"),
    ("fig6-three", "paper_fig6_three_landmarks.toml", "Fig. 6"),
    ("fig9-two", "two_landmarks.toml", "Fig. 9"),
    ("fig9-columns", "fig9_columns.toml", "Fig. 9, columns"),
    ("fig10-four", "four_landmarks.toml", "Fig. 10"),
    ("fig10-wide", "fig10_wide_fov.toml", "Fig. 10, ±36°"),
    ("fig11-wall", "paper_fig11_closet_wall.toml", "Fig. 11"),
    ("fig12-screen", "paper_fig12_closet_screen.toml", "Fig. 12"),
]
FIG5 = [
    "paper_fig7_free.toml",
    "paper_fig7_obstacles.toml",
    "paper_fig7_hard.toml",
    "paper_fig6_three_landmarks.toml",
]
FIG5_EXAMPLE = "paper_fig6_three_landmarks.toml"
MU_OFF = 1e-9


def run_vigil_plan(scene: Path, out: Path, png: Path | None) -> tuple[int, dict]:
    cmd = [sys.executable, "-m", "vigil", "plan", str(scene), "-o", str(out)]
    if png is not None:
        cmd += ["--png", str(png)]
    res = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, check=False)
    if res.returncode == 2:
        raise SystemExit(f"{scene.name}: bad input\n{res.stderr}")
    return res.returncode, json.loads(out.read_text())


def build_ms(stats: dict) -> float:
    t = stats["time_ms"]
    return t["free_space"] + t["roadmaps"] + t["connectors"]


def results(png_dir: Path | None, reps: int) -> None:
    from vigil.planner import Planner

    print(
        "| scenario | paper | exit | cost (m) | length (m) | backward | switches | "
        "roadmap nodes / edges | build (ms) | query (ms) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for label, name, paper in SCENARIOS:
            png = None if png_dir is None else png_dir / f"results-{label}.png"
            code, doc = run_vigil_plan(SCENES / name, Path(tmp) / "plan.json", png)
            builds, queries = [], []
            for _ in range(reps):
                planner = Planner(SCENES / name)
                plan = planner.plan()
                builds.append(build_ms(plan.stats))
                queries.append(plan.stats["time_ms"]["query"])
                for _ in range(4):
                    queries.append(planner.plan().stats["time_ms"]["query"])
            maps = ", ".join(
                f"{r['landmark']} {r['nodes']} / {r['edges']}" for r in doc["stats"]["roadmaps"]
            )
            if doc["status"] == "ok":
                cells = (
                    f"{doc['cost']:.3f} | {doc['length']:.3f} | "
                    f"{100 * doc['backward_fraction']:.1f} % | {doc['stats']['switches']}"
                )
            else:
                cells = f"no path: {doc['reason']} | | |"
            print(
                f"| `{name}` | {paper} | {code} | {cells} | {maps} | "
                f"{statistics.median(builds):.1f} | {statistics.median(queries):.2f} |"
            )


def with_mu(scene: Path, mu: float, folder: Path) -> Path:
    """A copy of ``scene`` in ``folder`` with ``[planner] mu`` set to ``mu``."""
    text = scene.read_text()
    if 'kind = "model"' in text:
        raise SystemExit(f"{scene.name}: model landmarks need their files beside the scene")
    text = re.sub(r"(?m)^mu\s*=.*\n", "", text)
    if "[planner]\n" not in text:
        text += "\n[planner]\n"
    text = text.replace("[planner]\n", f"[planner]\nmu = {mu!r}\n", 1)
    out = folder / f"mu{mu:g}-{scene.name}"
    out.write_text(text)
    return out


def random_poses(scene: dict, rng: random.Random):
    """Random poses looking roughly at a random landmark (bearing within ±0.3 rad)."""
    (x0, y0), (x1, y1) = scene["bounds"]["min"], scene["bounds"]["max"]
    while True:
        x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        lx, ly = rng.choice(scene["landmarks"])["position"][:2]
        yield (x, y, math.atan2(ly - y, lx - x) + rng.uniform(-0.3, 0.3))


def fig5(png: Path, queries: int, seed: int) -> None:
    """Backward fraction and cost with the scene's μ (f(E) weighs the edges) and with μ ≈ 0."""
    from vigil.planner import Planner

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in FIG5:
            scene = SCENES / name
            with_f = Planner(scene)
            mu = with_f.scene["planner"]["mu"]
            without_f = Planner(with_mu(scene, MU_OFF, Path(tmp)))
            rng = random.Random(seed)
            poses = random_poses(with_f.scene, rng)
            pairs = [with_f.query()]
            while len(pairs) < queries + 1:
                s, g = next(poses), next(poses)
                try:
                    a, b = with_f.plan(s, g), without_f.plan(s, g)
                except ValueError:
                    continue  # a pose in an obstacle or seeing no landmark
                if a.ok and b.ok:
                    pairs.append((s, g))
            res = [(with_f.plan(s, g), without_f.plan(s, g)) for s, g in pairs]
            gains = [b.backward_fraction - a.backward_fraction for a, b in res]
            best = max(range(len(res)), key=gains.__getitem__)
            if name == FIG5_EXAMPLE:
                # the query whose backward share drops most with f(E), drawn both ways
                s, g = pairs[best]
                poses = [f"{s[0]:.2f},{s[1]:.2f},{math.degrees(s[2]):.1f}"]
                poses.append(f"{g[0]:.2f},{g[1]:.2f},{math.degrees(g[2]):.1f}")
                for tag, path in (
                    ("with-f", scene),
                    ("without-f", with_mu(scene, MU_OFF, Path(tmp))),
                ):
                    target = png.with_name(f"{png.stem}-{tag}.png")
                    cmd = [sys.executable, "-m", "vigil", "plan", str(path)]
                    cmd += ["-o", str(Path(tmp) / "p.json"), "--png", str(target)]
                    cmd += ["--start", poses[0], "--goal", poses[1]]
                    subprocess.run(cmd, cwd=REPO, check=True, capture_output=True)
                    print(target)
                a, b = res[best]
                print(
                    f"{name}, query {poses[0]} -> {poses[1]}: backward "
                    f"{100 * a.backward_fraction:.1f} % with f(E), "
                    f"{100 * b.backward_fraction:.1f} % without; cost {a.cost:.3f} / {b.cost:.3f} m"
                )
            changed = [(a, b) for a, b in res if abs(a.cost - b.cost) > 1e-9]
            rows.append(
                {
                    "scene": name,
                    "mu": mu,
                    "n": len(res),
                    "changed": len(changed),
                    "back_f": statistics.mean(a.backward_fraction for a, _ in res),
                    "back_0": statistics.mean(b.backward_fraction for _, b in res),
                    "cost_f": statistics.mean(a.cost for a, _ in res),
                    "cost_0": statistics.mean(b.cost for _, b in res),
                    "lower": sum(a.backward_fraction < b.backward_fraction - 1e-9 for a, b in res),
                    "higher": sum(a.backward_fraction > b.backward_fraction + 1e-9 for a, b in res),
                    "query": res[0],
                }
            )
    print(
        "| scene | μ | queries | plans changed | backward lower / higher with f(E) | "
        "mean backward with f(E) | mean backward, μ = 1e-9 | mean cost with f(E) (m) | "
        "mean cost, μ = 1e-9 (m) | scene query: backward with / without |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        a, b = r["query"]
        print(
            f"| `{r['scene']}` | {r['mu']:g} | {r['n']} | {r['changed']} | "
            f"{r['lower']} / {r['higher']} | {100 * r['back_f']:.1f} % | "
            f"{100 * r['back_0']:.1f} % | {r['cost_f']:.3f} | {r['cost_0']:.3f} | "
            f"{100 * a.backward_fraction:.1f} % / {100 * b.backward_fraction:.1f} % |"
        )

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from vigil.plotting.synthesis import save

    fig, ax = plt.subplots(figsize=(7.5, 3.8), layout="constrained")
    x = np.arange(len(rows))
    w = 0.38
    ax.bar(x - w / 2, [100 * r["back_f"] for r in rows], w, label="with f(E) (scene μ)")
    ax.bar(x + w / 2, [100 * r["back_0"] for r in rows], w, label=f"without (μ = {MU_OFF:g})")
    for i, r in enumerate(rows):
        ax.annotate(
            f"{r['changed']}/{r['n']} plans changed",
            (i, max(100 * r["back_f"], 100 * r["back_0"])),
            xytext=(0, 4),
            textcoords="offset points",
            ha="center",
            fontsize=8,
        )
    ax.set_xticks(x, [r["scene"].removeprefix("paper_").removesuffix(".toml") for r in rows])
    ax.set_ylabel("mean backward share of the path (%)")
    ax.set_ylim(0, 100)
    ax.set_title(
        f"Backward fraction in the roadmap weights (Fig. 5): {rows[0]['n']} queries per scene",
        fontsize=9,
    )
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(axis="y", alpha=0.3)
    for f in save(fig, png):
        print(f)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--png-dir", type=Path, help="write results-<scenario>.png here")
    ap.add_argument("--reps", type=int, default=20, help="builds (and 5 × as many queries) timed")
    ap.add_argument("--fig5", type=Path, metavar="PNG", help="also run the f(E) comparison")
    ap.add_argument("--queries", type=int, default=40, help="random queries per scene (--fig5)")
    ap.add_argument("--seed", type=int, default=5, help="seed of the random queries (--fig5)")
    args = ap.parse_args()
    results(args.png_dir, args.reps)
    if args.fig5 is not None:
        print()
        fig5(args.fig5, args.queries, args.seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
