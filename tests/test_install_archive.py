"""The chapters' Colab cell installs the kit from the source archive GitHub serves, which leaves
the benchmarks' run folders out (``.gitattributes``), instead of cloning the whole history."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
INSTALL = re.compile(r'%pip install -q "mingle @ (\S+)"')


def test_every_chapter_installs_from_the_main_branch_archive():
    chapters = sorted((ROOT / "notebooks").glob("*.md"))
    found = {p.name: INSTALL.findall(p.read_text()) for p in chapters}
    assert len(chapters) >= 12
    wrong = {
        name: urls
        for name, urls in found.items()
        if urls != ["https://github.com/mingle-rl/mingle/archive/refs/heads/main.zip"]
    }
    assert not wrong, wrong


def attribute(path: str) -> str:
    out = subprocess.run(
        ["git", "check-attr", "export-ignore", path], cwd=ROOT, capture_output=True, text=True, check=True
    )
    return out.stdout.strip().rsplit(": ", 1)[-1]


def test_the_archive_leaves_out_the_run_folders_and_keeps_the_package():
    assert attribute("benchmarks/checkpoints/teams/doors-4-original/seed0/config.yaml") == "set"
    for kept in ("mingle/__init__.py", "mingle/pretrained/doors-4.pt", "mingle/results/shaping_corridor.json"):
        assert attribute(kept) == "unspecified", kept


def test_the_colab_check_installs_what_the_archive_holds():
    script = (ROOT / "tools" / "colab_check.sh").read_text()
    assert 'git -C "$ROOT" archive --format=zip' in script and "mingle.zip" in script
