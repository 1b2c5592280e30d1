"""The book's build: exercise numbers per chapter, scripts once, the execution cache, the browser test's rules."""

import importlib.util
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((ROOT / "_config.yml").read_text())


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


ext = _load("mingle_book", ROOT / "book" / "_ext" / "mingle_book.py")
build = _load("book_build", ROOT / "tools" / "book_build.py")
browser = _load("browser_test", ROOT / "tools" / "browser_test.py")


def test_the_config_loads_the_books_extensions():
    sphinx = CONFIG["sphinx"]
    assert "sphinx-mathjax-offline" in sphinx["extra_extensions"], "MathJax must come from the site, not a CDN"
    local = sphinx["local_extensions"]
    assert (ROOT / local["mingle_book"] / "mingle_book.py").is_file()
    assert sphinx["config"]["html_context"]["default_mode"] in ("auto", "light", "dark")
    assert CONFIG["execute"]["execute_notebooks"] == "cache"


@pytest.mark.parametrize(
    ("docname", "number"),
    [("notebooks/05_ctde", 5), ("notebooks/11_beyond", 11), ("notebooks/00_welcome", 0), ("book/instructors", None)],
)
def test_the_chapter_number_is_the_file_names_prefix(docname, number):
    assert ext.chapter_number(docname) == number


def test_exercises_are_numbered_per_chapter_in_page_order():
    numbers = {
        "notebooks/03_mingle_world": {"exercise": {"b": (12,), "a": (11,)}, "figure": {"f": (3,)}},
        "notebooks/05_ctde": {"exercise": {"x": (17,), "w": (16,), "z": (19,), "y": (18,)}},
        "book/instructors": {"exercise": {"q": (20,)}},
        "notebooks/06_reward_shaping": {"figure": {"g": (4,)}},
    }
    changed = ext.per_chapter(numbers)
    assert numbers["notebooks/05_ctde"]["exercise"] == {"w": (5, 1), "x": (5, 2), "y": (5, 3), "z": (5, 4)}
    assert numbers["notebooks/03_mingle_world"]["exercise"] == {"a": (3, 1), "b": (3, 2)}
    assert numbers["notebooks/03_mingle_world"]["figure"] == {"f": (3,)}, "only exercises are renumbered"
    assert numbers["book/instructors"]["exercise"] == {"q": (20,)}, "a page without a chapter prefix keeps Sphinx's"
    assert sorted(changed) == ["notebooks/03_mingle_world", "notebooks/05_ctde"]
    assert ext.per_chapter(numbers) == [], "renumbering twice changes nothing"


class _Js:
    def __init__(self, filename, priority=500, **attributes):
        self.filename, self.priority, self.attributes = filename, priority, attributes


def test_an_inline_script_added_twice_is_kept_once():
    thebe = 'const THEBE_JS_URL = "x"'
    scripts = [_Js("doctools.js", 200), _Js(None, body=thebe), _Js("sphinx-thebe.js", **{"async": "async"})]
    scripts.append(_Js("", body=thebe))  # the copy Sphinx 7 adds from its registry
    scripts.append(_Js(None, body="const other = 1"))
    kept = ext.unique_scripts(scripts)
    assert [(s.filename, s.attributes.get("body")) for s in kept] == [
        ("doctools.js", None),
        (None, thebe),
        ("sphinx-thebe.js", None),
        (None, "const other = 1"),
    ]


def test_a_config_for_another_execution_mode_keeps_the_rest(tmp_path):
    config = build.book_config("off")
    assert config["execute"]["execute_notebooks"] == "off"
    path = Path(config["sphinx"]["local_extensions"]["mingle_book"])
    assert path.is_absolute() and (path / "mingle_book.py").is_file(), "the copy may live in another folder"
    assert config["repository"] == CONFIG["repository"] and config["title"] == CONFIG["title"]
    with pytest.raises(ValueError, match="execute must be one of"):
        build.book_config("sometimes")
    out = tmp_path / "cfg.yml"
    assert build.main(["config", "--execute", "force", "--out", str(out)]) == 0
    assert yaml.safe_load(out.read_text())["execute"]["execute_notebooks"] == "force"


