"""Student copies of the chapters: the instructor's reader notebooks with the solutions removed.

The copies are made from the reader notebooks (``notebooks/*.ipynb``, written from the MyST
sources by :mod:`mingle.readers`), so they show the book's text as plain Markdown too. A
notebook that still holds MyST (an older ``.ipynb``, a hand-made one) is converted first.

In a code cell, every line from ``# BEGIN SOLUTION`` to ``# END SOLUTION`` is replaced by
``raise NotImplementedError(...)`` at the same indentation (the check cell that follows
then reports "not implemented yet" and falls back to the reference implementation).
The book folds such a cell away behind a "Show solution" toggle (the cell tag
``hide-input`` and myst-nb's ``code_prompt_show``/``code_prompt_hide``); a student copy drops
that tag and those prompts, since the cell is then the learner's to fill in.

In a markdown cell, what happens to a solution (in a reader notebook, "**Solution to
Exercise 5.1**" and its content between the comments ``<!-- solution LABEL -->`` and
``<!-- end solution -->``) depends on its exercise. An exercise is *checked* when a code
cell holding ``# BEGIN SOLUTION`` comes after the exercise (marked ``<!-- exercise LABEL -->``)
and before the next one; the prose solution of a checked exercise gives the code away, so it
is always cut out. The prose solution of an unchecked (conceptual) exercise becomes a
self-check answer: an HTML ``<details>`` toggle, closed by default, which Jupyter, JupyterLab
and Colab all render, with the markdown body (maths included) inside. The instructor's switch
``answers="cut"`` cuts those too. A cell left empty is dropped.

The students' edition of the book (``make book-student``) applies the same rules to the
chapters as the book renders them (:func:`student_book_notebook`): the instructors' executed
chapters, their MyST kept, each ``{solution}`` directive cut or turned into a folded
"Self-check answer" admonition, solution cells stripped and emptied with the outputs of
their check cells (which show the reference solution passing).
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from pathlib import Path

from mingle import readers
from mingle.readers import has_myst, reader_notebook

BEGIN, END = "# BEGIN SOLUTION", "# END SOLUTION"
SOLUTION_TAG = "hide-input"
SOLUTION_PROMPTS = {"code_prompt_show": "Show solution", "code_prompt_hide": "Hide solution"}
ANSWERS = ("fold", "cut")
_SOLUTION_BLOCK = re.compile(
    r"^<!-- solution (?P<label>\S*) -->[ \t]*\n(?P<body>.*?)^<!-- end solution -->[ \t]*$\n?",
    re.MULTILINE | re.DOTALL,
)
_SOLUTION_HEAD = re.compile(r"^\*\*Solution to (?P<what>[^*\n]+)\*\*[ \t]*\n")
_EXERCISE = re.compile(r"^<!-- exercise (?P<label>\S+) -->", re.MULTILINE)


def strip_code(source: str) -> str:
    """``source`` with each solution block replaced by ``raise NotImplementedError``."""
    out, inside = [], False
    for line in source.splitlines():
        stripped = line.strip()
        if stripped == BEGIN:
            if inside:
                raise ValueError("nested '# BEGIN SOLUTION'")
            inside = True
            indent = line[: len(line) - len(line.lstrip())]
            out.append(f'{indent}raise NotImplementedError("exercise: replace this line with your code")')
        elif stripped == END:
            if not inside:
                raise ValueError("'# END SOLUTION' without '# BEGIN SOLUTION'")
            inside = False
        elif not inside:
            out.append(line)
    if inside:
        raise ValueError("'# BEGIN SOLUTION' without '# END SOLUTION'")
    return "\n".join(out)


def checked_exercises(nb: dict, name: str | None = None) -> set[str]:
    """Labels of the exercises answered in code: a ``# BEGIN SOLUTION`` cell follows the exercise."""
    nb = _as_reader(nb, name)
    checked, current = set(), None
    for cell in nb["cells"]:
        source = _text(cell)
        if cell["cell_type"] == "markdown":
            for mark in _EXERCISE.finditer(source):
                current = mark["label"] if mark["label"] != "-" else None  # "-": an exercise without a label
        elif cell["cell_type"] == "code" and BEGIN in source and current is not None:
            checked.add(current)
    return checked


