"""Write ``book/reference.md``: every world option, reward term and per-step metric, each table
generated from the one declaration it describes.

Options come from :class:`mingle.world.config.WorldConfig` (rule, default, docstring entry),
reward terms from their ``@term`` declarations, metrics from ``STEP_METRICS``;
``tests/test_reference_page.py`` fails when the page is out of date::

    python tools/reference_page.py            # rewrite it
    python tools/reference_page.py --check    # exit 1 when it is stale
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mingle.world.config import options_table
from mingle.world.metrics import metrics_table
from mingle.world.rewards import terms_table

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "book" / "reference.md"

OPTIONS = """\
## World options

Every option below is a keyword argument of `mingle.make_env`, checked against what it allows
before any robot is built, with the default `make_env` uses (an experiment's
`configs/env/mingle.yaml` sets a few of them differently, `safety_filter: true` among them). Change
one in Python with `mingle.make_env(goal_radius=0.05)`, or on the command line with
`++env.goal_radius=0.05`, which sets an option whether or not the experiment's `env` part lists it.

"""

TERMS = """\
## Reward terms

Each robot's reward at every step is the sum of these terms, each multiplied by its weight,
and every weighted term is logged in the step's info as `reward_<name>`. Change a weight with
`mingle.make_env(reward={"spacing": 0.5})`, or on the command line with `+env.reward.spacing=0.5`;
the terms left out keep the weights below.

"""

METRICS = """\
## Per-step metrics

Every step's info holds these per-robot values (1.0 means true), and evaluation turns them into
one number per episode as the middle column says. The built-in ones feed the summary of
`mingle.world.metrics.summarize` (`success_rate`, `arrival_rate`, collisions, `deadlock_rate`),
whose thresholds are the options `idle_report_s` and `stuck_s`.

"""


def render() -> str:
    """The page, as it should read now."""
    return (
        "<!-- written by tools/reference_page.py from the world's declarations: do not edit -->\n\n"
        "# World reference: options, reward terms, metrics\n\n"
        "The three tables below are written from the code that defines each entry, so they list what\n"
        "the installed kit accepts and computes; units are metres, seconds and radians unless a row says\n"
        "otherwise.\n\n"
        f"{OPTIONS}{options_table()}\n\n"
        f"{TERMS}```{{eval-rst}}\n{terms_table()}\n```\n\n"
        f"{METRICS}{metrics_table()}\n"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 when the page is out of date")
    args = parser.parse_args(argv)
    text = render()
    stale = not OUT.exists() or OUT.read_text() != text
    if args.check:
        if stale:
            print(f"{OUT.relative_to(ROOT)} is out of date: run `python tools/reference_page.py`")
        return 1 if stale else 0
    if stale:
        OUT.write_text(text)
    print(f"{'wrote' if stale else 'unchanged:'} {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
