"""Helpers for the Makefile's book targets.

``python tools/book_build.py config --execute off --out _build/_config_check.yml``
    writes a copy of ``_config.yml`` with another execution mode (``off``, ``cache``,
    ``force``, ``auto``), for a build whose config file lives elsewhere: paths that Jupyter
    Book reads relative to the config file (``sphinx.local_extensions``) are made absolute.

``python tools/book_build.py invalidate _build``
    keeps Jupyter Book's execution cache (``_build/.jupyter_cache``) honest. The cache is
    keyed on each chapter's code only, so a change to the kit would go unnoticed: this
    fingerprints everything the chapters' outputs depend on besides their own code (every
    file under ``mingle/``, the book's config, the pinned requirements and the ``MINGLE_*``
    variables) and, when the fingerprint differs from the one stamped by the last build,
    removes the cache and the Sphinx environment, so that every chapter runs again.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import shutil
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
KIT_FILES = ("_config.yml", "requirements-ci.txt", "pyproject.toml")
KIT_DIRS = ("mingle",)
KIT_VARIABLES = ("MINGLE_FAST", "MINGLE_STATIC", "MINGLE_STRICT_CHECKS")
STAMP = ".kit-fingerprint"
EXECUTE_MODES = ("off", "cache", "force", "auto", "inline")


def book_config(execute: str, root: Path = ROOT) -> dict:
    """``_config.yml`` with ``execute_notebooks`` set to ``execute`` and its relative extension paths
    made absolute; with ``"off"``, myst-nb's warnings about glued numbers no cell computed are off."""
    if execute not in EXECUTE_MODES:
        raise ValueError(f"execute must be one of {', '.join(EXECUTE_MODES)}, got {execute!r}")
    config = yaml.safe_load((root / "_config.yml").read_text())
    config.setdefault("execute", {})["execute_notebooks"] = execute
    if execute == "off":  # unexecuted chapters glue nothing: their {glue} numbers cannot resolve
        sphinx_config = config.setdefault("sphinx", {}).setdefault("config", {})
        sphinx_config["suppress_warnings"] = [*sphinx_config.get("suppress_warnings", []), "mystnb.glue"]
    local = config.get("sphinx", {}).get("local_extensions") or {}
    for name, path in local.items():
        local[name] = str((root / path).resolve())
    return config


def _kit_paths(root: Path) -> list[Path]:
    paths = [root / name for name in KIT_FILES if (root / name).is_file()]
    for folder in KIT_DIRS:
        for path in (root / folder).rglob("*"):
            if path.is_file() and "__pycache__" not in path.parts and path.suffix != ".pyc":
                paths.append(path)
    return sorted(paths)


def fingerprint(root: Path = ROOT, environ: dict[str, str] | None = None) -> str:
    """A hash of the kit's files (names and contents) and the ``MINGLE_*`` variables the chapters read."""
    environ = os.environ if environ is None else environ
    digest = hashlib.sha256()
    for path in _kit_paths(root):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    for name in KIT_VARIABLES:
        digest.update(f"{name}={environ.get(name, '')}\0".encode())
    return digest.hexdigest()


def invalidate(build_dir: Path, root: Path = ROOT, environ: dict[str, str] | None = None) -> bool:
    """Clear the execution cache and the Sphinx environment under ``build_dir`` if the kit changed.

    Returns True when they were cleared (or there was no stamp yet). The new fingerprint is
    stamped either way, before the build: a chapter cached by a build that later failed was
    still run against this kit.
    """
    build_dir = Path(build_dir)
    stamp, current = build_dir / STAMP, fingerprint(root, environ)
    previous = stamp.read_text().strip() if stamp.is_file() else None
    changed = previous != current
    if changed:
        for name in (".jupyter_cache", ".doctrees", "jupyter_execute"):
            shutil.rmtree(build_dir / name, ignore_errors=True)
    build_dir.mkdir(parents=True, exist_ok=True)
    stamp.write_text(current + "\n")
    return changed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    cfg = sub.add_parser("config", help="write a copy of _config.yml with another execution mode")
    cfg.add_argument("--execute", required=True, choices=EXECUTE_MODES)
    cfg.add_argument("--out", required=True, type=Path)
    inv = sub.add_parser("invalidate", help="clear the execution cache if the kit changed since the last build")
    inv.add_argument("build_dir", type=Path)
    args = parser.parse_args(argv)
    if args.command == "config":
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(yaml.safe_dump(book_config(args.execute), sort_keys=False))
    else:
        if invalidate(args.build_dir):
            print(f"the kit changed since the last build: every chapter runs again ({args.build_dir})")
        else:
            print("the kit is unchanged: only chapters whose code changed run again")
    return 0


if __name__ == "__main__":
    sys.exit(main())
