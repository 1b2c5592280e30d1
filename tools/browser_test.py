"""The built book in a real browser: headless Chromium driven by Playwright over every page.

    python tools/browser_test.py _build/browser/_build/html --screenshots _build/screenshots

(``make browser-test`` builds the book first.) The HTML is served on 127.0.0.1 from a
thread; requests anywhere else are refused, so the book must work offline. On every page:

* no console error and no uncaught exception, no local file missing (HTTP 4xx/5xx);
* every ``<img>`` loads (``naturalWidth > 0``), GIFs included;
* math is typeset: MathJax made ``mjx-container`` elements on pages with math, reported no
  error, and no raw TeX (``\\(``, ``$$``, ...) is left in the text outside code;
* every internal link resolves, to a file and, with a ``#fragment``, to an element of it;
* a chapter's Colab launch button opens that chapter's ``.ipynb`` under the repository,
  branch and ``path_to_book`` set in ``_config.yml``, a notebook this checkout holds;
* solutions: in the instructors' edition (``--edition instructors``, the default) every
  solution is folded when the page opens (a solution admonition, a "Show solution" code
  cell); in the students' edition (``--edition students``, ``make book-student``) no page
  has a solution at all (no solution admonition, no solution code, no "Show solution"
  toggle) and the notebook each Colab button opens has none either;
* every dropdown (solutions, exercises, "Show solution" code cells) opens when clicked;
* with ``--expect-figures`` (a build that ran the chapters), each chapter shows a figure.

and the search page finds "MAPPO". Noted, not failed: a cell output taller than two
screens, and a figure shrunk so far that its text is hard to read. A full-page screenshot
of each page, as a reader first sees it (dropdowns closed), goes to the screenshots folder
with ``report.json``. The report gives each page's weight: the bytes of the page and of
everything it loaded (images, scripts, styles, fonts). Exit status 1 when anything failed.

The browser is ``/usr/bin/chromium`` (Debian's ``chromium`` package) or ``$CHROMIUM``; the
browser Playwright would download is never used.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import sys
import threading
import time
from dataclasses import dataclass, field
from html.parser import HTMLParser
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import unquote, urlsplit

import yaml

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
VIEWPORT = {"width": 1280, "height": 900}
SEARCH_TERM = "MAPPO"
TALL_OUTPUT_PX = 2 * VIEWPORT["height"]  # a cell output taller than this floods the page (reported, not failed)
SHRUNK = 0.55  # a figure (100 dpi) shown below this share of its width has text too small to read (reported)
SKIP_DIRS = ("_static", "_sources", "_images", "_downloads")
EDITIONS = ("instructors", "students")
SOLUTION_CODE = "# BEGIN SOLUTION"  # the marker every code solution of the chapters carries

# Text nodes outside code that still hold TeX delimiters: MathJax did not typeset them.
RAW_TEX = r"\\\(|\\\)|\\\[|\\\]|\$\$|\\begin\{|\$\\[A-Za-z]"

IMAGES_JS = """async () => {
  const imgs = Array.from(document.images);
  for (const img of imgs) img.loading = "eager";
  await Promise.all(imgs.map((img) => img.complete ? null : new Promise((done) => {
    img.addEventListener("load", done); img.addEventListener("error", done); setTimeout(done, 15000);
  })));
  return imgs.map((img) => ({src: img.currentSrc || img.src, ok: img.complete && img.naturalWidth > 0,
                             width: img.naturalWidth, height: img.naturalHeight,
                             shown: Math.round(img.getBoundingClientRect().width)}));
}"""

MATH_JS = """(pattern) => {
  const raw = [];
  const skip = "pre, code, script, style, textarea, mjx-container, .highlight, .cell_output";
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  const re = new RegExp(pattern);
  while (walker.nextNode()) {
    const node = walker.currentNode;
    if (node.parentElement && node.parentElement.closest(skip)) continue;
    const m = node.textContent.match(re);
    if (m) raw.push(node.textContent.slice(Math.max(0, m.index - 30), m.index + 40).trim());
  }
  return {math: document.querySelectorAll("span.math, div.math").length,
          typeset: document.querySelectorAll("mjx-container").length,
          errors: Array.from(document.querySelectorAll("mjx-merror")).map((e) => e.textContent.slice(0, 80)),
          raw: raw.slice(0, 5)};
}"""

OUTPUTS_JS = """(limit) => Array.from(document.querySelectorAll(".cell_output"))
  .map((o, i) => ({index: i, height: Math.round(o.getBoundingClientRect().height)}))
  .filter((o) => o.height > limit)"""

# Solutions on a page: sphinx-exercise's solution admonitions, code cells or literal blocks with
# solution code, myst-nb's "Show solution" toggles; each with whether it shows when the page opens.
SOLUTIONS_JS = """(marker) => {
  // a closed <details> keeps its content laid out (content-visibility), so its size says nothing
  const folded = (e) => { const d = e.closest("details"); return d && !d.open && !e.closest("summary"); };
  const shown = (e) => !folded(e) && e.checkVisibility({visibilityProperty: true})
    && e.getBoundingClientRect().height > 0;
  const out = [];
  document.querySelectorAll(".solution").forEach((el) => {
    const title = el.querySelector(":scope > .admonition-title");
    const body = Array.from(el.children).filter((c) => !c.classList.contains("admonition-title"));
    const open = !el.classList.contains("toggle-hidden") && body.some(shown);
    out.push({kind: "solution", label: title ? title.innerText.trim().slice(0, 60) : "?", open: open});
  });
  document.querySelectorAll("pre").forEach((pre) => {
    if (pre.textContent.includes(marker)) {
      const label = pre.textContent.trim().split("\\n")[0].slice(0, 60);
      out.push({kind: "solution code", label: label, open: shown(pre)});
    }
  });
  document.querySelectorAll("summary").forEach((t) => {
    if (t.textContent.includes("Show solution")) out.push({kind: "toggle", label: "Show solution", open: false});
  });
  return out;
}"""

LINKS_JS = """() => Array.from(document.querySelectorAll("a[href]")).map((a) => a.href)"""

# Each dropdown: a <details> (myst-nb's hidden cells) or a sphinx-togglebutton admonition.
DROPDOWNS_JS = """() => {
  const out = [];
  document.querySelectorAll("details").forEach((d, i) => {
    d.dataset.btIndex = "d" + i;
    out.push({kind: "details", key: "d" + i, label: (d.querySelector("summary") || d).innerText.trim().slice(0, 60)});
  });
  document.querySelectorAll(".admonition.dropdown, .admonition.toggle").forEach((a, i) => {
    a.dataset.btIndex = "a" + i;
    const title = a.querySelector(":scope > .admonition-title");
    out.push({kind: "admonition", key: "a" + i, label: title ? title.innerText.trim().slice(0, 60) : "?"});
  });
  return out;
}"""

OPENED_JS = """(key) => {
  const el = document.querySelector(`[data-bt-index="${key}"]`);
  const visible = (e) => e.getBoundingClientRect().height > 0 && getComputedStyle(e).visibility !== "hidden";
  if (el.tagName === "DETAILS") {
    const body = Array.from(el.children).filter((c) => c.tagName !== "SUMMARY");
    return el.open && body.some(visible);
  }
  const body = Array.from(el.children).filter((c) => !c.classList.contains("admonition-title"));
  return !el.classList.contains("toggle-hidden") && body.length > 0 && body.some(visible);
}"""


class _Quiet(SimpleHTTPRequestHandler):
    def log_message(self, *args):  # the report says what matters
        pass


class _Ids(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name in ("id", "name") and value:
                self.ids.add(value)


@dataclass
class PageResult:
    page: str
    failures: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    bytes: int = 0
    assets: dict[str, int] = field(default_factory=dict)
    images: int = 0
    math: int = 0
    links: int = 0
    dropdowns: int = 0
    seconds: float = 0.0


def pages_of(html: Path) -> list[str]:
    """Every HTML page of the site, relative to its root, in a stable order."""
    pages = []
    for path in sorted(html.rglob("*.html")):
        rel = path.relative_to(html).as_posix()
        if not rel.startswith(SKIP_DIRS):
            pages.append(rel)
    return pages


def launched_notebook(config: dict, page: str) -> str | None:
    """The repository path of the notebook a chapter page's launch buttons open (None: not a chapter).

    sphinx-book-theme builds it as ``{path_to_book}/{page}.ipynb``: the students' edition
    sets ``path_to_book`` to the folder of the student notebooks.
    """
    if not page.startswith("notebooks/"):
        return None
    prefix = (config["repository"].get("path_to_book") or "").strip("/")
    notebook = page.removesuffix(".html") + ".ipynb"
    return f"{prefix}/{notebook}" if prefix else notebook


def colab_url(config: dict, page: str) -> str | None:
    """The Colab launch URL a chapter page must carry, from ``_config.yml`` (None: not a chapter)."""
    path = launched_notebook(config, page)
    if path is None:
        return None
    repo = config["repository"]
    owner_repo = urlsplit(repo["url"]).path.strip("/").removesuffix(".git")
    base = config.get("launch_buttons", {}).get("colab_url", "https://colab.research.google.com").rstrip("/")
    return f"{base}/github/{owner_repo}/blob/{repo.get('branch', 'main')}/{path}"


def notebook_problem(path: Path, edition: str) -> str | None:
    """What is wrong with the notebook a launch button opens, if anything: missing, or (students') a solution."""
    if not path.is_file():
        return f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path} is not in the checkout"
    if edition == "students":
        nb = json.loads(path.read_text())
        sources = ["".join(c["source"]) for c in nb["cells"]]
        if any(SOLUTION_CODE in text or "<!-- solution " in text for text in sources):
            return f"{path.name} holds a solution, but it is what the students' edition opens"
    return None


