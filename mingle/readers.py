"""Reader notebooks: the chapters' MyST sources turned into notebooks that Jupyter and Colab show readably.

The book is built from ``notebooks/NN_name.md`` (MyST Markdown, jupytext's ``myst`` format).
Jupyter and Colab render plain Markdown only, so a notebook made from that source as it is
shows ``{result}`...```, ``:::{exercise}`` and ``{cite}`...``` as literal text. This module
rewrites the Markdown cells into what the book shows, in plain Markdown (code cells are not
touched, their tags and metadata included):

* ``{result}`name:path:fmt``` -> the number, read from ``mingle/results`` as the book reads it
  (:func:`mingle.judging.quote`);
* ``{glue:text}`name``` -> the stand-in :data:`GLUE_STAND_IN`: the value is computed by the
  chapter's own cells when the reader runs them, so no number could be right here (the
  book's cached run measured another machine's run);
* ``:::{exercise}`` -> ``**Exercise 5.1** (Difficulty: ...)`` and the body as a quote block,
  numbered per chapter as the book numbers them;
* ``:::{solution} label`` -> ``**Solution to Exercise 5.1**`` and its content, between the
  HTML comments :data:`SOLUTION_START` / :data:`SOLUTION_END` (invisible when rendered), so
  that :mod:`mingle.students` can cut or fold it;
* admonitions (``:::{admonition} Title``, ``:::{note}``, ...) -> a quote block with a bold title
  (one with ``:class: dropdown``, folded in the book, a closed ``<details>`` toggle);
* ``{numref}``, ``{ref}``, ``{doc}`` -> "Exercise 5.1", a section's title, "Chapter 5" (a link
  when the book's address is known, ``html.baseurl`` in ``_config.yml``);
* ``{cite}`` -> "(Yu et al., 2022)" and ``{cite:t}`` -> "Yu et al. (2022)", from the bibliography;
* ``{term}`` and other text roles -> their text; ``(label)=`` targets and ``%`` comments -> removed.

``tools/reader_notebooks.py`` (``make notebooks``) writes ``notebooks/*.ipynb`` this way, and a
test checks that the committed ones are current.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path, PurePosixPath
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CHAPTER = re.compile(r"^(\d+)_")
GLUE_STAND_IN = "*(the value computed by the cell above)*"
EXERCISE_MARK = "<!-- exercise {label} -->"
SOLUTION_START = "<!-- solution {label} -->"
SOLUTION_END = "<!-- end solution -->"

# what is left of MyST in a reader notebook: a role, a directive fence, a target
MYST_ROLE = re.compile(r"\{[A-Za-z][\w:.+-]*\}`")
MYST_DIRECTIVE = re.compile(r"^[ \t]*(?:`{3,}|:{3,})[ \t]*\{", re.MULTILINE)
MYST_TARGET = re.compile(r"^[ \t]*\([\w.:-]+\)=[ \t]*$", re.MULTILINE)

_FENCE = re.compile(r"^(?P<indent>[ \t]*)(?P<fence>`{3,}|:{3,}|~{3,})[ \t]*(?:\{(?P<name>[\w:.+-]+)\})?(?P<arg>.*)$")
_OPTION = re.compile(r"^:(?P<key>[\w-]+):[ \t]*(?P<value>.*)$")
_COMMENT = re.compile(r"^%")
_HEADING = re.compile(r"^#{1,6}[ \t]+(?P<title>.+?)[ \t]*#*[ \t]*$")
_DIFFICULTY = re.compile(r"^\*\*Difficulty:?\*\*:?[ \t]*(?P<text>.+)$")
_INLINE = re.compile(
    r"(?P<role>\{(?P<name>[A-Za-z][\w:.+-]*)\}(?P<tick>`+)(?P<content>.+?)(?<!`)(?P=tick)(?!`))"
    r"|(?P<code>(?P<ctick>`+).+?(?<!`)(?P=ctick)(?!`))",
    re.DOTALL,
)
_EXPLICIT = re.compile(r"^(?P<text>.*?)\s*<(?P<target>[^<>]+)>$", re.DOTALL)
_CODE_DIRECTIVES = {"code-cell", "code-block", "code", "sourcecode"}
_ADMONITIONS = {
    "note": "Note",
    "tip": "Tip",
    "hint": "Hint",
    "important": "Important",
    "warning": "Warning",
    "caution": "Caution",
    "attention": "Attention",
    "danger": "Danger",
    "error": "Error",
    "seealso": "See also",
    "todo": "To do",
}


def leftover_myst(text: str) -> list[str]:
    """The MyST roles, directive fences and targets in ``text`` (empty for a reader's Markdown)."""
    found = [m.group(0) for m in MYST_ROLE.finditer(text)]
    found += [m.group(0).strip() for m in MYST_DIRECTIVE.finditer(text)]
    found += [m.group(0).strip() for m in MYST_TARGET.finditer(text)]
    return found


def chapter_number(docname: str) -> int | None:
    """The chapter of a page, from its file name's numeric prefix ("notebooks/05_ctde" -> 5)."""
    m = CHAPTER.match(PurePosixPath(docname).name)
    return int(m.group(1)) if m else None


# --- what references point to ------------------------------------------------------------


@dataclass(frozen=True)
class Target:
    kind: str  # "exercise", "section", "figure"
    docname: str
    title: str  # "Exercise 5.1", a section's title, "Figure 3"
    number: str = ""  # "5.1", "3"; empty for a section


@dataclass
class Index:
    """Every label the book's pages define (exercises, sections, figures) and each page's title."""

    targets: dict[str, Target] = field(default_factory=dict)
    titles: dict[str, str] = field(default_factory=dict)
    figures: int = 0  # figures are numbered through the book, in page order

    def add_page(self, docname: str, text: str) -> None:
        chapter, exercises, pending = chapter_number(docname), 0, []
        for line, directive in _scan(text):
            if directive is not None:
                name, options = directive
                if name == "exercise":
                    exercises += 1
                    number = _exercise_number(chapter, exercises)
                    if options.get("label"):
                        self.targets[options["label"].lower()] = Target(
                            "exercise", docname, f"Exercise {number}", number
                        )
                elif name == "figure":
                    self.figures += 1
                    if options.get("name"):
                        number = str(self.figures)
                        self.targets[options["name"].lower()] = Target("figure", docname, f"Figure {number}", number)
                continue
            target, heading = MYST_TARGET.match(line), _HEADING.match(line)
            if target:
                pending.append(line.strip()[1:-2])
            elif heading:
                title = _plain(heading["title"])
                self.titles.setdefault(docname, title)
                for label in pending:
                    self.targets[label.lower()] = Target("section", docname, title)
                pending = []
            elif line.strip():
                pending = []

    @classmethod
    def of_pages(cls, pages: dict[str, str]) -> Index:
        """The index of ``{docname: MyST text}``, in reading order."""
        index = cls()
        for docname, text in pages.items():
            index.add_page(docname, text)
        return index


def _exercise_number(chapter: int | None, k: int) -> str:
    return f"{chapter}.{k}" if chapter is not None else str(k)


def _scan(text: str):
    """(line, None) for the lines outside code, (line, (directive, options)) for each opening fence."""
    lines, i, closings = text.split("\n"), 0, set()
    while i < len(lines):
        if i in closings:  # the end of a directive whose body was scanned
            i += 1
            continue
        m = _FENCE.match(lines[i])
        if not m:
            yield lines[i], None
            i += 1
            continue
        end = _close(lines, i, m["fence"])
        name = m["name"]
        if name and name not in _CODE_DIRECTIVES:
            options, _ = _options([line[len(m["indent"]) :] for line in lines[i + 1 : end]])
            yield lines[i], (name, options)
            closings.add(end)
            i += 1  # the body is scanned too: directives nest
        else:
            i = end + 1  # code: skipped


def _close(lines: list[str], start: int, fence: str) -> int:
    """The index of the line closing the fence opened at ``start`` (``len(lines)`` if none)."""
    closing = re.compile(rf"^[ \t]*{re.escape(fence[0])}{{{len(fence)},}}[ \t]*$")
    for j in range(start + 1, len(lines)):
        if closing.match(lines[j]):
            return j
    return len(lines)


def _options(body: list[str]) -> tuple[dict[str, str], list[str]]:
    """A directive's options (``:key: value`` lines or a ``---`` YAML block) and the rest of its body."""
    if body and body[0].strip() == "---":
        end = next((i for i, line in enumerate(body[1:], 1) if line.strip() == "---"), None)
        if end is not None:
            import yaml

            options = yaml.safe_load("\n".join(body[1:end])) or {}
            return {str(k): str(v) for k, v in options.items()}, body[end + 1 :]
    options, i = {}, 0
    while i < len(body) and (m := _OPTION.match(body[i])):
        options[m["key"]] = m["value"].strip()
        i += 1
    return options, body[i:]


def _plain(markdown: str) -> str:
    """A heading's text without inline markup (emphasis, code, links)."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", markdown)
    return re.sub(r"[*_`]", "", text).strip()


# --- the bibliography ---------------------------------------------------------------------


@dataclass(frozen=True)
class Reference:
    authors: str  # "Yu et al.", "Ng and Harada", "Tan"
    year: str


def read_bibliography(paths: list[Path]) -> dict[str, Reference]:
    """``{key: Reference}`` from BibTeX files, author names as the book's author_year style cites them."""
    from pybtex.database import parse_file

    out = {}
    for path in paths:
        for key, entry in parse_file(str(path)).entries.items():
            people = entry.persons.get("author") or entry.persons.get("editor") or []
            names = [_latex_to_text(" ".join(p.prelast_names + p.last_names)) for p in people]
            if len(names) > 2:
                authors = f"{names[0]} et al."
            else:
                authors = " and ".join(names) or _latex_to_text(entry.fields.get("title", key))
            out[key] = Reference(authors, _latex_to_text(entry.fields.get("year", "n.d.")))
    return out


def _latex_to_text(latex: str) -> str:
    import codecs

    import latexcodec  # noqa: F401  (registers the "ulatex" codec; pybtex depends on it)

    return codecs.decode(latex, "ulatex").replace("{", "").replace("}", "").strip()


# --- the conversion -------------------------------------------------------------------------


@dataclass
class Context:
    """What converting one page needs: where it is, the book's labels, the bibliography."""

    docname: str
    index: Index = field(default_factory=Index)
    bibliography: dict[str, Reference] = field(default_factory=dict)
    base_url: str | None = None  # where the book is hosted: references become links
    glue: dict[str, str] = field(default_factory=dict)  # values an executed copy's cells glued
    exercises: int = 0  # exercises met so far on the page

    @property
    def chapter(self) -> int | None:
        return chapter_number(self.docname)


def convert_markdown(text: str, ctx: Context) -> str:
    """One Markdown cell's MyST, as plain Markdown (``ctx`` counts the page's exercises)."""
    lines, out, prose, i = text.split("\n"), [], [], 0

    def flush():
        if prose:
            out.extend(convert_inline("\n".join(prose), ctx).split("\n"))
            prose.clear()

    while i < len(lines):
        line = lines[i]
        m = _FENCE.match(line)
        if m:
            flush()
            end = _close(lines, i, m["fence"])
            indent, name, arg = m["indent"], m["name"], m["arg"].strip()
            body = [b[len(indent) :] if b.startswith(indent) else b.lstrip() for b in lines[i + 1 : end]]
            if name is None:  # a code block: as it is
                out.extend(lines[i : end + 1])
            elif name in _CODE_DIRECTIVES:
                _, code = _options(body)
                out.extend(indent + b for b in ["```" + arg, *code, "```"])
            else:
                options, content = _options(body)
                rendered = _directive(name, arg, options, "\n".join(content), ctx)
                out.extend((indent + b if b else b) for b in rendered.split("\n"))
            i = end + 1
            continue
        if MYST_TARGET.match(line) or _COMMENT.match(line):
            i += 1  # a target's anchor is the book's; a comment is the author's
            continue
        prose.append(line)
        i += 1
    flush()
    return "\n".join(out)


def _quote(markdown: str) -> str:
    return "\n".join(f"> {line}" if line.strip() else ">" for line in markdown.strip("\n").split("\n"))


def _directive(name: str, arg: str, options: dict[str, str], body: str, ctx: Context) -> str:
    if name == "exercise":
        ctx.exercises += 1
        number = _exercise_number(ctx.chapter, ctx.exercises)
        lines = body.strip("\n").split("\n")
        at = next((j for j, line in enumerate(lines) if _DIFFICULTY.match(line.strip())), None)
        difficulty = _DIFFICULTY.match(lines[at].strip()) if at is not None else None
        if at is not None:  # the difficulty line goes to the heading, wherever the body has it
            lines = lines[:at] + lines[at + 1 :]
        head = f"**Exercise {number}**"
        if arg:
            head += f" ({convert_inline(arg, ctx)})"
        if difficulty:
            head += f" (Difficulty: {convert_inline(difficulty['text'], ctx)})"
        mark = EXERCISE_MARK.format(label=options.get("label", "-"))
        content = convert_markdown("\n".join(lines), ctx).strip("\n")
        return f"{mark}\n{head}\n\n{_quote(content)}" if content else f"{mark}\n{head}"
    if name == "solution":
        target = ctx.index.targets.get(arg.lower())
        what = target.title if target else (f"Exercise {arg}" if arg else "the exercise")
        content = convert_markdown(body, ctx).strip("\n")
        return f"{SOLUTION_START.format(label=arg)}\n**Solution to {what}**\n\n{content}\n\n{SOLUTION_END}"
    if name == "admonition" or name in _ADMONITIONS:
        title = convert_inline(arg, ctx) if name == "admonition" or arg else _ADMONITIONS[name]
        content = convert_markdown(body, ctx).strip("\n")
        if "dropdown" in options.get("class", "").split():  # folded in the book: a closed toggle here
            return f"<details>\n<summary>{title}</summary>\n\n{content}\n\n</details>"
        return _quote(f"**{title}**\n\n{content}" if content else f"**{title}**")
    if name in ("figure", "image"):
        alt = options.get("alt", "")
        caption = convert_markdown(body, ctx).strip("\n")
        image = f"![{alt or _plain(caption)}]({arg})"
        figure = ctx.index.targets.get(options.get("name", "").lower()) if name == "figure" else None
        if figure and caption:
            caption = f"{figure.title}: {caption}"
        return f"{image}\n\n*{caption}*" if caption else image
    if name == "math":
        return f"$$\n{body.strip()}\n$$"
    content = convert_markdown(body, ctx).strip("\n")  # any other directive: its content
    if arg:
        return _quote(f"**{convert_inline(arg, ctx)}**\n\n{content}" if content else f"**{arg}**")
    return content


def convert_inline(text: str, ctx: Context) -> str:
    """``text`` with every role replaced by what the book shows; code spans are left alone."""

    def replace(m: re.Match) -> str:
        return m["code"] if m["code"] else _role(m["name"], m["content"], ctx)

    return _INLINE.sub(replace, text)


def _explicit(content: str) -> tuple[str | None, str]:
    """``"text <target>"`` -> ("text", "target"); ``"target"`` -> (None, "target")."""
    m = _EXPLICIT.match(content.strip())
    return (m["text"], m["target"].strip()) if m else (None, content.strip())


def _role(name: str, content: str, ctx: Context) -> str:
    if name == "result":
        from mingle.judging import quote

        return quote(content)
    if name.startswith("glue"):
        # The chapter's own cells compute the value when the reader runs them, so a reader
        # notebook has no number to quote and shows GLUE_STAND_IN; an executed copy (the book's
        # download) has the value its run glued (ctx.glue, see glued_values).
        key, _, spec = content.strip().partition(":")
        return _glued(ctx.glue[key], spec) if key in ctx.glue else GLUE_STAND_IN
    if name.startswith("cite"):
        return _cite(name, content, ctx)
    if name in ("numref", "ref"):
        text, label = _explicit(content)
        target = ctx.index.targets.get(label.lower())
        if target is None:
            raise ValueError(f"{ctx.docname}: {{{name}}}`{content}` names no label the book defines")
        if text is None:
            shown = target.title
        elif name == "numref":
            shown = text.replace("%s", target.number).replace("{number}", target.number).replace("{name}", target.title)
        else:
            shown = text
        return _link(shown, target.docname, label, ctx)
    if name == "doc":
        text, path = _explicit(content)
        docname = _docname(path, ctx.docname)
        if text is None:
            chapter = chapter_number(docname)
            text = f"Chapter {chapter}" if chapter is not None else ctx.index.titles.get(docname, docname)
        return _link(text, docname, None, ctx)
    if name == "math":
        return f"${content}$"
    if name in ("sub", "sup", "kbd"):
        return f"<{name}>{content}</{name}>"
    if name == "download":
        text, path = _explicit(content)
        return f"[{text or PurePosixPath(path).name}]({path})"
    text, _ = _explicit(content)  # {term}, {abbr}, {index} and the like: the words themselves
    return text if text is not None else content


def _glued(value: str, spec: str) -> str:
    import ast

    try:
        return format(ast.literal_eval(value), spec)
    except (ValueError, SyntaxError, TypeError):
        return value


def glued_values(nb: dict) -> dict[str, str]:
    """``{name: text/plain}`` of every value an executed notebook's cells glued (myst-nb's glue)."""
    out = {}
    for cell in nb["cells"]:
        for output in cell.get("outputs", []):
            record = (output.get("metadata") or {}).get("scrapbook") or {}
            prefix = record.get("mime_prefix", "")  # "application/papermill.record/" when not displayed
            name, text = record.get("name"), (output.get("data") or {}).get(prefix + "text/plain")
            if name and text is not None:
                out[name] = "".join(text) if isinstance(text, list) else text
    return out


def _cite(name: str, content: str, ctx: Context) -> str:
    refs = []
    for key in (k.strip() for k in content.split(",") if k.strip()):
        if key not in ctx.bibliography:
            raise ValueError(f"{ctx.docname}: {{{name}}}`{content}`: {key!r} is not in the bibliography")
        refs.append(ctx.bibliography[key])
    style = name.partition(":")[2]
    if style in ("t", "ts"):
        return ", ".join(f"{r.authors} ({r.year})" for r in refs)
    if style in ("author", "authors"):
        return ", ".join(r.authors for r in refs)
    if style == "year":
        return ", ".join(r.year for r in refs)
    return "(" + "; ".join(f"{r.authors}, {r.year}" for r in refs) + ")"


def _docname(path: str, current: str) -> str:
    path = path.removesuffix(".md").removesuffix(".ipynb")
    if path.startswith("/"):
        return path.lstrip("/")
    parts: list[str] = []
    for part in PurePosixPath(current).parent.joinpath(path).parts:
        if part == "..":
            parts = parts[:-1]
        elif part != ".":
            parts.append(part)
    return "/".join(parts)


def _link(text: str, docname: str, anchor: str | None, ctx: Context) -> str:
    if not ctx.base_url:
        return text
    url = f"{ctx.base_url.rstrip('/')}/{docname}.html" + (f"#{anchor}" if anchor else "")
    return f"[{text}]({url})"


# --- notebooks --------------------------------------------------------------------------------


def _text(cell: dict) -> str:
    source = cell["source"]
    return "".join(source) if isinstance(source, list) else source


def has_myst(nb: dict) -> bool:
    """Whether any Markdown cell of ``nb`` still holds MyST (a role, a directive, a target)."""
    return any(leftover_myst(_text(c)) for c in nb["cells"] if c["cell_type"] == "markdown")


def reader_cells(nb: dict, ctx: Context) -> list[dict]:
    """``nb``'s cells with every Markdown cell converted; code and raw cells as they are."""
    cells = []
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown":
            cell = {**cell, "source": convert_markdown(_text(cell), ctx)}
        cells.append(cell)
    return cells


def reader_notebook(nb: dict, docname: str, book: Book | None = None) -> dict:
    """A reader's copy of ``nb`` (an ``.ipynb`` dict in MyST): its Markdown converted, its code as it is.

    ``docname`` ("notebooks/05_ctde") numbers its exercises. ``book`` adds the book's other
    labels and its bibliography; without it, only the notebook's own labels resolve and a
    citation fails.
    """
    own = Index.of_pages({docname: "\n\n".join(_text(c) for c in nb["cells"] if c["cell_type"] == "markdown")})
    ctx = Context(docname, own) if book is None else book.context(docname)
    if book is not None:  # the notebook's own labels first: it may not be the book's page of that name
        ctx.index = Index({**book.index.targets, **own.targets}, {**book.index.titles, **own.titles})
    return {**nb, "cells": reader_cells(nb, ctx)}


@dataclass
class Book:
    """The book's pages, labels, bibliography and address, read from its sources under ``root``."""

    root: Path
    index: Index
    bibliography: dict[str, Reference]
    base_url: str | None

    def context(self, docname: str) -> Context:
        return Context(docname, self.index, self.bibliography, self.base_url)

    @classmethod
    def read(cls, root: str | Path = ROOT) -> Book:
        import yaml

        root = Path(root)
        config = yaml.safe_load((root / "_config.yml").read_text())
        pages = {}
        for docname in _toc_pages(root):
            path = root / f"{docname}.md"
            if path.is_file():
                pages[docname] = path.read_text()
        bib = [root / p for p in config.get("bibtex_bibfiles", [])]
        sphinx_config = (config.get("sphinx") or {}).get("config") or {}
        base_url = (config.get("html") or {}).get("baseurl") or sphinx_config.get("html_baseurl") or None
        return cls(root, Index.of_pages(pages), read_bibliography(bib), base_url)


def _toc_pages(root: Path) -> list[str]:
    import yaml

    toc = yaml.safe_load((root / "_toc.yml").read_text())
    pages = [toc["root"]]

    def walk(entries):
        for entry in entries or []:
            if "file" in entry:
                pages.append(entry["file"])
            walk(entry.get("sections"))

    for part in toc.get("parts", []):
        walk(part.get("chapters"))
    walk(toc.get("chapters"))
    return pages


@lru_cache(maxsize=4)
def book(root: str | Path = ROOT) -> Book:
    """The book under ``root``, read once."""
    return Book.read(root)


def cell_id(cell_type: str, source: str, seen: dict[str, int]) -> str:
    """A stable cell id from the cell's content (an unchanged cell keeps its id between runs)."""
    digest = hashlib.sha1(f"{cell_type}\0{source}".encode()).hexdigest()[:8]
    seen[digest] = seen.get(digest, 0) + 1
    return digest if seen[digest] == 1 else f"{digest}-{seen[digest]}"


def reader_from_source(path: str | Path, root: str | Path = ROOT) -> Any:
    """The reader notebook of one chapter source (``notebooks/NN_name.md``), as an ``nbformat`` node."""
    import jupytext
    import nbformat

    root, path = Path(root), Path(path)
    docname = path.resolve().relative_to(root.resolve()).with_suffix("").as_posix()
    nb = jupytext.read(path)
    ctx = book(root).context(docname)
    seen: dict[str, int] = {}
    cells = []
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            source = convert_markdown(cell.source, ctx)
            left = leftover_myst(source)
            if left:
                raise ValueError(f"{path.name}: MyST the conversion does not handle: {left}")
            new = nbformat.v4.new_markdown_cell(source, metadata=dict(cell.metadata))
        elif cell.cell_type == "code":
            new = nbformat.v4.new_code_cell(cell.source, metadata=dict(cell.metadata))
        else:
            new = nbformat.v4.new_raw_cell(cell.source, metadata=dict(cell.metadata))
        new["id"] = cell_id(new.cell_type, new.source, seen)
        cells.append(new)
    metadata = {k: v for k, v in nb.metadata.items() if k != "jupytext"}  # no pairing: the .md is the source
    metadata["mingle"] = {"generated_from": path.name, "by": "tools/reader_notebooks.py (make notebooks)"}
    out = nbformat.v4.new_notebook(cells=cells, metadata=metadata)
    out.nbformat, out.nbformat_minor = 4, 5
    return out
