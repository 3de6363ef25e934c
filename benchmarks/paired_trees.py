"""Two source trees of dualarm in one process, timed against each other round-robin: the closed
loop's kernels of a base tree (e.g. the main checkout) against those of a head tree (a branch).

Each tree's ``dualarm`` package is copied under a distinct name (``dualarm_base``,
``dualarm_head``) with its imports rewritten, so both load side by side (each compiles its own
kernels once, into its copy's cache: ``--work DIR`` keeps the copies and their caches between
runs, so an unchanged tree loads instead of compiling). Then ``ClosedLoop.run`` of a batch of quintics of a
scenario (record off) is timed for each kernel ("scalar", "lanes"), the two trees alternating
A B, B A, ... so that both see the same background load (a shared machine drifts by far more
than the few per cent looked for). Prints the medians, the median of the rounds' paired ratios
head / base and the ratio of the minima. Times in s.

    python benchmarks/paired_trees.py --base /work/main/src --head src --rounds 15
"""

from __future__ import annotations

import argparse
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path


def copy_as(src: Path, dest: Path, name: str) -> None:
    """src/dualarm copied to dest/name with every ``dualarm`` import renamed to ``name``."""
    shutil.copytree(
        src / "dualarm",
        dest / name,
        ignore=shutil.ignore_patterns("__pycache__"),
        dirs_exist_ok=True,
    )
    pattern = re.compile(r"\b(from|import) dualarm(\.|\b)")
    for path in (dest / name).rglob("*.py"):
        text = path.read_text()
        text = pattern.sub(rf"\1 {name}\2", text).replace('"dualarm.', f'"{name}.')
        path.write_text(text)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", type=Path, required=True, help="the base tree's src directory")
    ap.add_argument("--head", type=Path, required=True, help="the head tree's src directory")
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--batch", type=int, default=300, help="quintics per run")
    ap.add_argument("--duration", type=float, default=2.0, help="of each quintic [s]")
    ap.add_argument("--scenario", default="paper")
    ap.add_argument("--work", type=Path, help="where the copies live (kept); default a temp dir")
    args = ap.parse_args()
    root = args.work or Path(tempfile.mkdtemp(prefix="paired-trees-"))
    root.mkdir(parents=True, exist_ok=True)
    loops = {}
    for who, src in (("base", args.base), ("head", args.head)):
        name = f"dualarm_{who}"
        copy_as(src.resolve(), root, name)
        sys.path.insert(0, str(root))
        pkg = __import__(name)
        sim = __import__(f"{name}.sim", fromlist=["ClosedLoop"])
        traj = __import__(f"{name}.trajectory", fromlist=["task_trajectory"])
        loop = sim.ClosedLoop(pkg.load_scenario(args.scenario))
        trs = [traj.task_trajectory(loop.scenario, "quintic", args.duration)] * args.batch
        loops[who] = (loop, trs)
    for kernel in ("scalar", "lanes"):
        for loop, trs in loops.values():  # compile (or load) both trees' kernels
            loop.run(trs[:9], record=False, kernel=kernel)
        times: dict[str, list[float]] = {"base": [], "head": []}
        ratios = []
        for r in range(args.rounds):
            pair = {}
            for who in ("base", "head") if r % 2 == 0 else ("head", "base"):
                loop, trs = loops[who]
                t = time.perf_counter()
                loop.run(trs, record=False, kernel=kernel)
                pair[who] = time.perf_counter() - t
            for who in pair:
                times[who].append(pair[who])
            ratios.append(pair["head"] / pair["base"])
        b, h = times["base"], times["head"]
        print(
            f"{kernel}: median base {statistics.median(b):.3f} s, head {statistics.median(h):.3f}"
            f" s; median paired ratio head/base {statistics.median(ratios):.4f}; ratio of minima"
            f" {min(h) / min(b):.4f} ({args.rounds} rounds)",
            flush=True,
        )
    if args.work is None:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
