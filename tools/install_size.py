"""What the chapters' Colab install cell downloads: the size of the source archive GitHub serves
for a commit (``git archive``, which honours ``.gitattributes``' ``export-ignore``) against what
a clone fetches (the packed history), and the bytes the ``export-ignore`` rules leave out.
Writes ``mingle/results/install_size.json``::

    python tools/install_size.py
"""

from __future__ import annotations

import subprocess
from pathlib import Path

from mingle.judging import provenance, write_results

ROOT = Path(__file__).resolve().parents[1]


def archive_bytes(*extra: str) -> int:
    """Bytes of ``git archive --format=zip HEAD`` (with ``extra`` options)."""
    out = subprocess.run(["git", "archive", "--format=zip", *extra, "HEAD"], cwd=ROOT, capture_output=True, check=True)
    return len(out.stdout)


def tree_bytes(folder: str) -> int:
    """Bytes (uncompressed) of the files under ``folder`` at HEAD."""
    lines = subprocess.run(
        ["git", "ls-tree", "-r", "-l", "HEAD", folder], cwd=ROOT, capture_output=True, text=True, check=True
    )
    return sum(int(line.split()[3]) for line in lines.stdout.splitlines())


def pack_bytes() -> int:
    """Bytes of the repository's packed objects: about what a full clone downloads."""
    lines = subprocess.run(["git", "count-objects", "-v"], cwd=ROOT, capture_output=True, text=True, check=True)
    sizes = dict(line.split(": ") for line in lines.stdout.splitlines())
    return (int(sizes["size-pack"]) + int(sizes["size"])) * 1024


def main() -> None:
    results = provenance("python tools/install_size.py")
    results["conditions"] = "sizes of this commit's tree and this clone's history; no network"
    results["archive_bytes"] = archive_bytes()
    results["export_ignored_bytes"] = tree_bytes("benchmarks/checkpoints")
    results["clone_bytes"] = pack_bytes()
    print({k: v for k, v in results.items() if k.endswith("bytes")})
    print(f"wrote {write_results('install_size', results)}")


if __name__ == "__main__":
    main()