def student_notebook(nb: dict, answers: str = "fold", name: str | None = None) -> dict:
    """A student copy of a notebook (as the ``.ipynb`` JSON dict).

    ``answers="fold"`` (the default) keeps the prose solutions of unchecked exercises as
    closed self-check answers; ``"cut"`` removes every solution block. Code solutions are
    replaced either way. ``name`` (the file name, "05_ctde.ipynb") numbers the exercises
    of a notebook that still holds MyST and must be converted first.
    """
    _check_answers(answers)
    nb = _as_reader(nb, name)
    checked = checked_exercises(nb) if answers == "fold" else set()
    cells = []
    for cell in nb["cells"]:
        source = _text(cell)
        if cell["cell_type"] == "markdown" and _SOLUTION_BLOCK.search(source):
            source = _SOLUTION_BLOCK.sub(lambda m: _answer(m, answers, checked), source)
            source = re.sub(r"\n{3,}", "\n\n", source).strip("\n")
            if not source.strip():
                continue
            cell = {**cell, "source": source}
        if cell["cell_type"] == "code" and BEGIN in source:
            metadata = _unfolded(cell.get("metadata", {}))
            cell = {**cell, "source": strip_code(source), "outputs": [], "execution_count": None, "metadata": metadata}
        cells.append(cell)
    return {**nb, "cells": cells}


def _as_reader(nb: dict, name: str | None) -> dict:
    """``nb`` as a reader notebook: converted from MyST if it still holds any."""
    if not has_myst(nb):
        return nb
    stem = Path(name).stem if name else "notebook"
    try:
        book = readers.book()
    except FileNotFoundError:  # an installed kit, without the book's sources
        book = None
    return reader_notebook(nb, f"notebooks/{stem}", book)


def _text(cell: dict) -> str:
    source = cell["source"]
    return "".join(source) if isinstance(source, list) else source


def _check_answers(answers: str) -> None:
    if answers not in ANSWERS:
        raise ValueError(f"answers must be one of {', '.join(map(repr, ANSWERS))}, not {answers!r}")


def _answer(match: re.Match, answers: str, checked: set[str]) -> str:
    """What replaces one solution block: nothing, or a closed ``<details>`` toggle."""
    label = match["label"]
    if answers == "cut" or label in checked:
        return ""
    body, head = match["body"], _SOLUTION_HEAD.match(match["body"])
    if head:
        body = body[head.end() :]
    body = body.strip("\n")
    summary = f"Self-check answer ({head['what']})" if head else "Self-check answer"
    # blank lines around the body, so that markdown and $maths$ inside still render; the
    # one after </details> ends the HTML block before any text that follows
    text = f"<details>\n<summary>{summary}</summary>\n\n{body}\n\n</details>\n"
    before, after = match.string[: match.start()], match.string[match.end() :]
    if before and not before.endswith("\n\n"):
        text = "\n" + text
    if after and not after.startswith("\n"):
        text += "\n"
    return text


def _unfolded(metadata: dict) -> dict:
    """A solution cell's metadata without the book's "Show solution" toggle."""
    out = dict(metadata)
    tags = [t for t in out.get("tags", []) if t != SOLUTION_TAG]
    if tags:
        out["tags"] = tags
    else:
        out.pop("tags", None)
    mystnb = {k: v for k, v in out.get("mystnb", {}).items() if k not in SOLUTION_PROMPTS}
    if mystnb:
        out["mystnb"] = mystnb
    else:
        out.pop("mystnb", None)
    return out


def write_student_copies(source_dir: str | Path, out_dir: str | Path, answers: str = "fold") -> list[Path]:
    """Write a student copy of every ``.ipynb`` in ``source_dir`` to ``out_dir``.

    ``answers``: ``"fold"`` keeps the prose answers of unchecked exercises as closed
    self-check toggles, ``"cut"`` removes every solution block (see the module docstring).
    """
    _check_answers(answers)
    source_dir, out_dir = Path(source_dir), Path(out_dir)
    notebooks = sorted(source_dir.glob("*.ipynb"))
    if not notebooks:
        raise ValueError(f"no notebooks (*.ipynb) in {source_dir}")
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path in notebooks:
        nb = student_notebook(json.loads(path.read_text()), answers=answers, name=path.name)
        target = out_dir / path.name
        target.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n")
        written.append(target)
    return written


# --- the students' edition of the book: the same rules on the chapters' MyST ------------------

