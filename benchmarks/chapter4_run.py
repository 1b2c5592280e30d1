"""Chapter 4's full-budget run: its own training loop at the normal budget, with its learning curve.

Runs the cells of ``notebooks/04_mappo_from_parts.md`` tagged ``pipeline`` (the environment, the
parts the student builds, the loop), with the reference solutions and the chapter's normal
budget (not fast mode), times them with the wall clock and writes
``mingle/results/chapter4_run.json``: the provenance, the settings, the wall time and the
history (one row per iteration: frames, mean episode reward per robot, success rate, the
diagnostics). The chapter shows that file as what a reader should expect after its stated
minutes. Run it alone on the machine (the wall time is part of the result), or say what else
ran with ``--conditions``:

    python benchmarks/chapter4_run.py
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import jupytext

from mingle.exercises.own_parts import SETTINGS
from mingle.judging import provenance, write_results

ROOT = Path(__file__).resolve().parents[1]
CHAPTER = ROOT / "notebooks" / "04_mappo_from_parts.md"
TAG = "pipeline"


def pipeline_cells(path: Path = CHAPTER) -> list[str]:
    """The sources of the chapter's code cells tagged ``pipeline``, in order."""
    cells = jupytext.read(path).cells
    return [c.source for c in cells if c.cell_type == "code" and TAG in c.metadata.get("tags", [])]


def run_pipeline(fast: bool = False) -> tuple[dict, float]:
    """The namespace after the chapter's pipeline cells, and their wall time (s)."""
    previous, cwd = os.environ.get("MINGLE_FAST"), Path.cwd()
    os.environ["MINGLE_FAST"] = "1" if fast else "0"
    namespace: dict = {}
    with tempfile.TemporaryDirectory(prefix="chapter4-") as tmp:
        os.chdir(tmp)
        start = time.perf_counter()
        try:
            for source in pipeline_cells():
                exec(compile(source, str(CHAPTER), "exec"), namespace)
        finally:
            os.chdir(cwd)
            if previous is None:
                os.environ.pop("MINGLE_FAST")
            else:
                os.environ["MINGLE_FAST"] = previous
    return namespace, time.perf_counter() - start


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--conditions", default="nothing else running", help="what else ran meanwhile")
    args = parser.parse_args(argv)
    namespace, wall_s = run_pipeline()
    results = provenance("python benchmarks/chapter4_run.py")
    results["conditions"] = f"the chapter's pipeline cells at the normal budget; {args.conditions}"
    results["settings"] = {name: namespace[name] for name in (*SETTINGS, "frames_per_batch", "n_iters")}
    results["wall_s"] = wall_s
    results["history"] = namespace["history"]
    print(f"{len(namespace['history'])} iterations in {wall_s:.0f} s")
    print(f"wrote {write_results('chapter4_run', results)}")


if __name__ == "__main__":
    main()
