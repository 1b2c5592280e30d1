"""Two runs of the same seeds, made by two commits on one machine, compared tensor by tensor:
the check that moving code changed no number (issue 26). For every run folder found under both
roots (``<root>/<name>/<arm>/seed<s>``, e.g. as ``benchmarks/reproduce.py --runs`` leaves them),
it compares the final checkpoint's actor and critic weights (``torch.equal`` on every tensor)
and its training history (every number both log, of every iteration, nan equal to nan; wall times
left out); with ``--golden``, the shipped teams' golden records each commit made, field by field.
Writes ``mingle/results/bit_for_bit.json``::

    python benchmarks/bit_for_bit.py runs/reproduce_before runs/reproduce_after --before-commit e1eeaf0 \\
        --after-commit 212cb5f --golden runs/golden_old.pt runs/golden_new.pt
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch

from mingle.judging import command_line, provenance, write_results
from mingle.judging.reproduce import same_records, same_run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path, help="runs made by the earlier commit")
    parser.add_argument("after", type=Path, help="the same runs made by the later commit")
    parser.add_argument("--before-commit", required=True, help="the commit that made the first runs")
    parser.add_argument("--after-commit", required=True, help="the commit that made the second runs")
    parser.add_argument("--golden", nargs=2, type=Path, help="golden records (tests/golden.py) by each commit")
    args = parser.parse_args()
    runs = sorted(
        p.relative_to(args.before) for p in args.before.glob("*/*/seed*") if (p / "checkpoints" / "final.pt").is_file()
    )
    runs = [r for r in runs if (args.after / r / "checkpoints" / "final.pt").is_file()]
    if not runs:
        raise SystemExit(f"no finished run lies under both {args.before} and {args.after}")
    out = {**provenance(command_line("benchmarks/bit_for_bit.py")), "runs": {}}
    out |= {"before_commit": args.before_commit, "after_commit": args.after_commit}
    for r in runs:
        out["runs"][str(r)] = same_run(args.before / r, args.after / r)
        print(r, out["runs"][str(r)])
    out["all_equal"] = all(v["weights_equal"] and v["history_equal"] for v in out["runs"].values())
    if args.golden:
        out["golden"] = same_records(*(torch.load(p, weights_only=True) for p in args.golden))
        out["all_equal"] &= all(all(v.values()) for v in out["golden"].values())
        print("golden records:", out["golden"])
    print(f"wrote {write_results('bit_for_bit', out, indent=2)}")


if __name__ == "__main__":
    main()
