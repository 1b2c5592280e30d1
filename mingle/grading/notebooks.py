"""Reading submitted notebooks: their code cells, the chapter they belong to, each exercise's answer."""

from __future__ import annotations

import ast
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path


def read_notebook(path: Path) -> tuple[dict | None, str]:
    """(the notebook as a dict, "") or (None, why it cannot be read): never raises on a bad file."""
    try:
        nb = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        return None, f"unreadable notebook: {type(err).__name__}: {err}"
    if not isinstance(nb, dict) or not isinstance(nb.get("cells", []), list):
        return None, f"unreadable notebook: the file is JSON but not a notebook (a {type(nb).__name__})"
    return nb, ""


def _cells(nb: dict) -> list[dict]:
    return [cell for cell in nb.get("cells", []) if isinstance(cell, dict)]


def _source(cell: dict) -> str:
    source = cell.get("source", "")
    return "".join(map(str, source)) if isinstance(source, list) else str(source)


def code_cells(nb: dict) -> list[tuple[int, str]]:
    """(index in the notebook, Python source) of every code cell, IPython syntax turned into Python."""
    from IPython.core.inputtransformer2 import TransformerManager

    transform = TransformerManager().transform_cell
    cells = []
    for index, cell in enumerate(_cells(nb)):
        if cell.get("cell_type") != "code":
            continue
        source = _source(cell)
        try:
            source = transform(source)
        except Exception:  # left as it is: ast reports the problem
            pass
        cells.append((index, source))
    return cells


def own_text(nb: dict | None) -> str:
    """Everything the student wrote in the notebook's cells: the only text their feedback may quote."""
    return "\n".join(_source(cell) for cell in _cells(nb)) if nb else ""


def _parse(source: str) -> ast.Module | None:
    try:
        return ast.parse(source)
    except (SyntaxError, ValueError):
        return None


def checked_names(tree: ast.Module | None, source: str) -> set[str]:
    """Exercise names passed to a ``check("name", ...)`` call in a cell."""
    if tree is None:  # a cell that does not parse: fall back on the text
        return set(re.findall(r"\bcheck\(\s*[\"']([A-Za-z_]\w*)[\"']", source))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant):
            func = node.func
            called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
            if called == "check" and isinstance(node.args[0].value, str):
                names.add(node.args[0].value)
    return names


def _literal(node: ast.AST) -> bool:
    try:
        ast.literal_eval(node)
        return True
    except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
        return False


def _names_only(target: ast.expr) -> bool:
    """A target that binds names (``X``, ``a, b``), not one that changes an object (``x[i]``, ``x.y``)."""
    if isinstance(target, ast.Name):
        return True
    return isinstance(target, (ast.Tuple, ast.List)) and all(_names_only(t) for t in target.elts)


def _definitions(tree: ast.Module) -> list[ast.stmt]:
    """A cell's imports, function and class definitions and literal constants (nothing that runs code).

    ``x[i] = 1`` is no constant: it changes ``x``, which is built by code this keeps out.
    """
    kept: list[ast.stmt] = []
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.module == "__future__":
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            kept.append(node)
        elif isinstance(node, ast.Assign) and all(map(_names_only, node.targets)) and _literal(node.value):
            kept.append(node)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            if node.value is not None and _literal(node.value):
                kept.append(node)
    return kept


@dataclass(frozen=True)
class Solution:
    """What a notebook holds for one exercise: whether its check cell is there, and the source to re-check."""

    name: str
    checked: bool
    source: str | None  # the function with the definitions before it; None when there is none
    problem: str  # why there is no source ("" when there is one)


def find_solution(nb: dict, name: str) -> Solution:
    """The source the re-check runs for exercise ``name`` of notebook ``nb`` (an ``.ipynb`` dict).

    That is the last top-level ``def name`` in the code cells before the first cell that calls
    ``check("name", ...)``, together with every import, function, class and literal constant
    those cells define (nothing else of them runs).

    >>> cell = {"cell_type": "code", "source": "def f(x):\\n    return x\\n", "outputs": []}
    >>> nb = {"cells": [cell, {"cell_type": "code", "source": 'check("f", f)', "outputs": []}]}
    >>> print(find_solution(nb, "f").source)
    def f(x):
        return x
    """
    parsed = [(index, source, _parse(source)) for index, source in code_cells(nb)]
    check_at = next((k for k, (_, src, tree) in enumerate(parsed) if name in checked_names(tree, src)), None)
    if check_at is None:
        return Solution(
            name, False, None, f'its check cell, mingle.exercises.check("{name}", ...), is not in the notebook'
        )
    before = parsed[:check_at]
    defined = any(
        isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name == name
        for _, _, tree in before
        if tree is not None
        for node in tree.body
    )
    if not defined:
        broken = [(i, src) for i, src, tree in before if tree is None and re.search(rf"\bdef\s+{name}\b", src)]
        if broken:
            index, src = broken[-1]
            return Solution(
                name, True, None, f"the cell defining it (cell {index + 1}) does not parse: {_syntax_error(src)}"
            )
        return Solution(name, True, None, f"no `def {name}(...)` in the cells before its check cell")
    nodes = [node for _, _, tree in before if tree is not None for node in _definitions(tree)]
    return Solution(name, True, ast.unparse(ast.Module(body=nodes, type_ignores=[])), "")


def _syntax_error(source: str) -> str:
    try:
        ast.parse(source)
    except SyntaxError as err:
        return f"SyntaxError: {err.msg} (line {err.lineno})"
    return "SyntaxError"


def expected_exercises(
    nb: dict | None, path: Path, chapter: int | None, known: dict[int, list[str]]
) -> tuple[list[str], str]:
    """The exercises a notebook must hold, and why there are none if so.

    The chapter is ``chapter`` if given, else the number the file name starts with
    (``02_torchrl_tensordict.ipynb``), else the chapter(s) of the check cells it calls
    (none for an unreadable notebook, ``nb`` None).
    """
    m = re.match(r"(\d+)[_\-. ]", path.name)
    if chapter is None and m:
        chapter = int(m.group(1))
        if chapter not in known:
            return [], f"chapter {chapter} (from the file name) has no exercises in the kit's registry"
    if chapter is not None:
        return list(known[chapter]), ""
    names: set[str] = set()
    for _, source in code_cells(nb) if nb else []:
        names |= checked_names(_parse(source), source)
    chapters = sorted(ch for ch, exercises in known.items() if names & set(exercises))
    if not chapters:
        return [], "cannot tell the chapter: name the file NN_<name>.ipynb or pass chapter="
    return [name for ch in chapters for name in known[ch]], ""


def claimed_passes(nb: dict, names: Sequence[str]) -> set[str]:
    """Exercises whose check cell printed "all ... cases passed" when the notebook ran."""
    text = []
    for cell in _cells(nb):
        outputs = cell.get("outputs", []) if cell.get("cell_type") == "code" else []
        for out in outputs if isinstance(outputs, list) else []:
            if isinstance(out, dict) and out.get("output_type") == "stream":
                t = out.get("text", "")
                text.append("".join(map(str, t)) if isinstance(t, list) else str(t))
    printed = "\n".join(text)
    return {n for n in names if re.search(rf"^{re.escape(n)}: all \d+ cases passed", printed, re.MULTILINE)}