def local_file(html: Path, origin: str, url: str) -> Path | None:
    """The file under ``html`` that a same-origin ``url`` names (None for other origins)."""
    parts = urlsplit(url)
    if f"{parts.scheme}://{parts.netloc}" != origin:
        return None
    path = html / unquote(parts.path).lstrip("/")
    return path / "index.html" if path.is_dir() else path


class BrowserTest:
    def __init__(
        self,
        html: Path,
        shots: Path,
        config: dict,
        origin: str,
        expect_figures: bool = False,
        edition: str = "instructors",
    ):
        if edition not in EDITIONS:
            raise ValueError(f"edition must be one of {', '.join(EDITIONS)}, not {edition!r}")
        self.html, self.shots, self.config, self.origin = html, shots, config, origin
        self.expect_figures, self.edition = expect_figures, edition
        self._ids: dict[Path, set[str]] = {}

    def ids(self, path: Path) -> set[str]:
        if path not in self._ids:
            parser = _Ids()
            parser.feed(path.read_text(errors="replace"))
            self._ids[path] = parser.ids
        return self._ids[path]

    def check_links(self, result: PageResult, hrefs: list[str]) -> None:
        seen = set()
        for href in hrefs:
            parts = urlsplit(href)
            if parts.scheme not in ("http", "https") or href in seen:
                continue
            seen.add(href)
            target = local_file(self.html, self.origin, href)
            if target is None:
                continue  # another site: not fetched (the book must work offline)
            result.links += 1
            shown = href.removeprefix(self.origin)
            if not target.is_file():
                result.failures.append(f"broken link: {shown} (no such file)")
            elif parts.fragment and target.suffix == ".html" and unquote(parts.fragment) not in self.ids(target):
                result.failures.append(f"broken link: {shown} (no element with that id)")

    def check_page(self, page, rel: str) -> PageResult:
        result, started = PageResult(rel), time.monotonic()
        errors: list[str] = []
        requested: dict[str, None] = {}

        def on_console(msg):
            if msg.type == "error":
                errors.append(f"console error: {msg.text[:300]}")

        def on_response(response):
            url = response.url.split("#")[0]
            requested[url] = None
            if response.status >= 400:
                errors.append(f"HTTP {response.status}: {url.removeprefix(self.origin)}")

        page.on("console", on_console)
        page.on("pageerror", lambda exc: errors.append(f"uncaught exception: {str(exc)[:300]}"))
        page.on("response", on_response)
        page.on("requestfailed", lambda req: errors.append(f"request failed: {req.url[:200]} ({req.failure})"))
        try:
            page.goto(f"{self.origin}/{rel}", wait_until="load", timeout=60_000)
            try:
                page.wait_for_load_state("networkidle", timeout=20_000)
            except Exception:
                result.warnings.append("the network did not go idle within 20 s")

            images = page.evaluate(IMAGES_JS)
            result.images = len(images)
            for img in images:
                if not img["ok"]:
                    result.failures.append(f"image did not load: {img['src'].removeprefix(self.origin)}")
                elif img["shown"] and img["width"] > 1000 and img["shown"] < SHRUNK * img["width"]:
                    name = img["src"].removeprefix(self.origin).rsplit("/", 1)[-1][:16]
                    scale = img["shown"] / img["width"]
                    result.warnings.append(
                        f"figure {name}... is {img['width']} px wide, shown at {img['shown']} px ({scale:.0%}): "
                        f"10-point text in it is about {10 * 100 / 72 * scale:.0f} px tall"
                    )

            if self.expect_figures and colab_url(self.config, rel) and not page.locator(".cell_output img").count():
                result.failures.append("no figure in the cell outputs: did the chapter run (and not under MPLBACKEND)?")
            self.check_math(page, result)
            for tall in page.evaluate(OUTPUTS_JS, TALL_OUTPUT_PX):
                result.warnings.append(f"cell output {tall['index']} is {tall['height']} px tall")
            self.check_links(result, page.evaluate(LINKS_JS))
            self.check_colab(page, result)
            self.check_solutions(page, result)

            shot = self.shots / (rel.removesuffix(".html").replace("/", "__") + ".png")
            page.screenshot(path=str(shot), full_page=True)
            self.check_dropdowns(page, result)
            page.wait_for_timeout(300)  # late console errors from what the clicks started
        except Exception as exc:  # a page that cannot be driven is a failure, not a crash of the run
            result.failures.append(f"could not check the page: {type(exc).__name__}: {str(exc)[:300]}")
        result.failures[:0] = errors
        for url in requested:
            path = local_file(self.html, self.origin, url.split("?")[0])
            if path is not None and path.is_file():
                result.assets[path.relative_to(self.html).as_posix()] = path.stat().st_size
        result.bytes = sum(result.assets.values())
        result.seconds = time.monotonic() - started
        return result

    def check_math(self, page, result: PageResult) -> None:
        if page.locator("span.math, div.math").count():
            try:
                page.wait_for_function(
                    "() => window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=30_000
                )
                page.evaluate("() => MathJax.startup.promise.then(() => true)")
            except Exception:
                result.failures.append("math on the page, but MathJax did not start (is it served locally?)")
                return
        info = page.evaluate(MATH_JS, RAW_TEX)
        result.math = info["typeset"]
        if info["math"] and not info["typeset"]:
            result.failures.append(f"{info['math']} math elements, none typeset by MathJax (no mjx-container)")
        for err in info["errors"]:
            result.failures.append(f"MathJax error: {err}")
        for raw in info["raw"]:
            result.failures.append(f"raw TeX left in the text: ...{raw}...")

    def check_colab(self, page, result: PageResult) -> None:
        expected = colab_url(self.config, result.page)
        if expected is None:
            return
        hrefs = page.eval_on_selector_all('a[href*="colab.research.google.com"]', "(as) => as.map((a) => a.href)")
        found = sorted(set(hrefs))
        if found != [expected]:
            result.failures.append(f"Colab launch button: expected {expected}, found {found or 'none'}")
        problem = notebook_problem(ROOT / launched_notebook(self.config, result.page), self.edition)
        if problem:
            result.failures.append(f"Colab launch button: {problem}")

    def check_solutions(self, page, result: PageResult) -> None:
        """Instructors' edition: every solution folded on opening; students': none at all."""
        for item in page.evaluate(SOLUTIONS_JS, SOLUTION_CODE):
            what = f"{item['kind']} {item['label']!r}"
            if self.edition == "students":
                result.failures.append(f"a solution in the students' edition: {what}")
            elif item["open"]:
                result.failures.append(f"a solution shown unfolded when the page opens: {what}")

    def check_dropdowns(self, page, result: PageResult) -> None:
        for item in page.evaluate(DROPDOWNS_JS):
            result.dropdowns += 1
            selector = f'[data-bt-index="{item["key"]}"]'
            handle = selector + (" > summary" if item["kind"] == "details" else " > .admonition-title")
            try:
                page.locator(handle).first.click(timeout=5_000)
                page.wait_for_function(OPENED_JS, arg=item["key"], timeout=5_000)
            except Exception:
                result.failures.append(f"dropdown did not open when clicked: {item['label']!r}")

    def check_search(self, page) -> PageResult:
        result, started = PageResult(f"search.html?q={SEARCH_TERM}"), time.monotonic()
        errors: list[str] = []
        page.on("pageerror", lambda exc: errors.append(f"uncaught exception: {str(exc)[:300]}"))
        try:
            page.goto(f"{self.origin}/search.html?q={SEARCH_TERM}", wait_until="load", timeout=60_000)
            hits = page.locator("#search-results ul.search li")
            hits.first.wait_for(timeout=60_000)
            result.links = hits.count()
            page.screenshot(path=str(self.shots / "search.png"), full_page=False)
        except Exception as exc:
            result.failures.append(f"the search page found nothing for {SEARCH_TERM!r} ({type(exc).__name__})")
        result.failures[:0] = errors
        result.seconds = time.monotonic() - started
        return result