def _kit(tmp_path: Path) -> Path:
    root = tmp_path / "repo"
    (root / "mingle" / "world").mkdir(parents=True)
    (root / "mingle" / "world" / "scenario.py").write_text("SPEED = 0.22\n")
    (root / "mingle" / "configs").mkdir()
    (root / "mingle" / "configs" / "config.yaml").write_text("seed: 0\n")
    (root / "_config.yml").write_text("title: t\n")
    (root / "notebooks").mkdir()
    (root / "notebooks" / "05_ctde.ipynb").write_text("{}")
    return root


def test_the_fingerprint_follows_the_kit_and_the_fast_switch_but_not_the_chapters(tmp_path):
    root = _kit(tmp_path)
    base = build.fingerprint(root, {})
    assert build.fingerprint(root, {}) == base
    (root / "notebooks" / "05_ctde.ipynb").write_text('{"cells": []}')  # the cache itself keys on chapters
    assert build.fingerprint(root, {}) == base
    pycache = root / "mingle" / "__pycache__"
    pycache.mkdir()
    (pycache / "x.cpython-311.pyc").write_bytes(b"\0")
    assert build.fingerprint(root, {}) == base, "byte code is no change"
    assert build.fingerprint(root, {"MINGLE_FAST": "1"}) != base
    (root / "mingle" / "configs" / "config.yaml").write_text("seed: 1\n")
    assert build.fingerprint(root, {}) != base
    (root / "mingle" / "configs" / "config.yaml").write_text("seed: 0\n")
    (root / "mingle" / "world" / "scenario.py").rename(root / "mingle" / "world" / "other.py")
    assert build.fingerprint(root, {}) != base, "a renamed module is a change"


def test_invalidate_clears_the_cache_only_when_the_kit_changed(tmp_path):
    root, out = _kit(tmp_path), tmp_path / "_build"
    cache = out / ".jupyter_cache"
    assert build.invalidate(out, root, {}) is True, "no stamp yet: start clean"
    cache.mkdir()
    (cache / "global.db").write_text("cached chapters")
    (out / ".doctrees").mkdir()
    (out / "html").mkdir()
    assert build.invalidate(out, root, {}) is False
    assert (cache / "global.db").is_file(), "an unchanged kit keeps every cached chapter"
    (root / "mingle" / "world" / "scenario.py").write_text("SPEED = 0.26\n")
    assert build.invalidate(out, root, {}) is True
    assert not cache.exists() and not (out / ".doctrees").exists(), "every chapter must run and be read again"
    assert (out / "html").is_dir(), "the pages stay until the build rewrites them"
    assert build.invalidate(out, root, {}) is False


def test_every_chapter_has_its_own_colab_button():
    url = browser.colab_url(CONFIG, "notebooks/05_ctde.html")
    repo = CONFIG["repository"]["url"].removeprefix("https://github.com/")
    branch = CONFIG["repository"]["branch"]
    assert url == f"https://colab.research.google.com/github/{repo}/blob/{branch}/notebooks/05_ctde.ipynb"
    assert browser.colab_url(CONFIG, "book/instructors.html") is None
    moved = {**CONFIG, "repository": {**CONFIG["repository"], "path_to_book": "docs/", "branch": "v0.2.0"}}
    assert browser.colab_url(moved, "notebooks/05_ctde.html").endswith("/blob/v0.2.0/docs/notebooks/05_ctde.ipynb")


def test_the_browser_test_visits_pages_and_maps_urls_to_files(tmp_path):
    for rel in ("index.html", "notebooks/05_ctde.html", "_static/x.html", "_sources/y.html", "search.html"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("<html></html>")
    assert browser.pages_of(tmp_path) == ["index.html", "notebooks/05_ctde.html", "search.html"]
    origin = "http://127.0.0.1:8000"
    assert browser.local_file(tmp_path, origin, f"{origin}/notebooks/05_ctde.html#ch5-ex1") == (
        tmp_path / "notebooks" / "05_ctde.html"
    )
    assert browser.local_file(tmp_path, origin, f"{origin}/notebooks/") == tmp_path / "notebooks" / "index.html"
    assert browser.local_file(tmp_path, origin, "https://github.com/mingle-rl/mingle") is None
