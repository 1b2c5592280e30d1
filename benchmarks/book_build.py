"""How long ``make book`` takes: a full build (every chapter executed) and a rebuild with nothing changed.

Runs ``make book-fresh`` (the cache cleared, all chapters run at their full budgets), then
``make book`` (Jupyter Book's execution cache reused: no chapter runs again) and times both
with the wall clock. Run it on an otherwise idle machine, with the venv already installed
(``make test`` once), since installing is not part of either figure. Writes
``mingle/results/book_build.json``; the README's block is generated from it.

    python benchmarks/book_build.py
"""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

from mingle.judging import provenance, write_results

ROOT = Path(__file__).resolve().parents[1]
STEPS = {"fresh": ["make", "book-fresh"], "cached": ["make", "book"]}


def timed(command: list[str]) -> float:
    """Run ``command`` in the repository; its wall time (s). A failed build is an error."""
    start = time.perf_counter()
    subprocess.run(command, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def chapters_cached() -> int:
    """How many notebooks Jupyter Book's execution cache holds after the build."""
    from jupyter_cache import get_cache

    return len(get_cache(ROOT / "_build" / ".jupyter_cache").list_cache_records())


if __name__ == "__main__":
    results = provenance("python benchmarks/book_build.py")
    for name, command in STEPS.items():
        seconds = timed(command)
        results[name] = {"command": " ".join(command), "wall_s": seconds}
        print(f"{' '.join(command)}: {seconds:.0f} s", flush=True)
    results["fresh"]["notebooks_cached"] = chapters_cached()
    results["conditions"] = "nothing else running; the venv installed beforehand; chapters at their full budgets"
    print(f"wrote {write_results('book_build', results)}")