SELF_CHECK = "Self-check answer"
# The students' notebooks in the repository, STUDENT_DIR/notebooks/NN_name.ipynb, what the students'
# edition's launch buttons open (its ``repository.path_to_book``); ``make notebooks`` writes them.
STUDENT_DIR = "student"


def student_myst(text: str, checked: set[str], titles: Mapping[str, str], answers: str = "fold") -> str:
    """MyST Markdown with each ``{solution}`` directive cut, or folded as a self-check answer.

    A solution of an exercise in ``checked`` (answered in code), or any with ``answers="cut"``,
    is removed; any other becomes an ``{admonition}`` "Self-check answer (Exercise 5.3)" with
    ``:class: dropdown`` (closed on the page). ``titles`` maps an exercise label to its title
    ("Exercise 5.3"). Code blocks are left alone; other directives are searched inside.
    """
    _check_answers(answers)
    lines, out, i = text.split("\n"), [], 0
    while i < len(lines):
        m = readers._FENCE.match(lines[i])
        if not m:
            out.append(lines[i])
            i += 1
            continue
        end = readers._close(lines, i, m["fence"])
        block = lines[i : end + 1]
        if end == len(lines):  # never closed: left as it is, as the book's parser would see it
            out.extend(block)
        elif m["name"] == "solution":
            out.extend(_self_check(block, m, checked, titles, answers))
        elif m["name"] and m["name"] not in readers._CODE_DIRECTIVES and len(block) > 1:
            inner = student_myst("\n".join(block[1:-1]), checked, titles, answers)
            out.extend([block[0], *inner.split("\n"), block[-1]] if inner else [block[0], block[-1]])
        else:
            out.extend(block)
        i = end + 1
    return "\n".join(out)


def _self_check(block: list[str], m: re.Match, checked: set[str], titles: Mapping[str, str], answers: str) -> list[str]:
    """What replaces one ``{solution}`` block: nothing, or a folded "Self-check answer" admonition."""
    label = m["arg"].strip()
    if answers == "cut" or label in checked:
        return []
    indent, fence = m["indent"], m["fence"]
    _, body = readers._options([line.removeprefix(indent) for line in block[1:-1]])
    what = titles.get(label.lower(), f"Exercise {label}" if label else "")
    title = f"{SELF_CHECK} ({what})" if what else SELF_CHECK
    head = [f"{indent}{fence}{{admonition}} {title}", f"{indent}:class: dropdown"]
    return [*head, *((indent + line if line else line) for line in body), block[-1]]


def checked_in_myst(nb: dict) -> set[str]:
    """:func:`checked_exercises` of a notebook in MyST, read from its ``{exercise}`` directives
    (nothing else of the Markdown is converted, so no number is looked up)."""
    checked, current = set(), None
    for cell in nb["cells"]:
        source = _text(cell)
        if cell["cell_type"] == "markdown":
            for _, directive in readers._scan(source):
                if directive is not None and directive[0] == "exercise":
                    current = directive[1].get("label") or None
        elif cell["cell_type"] == "code" and BEGIN in source and current is not None:
            checked.add(current)
    return checked


def student_book_notebook(nb: dict, checked: set[str], titles: Mapping[str, str], answers: str = "fold") -> dict:
    """A chapter as the students' edition shows it, from the instructors' executed notebook (MyST kept).

    Markdown: :func:`student_myst`. A solution cell: its code stripped (:func:`strip_code`),
    unfolded, without outputs; the code cell after it (the check) without outputs too, since
    they show the reference solution passing where a student's run reports its own result.
    """
    cells, after_solution = [], False
    for cell in nb["cells"]:
        source = _text(cell)
        if cell["cell_type"] == "markdown":
            source = student_myst(source, checked, titles, answers)
            source = re.sub(r"\n{3,}", "\n\n", source).strip("\n")
            if not source.strip():
                continue
            cell = {**cell, "source": source}
        elif cell["cell_type"] == "code":
            solution = BEGIN in source
            if solution:
                cell = {**cell, "source": strip_code(source), "metadata": _unfolded(cell.get("metadata", {}))}
            if solution or after_solution:
                cell = {**cell, "outputs": [], "execution_count": None}
            after_solution = solution
        cells.append(cell)
    metadata = {k: v for k, v in nb.get("metadata", {}).items() if k not in ("jupytext", "source_map")}
    return {**nb, "metadata": metadata, "cells": cells}