def serve(html: Path) -> tuple[ThreadingHTTPServer, str]:
    server = ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(html)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}"


def _kb(n: int) -> str:
    return f"{n / 1e6:.2f} MB" if n >= 1e6 else f"{n / 1e3:.0f} kB"


def report(results: list[PageResult], out=sys.stdout) -> int:
    failures = sum(len(r.failures) for r in results)
    pages = [r for r in results if not r.page.startswith("search.html?")]
    print(f"browser test: {len(pages)} pages and the search, {failures} failures", file=out)
    width = max(len(r.page) for r in results)
    print(f"  {'page':<{width}}  {'weight':>9}  images  math  links  dropdowns", file=out)
    for r in results:
        mark = "FAIL" if r.failures else "ok"
        counts = f"{r.images:>6}  {r.math:>4}  {r.links:>5}  {r.dropdowns:>9}"
        print(f"  {r.page:<{width}}  {_kb(r.bytes):>9}  {counts}  {mark}", file=out)
    if pages:
        heaviest = max(pages, key=lambda r: r.bytes)
        top = sorted(heaviest.assets.items(), key=lambda kv: -kv[1])[:5]
        print(f"largest page weight: {heaviest.bytes} bytes ({_kb(heaviest.bytes)}), {heaviest.page}", file=out)
        print("  of which: " + ", ".join(f"{name} {_kb(size)}" for name, size in top), file=out)
    for r in results:
        for line in r.failures:
            print(f"FAIL {r.page}: {line}", file=out)
    for r in results:
        for line in r.warnings:
            print(f"note {r.page}: {line}", file=out)
    return failures


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("html", type=Path, help="the built site, e.g. _build/browser/_build/html")
    parser.add_argument("--screenshots", type=Path, default=ROOT / "_build" / "screenshots")
    parser.add_argument("--config", type=Path, default=ROOT / "_config.yml", help="the book's _config.yml")
    parser.add_argument("--pages", nargs="*", help="only these pages (paths relative to the site)")
    parser.add_argument(
        "--edition", choices=EDITIONS, default="instructors", help="which edition the site is (see the module doc)"
    )
    parser.add_argument(
        "--expect-figures", action="store_true", help="the chapters ran: each chapter page must show a figure"
    )
    args = parser.parse_args(argv)

    html = args.html.resolve()
    if not (html / "index.html").is_file():
        print(f"no built book at {html} (run `make browser-test`, which builds it)", file=sys.stderr)
        return 2
    if not Path(CHROMIUM).is_file():
        print(f"no Chromium at {CHROMIUM}: apt-get install -y chromium (or set CHROMIUM)", file=sys.stderr)
        return 2
    from playwright.sync_api import sync_playwright

    config = yaml.safe_load(args.config.read_text())
    args.screenshots.mkdir(parents=True, exist_ok=True)
    for old in args.screenshots.glob("*.png"):
        old.unlink()
    server, origin = serve(html)
    results: list[PageResult] = []
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True)
            version = browser.version

            def fresh_page():
                # a first visit every time (empty storage and cache), offline: anything not
                # served from the book itself is refused, and then reported
                context = browser.new_context(viewport=VIEWPORT)
                context.route(
                    "**/*", lambda route: route.continue_() if route.request.url.startswith(origin) else route.abort()
                )
                return context.new_page()

            test = BrowserTest(html, args.screenshots, config, origin, args.expect_figures, args.edition)
            for rel in args.pages or pages_of(html):
                page = fresh_page()
                results.append(test.check_page(page, rel))
                page.context.close()
            page = fresh_page()
            results.append(test.check_search(page))
            page.context.close()
            browser.close()
    finally:
        server.shutdown()
    print(f"Chromium {version}, {html} ({args.edition}' edition)")
    failures = report(results)
    (args.screenshots / "report.json").write_text(
        json.dumps([r.__dict__ for r in results], indent=1, sort_keys=True) + "\n"
    )
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
