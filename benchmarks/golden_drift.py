"""How far this machine's run of the shipped teams lies from their golden records
(``tests/data/golden.pt``), field by field: the measurement behind the tolerances of
``tests/test_golden.py``. The records were made on an Intel Xeon (2 cores); run this on another
CPU to see what its rounding does. One torch thread, CPU. Writes ``mingle/results/golden_drift.json``::

    python benchmarks/golden_drift.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

from mingle.judging import provenance, write_results

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from golden import PATH, TRAINED_UNDER, record  # noqa: E402

RECORDED_ON = "Intel(R) Xeon(R) Processor"  # the machine of the records' commits (their results files)


def gaps(now: dict, then: dict) -> dict:
    """The largest absolute difference of each float field, and the episodes whose discrete outcome differs."""
    out = {k: (now[k] - then[k]).abs().max().item() for k in ("actions", "returns", "early_returns") if k in now}
    out.update({f"{k}_episodes_differing": int((now[k] != then[k]).sum()) for k in ("success", "contacts")})
    return out


def main() -> None:
    torch.set_num_threads(1)
    recorded = torch.load(PATH, weights_only=True)
    teams = {}
    for name in sorted(recorded):
        now = {**record(name), **{k: v for k, v in record(name, **TRAINED_UNDER[name]).items() if "returns" in k}}
        teams[name] = gaps(now, recorded[name])
        print(name, teams[name])
    out = {
        **provenance("python benchmarks/golden_drift.py"),
        "recorded_on": RECORDED_ON,
        "teams": teams,
        "max": {k: max(t[k] for t in teams.values()) for k in next(iter(teams.values()))},
    }
    print(f"wrote {write_results('golden_drift', out)}")


if __name__ == "__main__":
    main()
