"""Handouts: a chapter as a student notebook without solutions, and the teacher's matching answers.

``python -m mobilitylab handout book/grubler.ipynb -o DIR`` (or ``--all``) writes
``DIR/student/grubler.ipynb`` and ``DIR/teacher/grubler.ipynb``.  In both, the
sphinx-exercise directives become plain markdown, and each exercise is followed
by an answer cell (``answer = ...``, with what to give, from
:mod:`mobilitylab.notebook.exercises`) and a check cell that says right or wrong
without showing the answer.  The student's notebook has no solution: the gated
``solution-start`` ... ``solution-end`` cells and everything between them are
gone.  The teacher's keeps the solution's cells before the answer cell, which
then holds the solution's answer, so its checks pass.

Notebooks are read and written as JSON (nbformat 4), so this needs no Jupyter.

>>> nb = {"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": [
...     _markdown("# A chapter"),
...     _markdown("```{exercise-start} Counting\\n:label: grubler-ex-stephenson\\n```"),
...     _markdown("Count it."),
...     _markdown("```{exercise-end}\\n```"),
...     _markdown("```{solution-start} grubler-ex-stephenson\\n:class: dropdown\\n```"),
...     _code("F_six = 1"),
...     _markdown("```{solution-end}\\n```")]}
>>> student = [cell_text(c) for c in handout(nb)["cells"]]
>>> any("F_six" in s for s in student), student[-1].splitlines()[-1]
(False, 'check("grubler-ex-stephenson", globals())')
>>> teacher = [cell_text(c) for c in handout(nb, answers=True)["cells"]]
>>> "F_six = 1" in teacher
True
"""

from __future__ import annotations

import copy
import hashlib
import json
import re
from pathlib import Path
from typing import Any, Iterator, Sequence

from mobilitylab.core.errors import MechanismError
from mobilitylab.notebook.exercises import EXERCISES

__all__ = ["cell_text", "chapters_with_exercises", "exercise_labels", "handout", "write_handouts"]

_DIRECTIVE = re.compile(
    r"^(?P<fence>`{3,}|:{3,})\{(?P<kind>exercise-start|exercise-end|solution-start|solution-end)\}"
    r"(?P<arg>[^\n]*)\n(?P<body>.*?)^(?P=fence)[ \t]*$\n?", re.MULTILINE | re.DOTALL)

STUDENT_NOTE = ("*Handout.* The solutions are not in this notebook. After each exercise, write your work in the "
                "answer cell, set `answer` as it says, and run the check cell below it: it says whether the "
                "answer is right without showing it.")
TEACHER_NOTE = ("*Answers for the teacher.* This notebook matches the students' handout: after each exercise come "
                "the solution's cells, the answer cell filled in, and the check cell (which then says right).")


def cell_text(cell: dict[str, Any]) -> str:
    """The source of a notebook cell as one string.

    >>> cell_text({"cell_type": "code", "source": ["a = 1\\n", "b = 2"]})
    'a = 1\\nb = 2'
    """
    src = cell.get("source", "")
    return "".join(src) if isinstance(src, list) else str(src)


def _source(text: str) -> list[str]:
    lines = text.split("\n")
    return [line + "\n" for line in lines[:-1]] + ([lines[-1]] if lines[-1] else [])


def _markdown(text: str) -> dict[str, Any]:
    return {"cell_type": "markdown", "metadata": {}, "source": _source(text)}


def _code(text: str, tags: Sequence[str] = ()) -> dict[str, Any]:
    return {"cell_type": "code", "execution_count": None, "metadata": {"tags": list(tags)} if tags else {},
            "outputs": [], "source": _source(text)}


def _tokens(nb: dict[str, Any]) -> Iterator[tuple[str, Any]]:
    """The notebook as a stream: ("cell", cell) for code and plain markdown, ("directive", (kind, arg, options))."""
    for cell in nb["cells"]:
        if cell.get("cell_type") != "markdown":
            yield "cell", cell
            continue
        text, pos = cell_text(cell), 0
        for m in _DIRECTIVE.finditer(text):
            before = text[pos:m.start()].strip("\n")
            if before.strip():
                yield "cell", {**cell, "source": _source(before)} if pos == 0 else _markdown(before)
            options = dict(re.findall(r"^:(\w[\w-]*):[ \t]*(.*)$", m.group("body"), re.MULTILINE))
            yield "directive", (m.group("kind"), m.group("arg").strip(), options)
            pos = m.end()
        rest = text[pos:].strip("\n")
        if rest.strip():
            yield "cell", cell if pos == 0 else _markdown(rest)


def exercise_labels(nb: dict[str, Any]) -> list[str]:
    """The labels of the exercises of a notebook (parsed JSON), in order.

    >>> exercise_labels({"cells": [_markdown("```{exercise-start}\\n:label: tilings-ex-mode\\n```")]})
    ['tilings-ex-mode']
    """
    return [opts.get("label", "") for kind, value in _tokens(nb) if kind == "directive"
            for k, _, opts in [value] if k == "exercise-start"]


def _answer_cells(label: str, answers: bool) -> list[dict[str, Any]]:
    ex = EXERCISES.get(label)
    if ex is None:
        raise MechanismError(f"exercise {label!r} has no answer check in mobilitylab.notebook.exercises")
    if answers:
        answer = f"# The solution's answer ({ex.prompt})\n{ex.solution}"
    else:
        answer = f"# Your answer: set {ex.prompt}\nanswer = ..."
    check = f'from mobilitylab.notebook.exercises import check\n\ncheck("{label}", globals())'
    return [_code(answer, ["answer"]), _code(check, ["check"])]


def handout(nb: dict[str, Any], answers: bool = False) -> dict[str, Any]:
    """The student notebook of a chapter (parsed JSON), or with ``answers=True`` the teacher's.

    Parameters
    ----------
    nb
        The chapter, as parsed from its ``.ipynb`` file (left unchanged).
    answers
        Keep the solutions (the teacher's notebook) instead of removing them.

    Returns
    -------
    dict
        The new notebook: outputs cleared, a note under the title, each exercise's
        directives as plain markdown followed by its answer and check cells.

    Raises
    ------
    MechanismError
        If the exercise directives are not nested properly, or an exercise has no
        answer check.
    """
    out = copy.deepcopy({k: v for k, v in nb.items() if k != "cells"})
    cells: list[dict[str, Any]] = []
    exercise: str | None = None      # inside exercise-start ... exercise-end: its label
    pending: str | None = None       # after exercise-end: the label whose answer cells are due
    in_solution = False
    number = 0

    def flush() -> None:
        nonlocal pending
        if pending is not None:
            cells.extend(_answer_cells(pending, answers))
            pending = None

    for kind, value in _tokens(nb):
        if kind == "cell":
            if in_solution:
                if answers:
                    cells.append(copy.deepcopy(value))
                continue
            if exercise is None:
                flush()
            cells.append(copy.deepcopy(value))
            continue
        what, arg, opts = value
        if what == "exercise-start":
            flush()
            if exercise is not None or in_solution:
                raise MechanismError(f"exercise-start {opts.get('label', '')!r} inside another exercise or solution")
            exercise = opts.get("label") or ""
            number += 1
            title = arg or opts.get("label", "")
            cells.append(_markdown(f"**Exercise {number}{': ' + title if arg else ''}**"))
        elif what == "exercise-end":
            if exercise is None:
                raise MechanismError("exercise-end without exercise-start")
            pending, exercise = exercise, None
            if not answers:
                flush()
        elif what == "solution-start":
            if exercise is not None or in_solution:
                raise MechanismError(f"solution-start {arg!r} inside an exercise or a solution")
            if answers and pending != arg:
                flush()
            in_solution = True
            if answers:
                cells.append(_markdown("**Solution**"))
        elif what == "solution-end":
            if not in_solution:
                raise MechanismError("solution-end without solution-start")
            in_solution = False
            if answers:
                flush()
    if exercise is not None or in_solution:
        raise MechanismError("an exercise or a solution is not closed at the end of the notebook")
    flush()
    for cell in cells:
        if cell.get("cell_type") == "code":
            cell["outputs"], cell["execution_count"] = [], None
    title = next((i for i, c in enumerate(cells) if c.get("cell_type") == "markdown"
                  and cell_text(c).lstrip().startswith("# ")), -1)
    cells.insert(title + 1, _markdown(TEACHER_NOTE if answers else STUDENT_NOTE))
    for k, cell in enumerate(cells):   # nbformat 4.5: unique cell ids, stable from run to run
        cell["id"] = hashlib.sha1(f"{k}:{cell_text(cell)}".encode()).hexdigest()[:8] + f"-{k}"
    out["cells"] = cells
    out["nbformat"], out["nbformat_minor"] = 4, max(5, int(nb.get("nbformat_minor", 5)))
    return out


def chapters_with_exercises(folder: Path) -> list[Path]:
    """The chapter notebooks in ``folder`` that have exercises, sorted by name.

    Raises
    ------
    MechanismError
        If ``folder`` holds no notebook.
    """
    chapters = sorted(Path(folder).glob("*.ipynb"))
    if not chapters:
        raise MechanismError(f"{folder}: no chapter notebooks (.ipynb) here; give --book FOLDER")
    return [p for p in chapters if exercise_labels(_read(p))]


def _read(path: Path) -> dict[str, Any]:
    try:
        nb = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as err:
        raise MechanismError(f"{path}: cannot read the notebook ({err.strerror or err})") from None
    except json.JSONDecodeError as err:
        raise MechanismError(f"{path}: not a notebook (malformed JSON at line {err.lineno})") from None
    if not isinstance(nb, dict) or not isinstance(nb.get("cells"), list):
        raise MechanismError(f"{path}: not a notebook (no list of cells)")
    return nb


def write_handouts(chapters: Sequence[str | Path], folder: str | Path) -> list[tuple[Path, Path]]:
    """Write ``folder/student/NAME.ipynb`` and ``folder/teacher/NAME.ipynb`` for each chapter.

    Returns
    -------
    list of (pathlib.Path, pathlib.Path)
        The student's and the teacher's notebook of each chapter.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> tmp = Path(tempfile.mkdtemp())
    >>> nb = {"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": [_markdown("# Title")]}
    >>> _ = (tmp / "ch.ipynb").write_text(json.dumps(nb))
    >>> [p.relative_to(tmp).as_posix() for p in write_handouts([tmp / "ch.ipynb"], tmp / "out")[0]]
    ['out/student/ch.ipynb', 'out/teacher/ch.ipynb']
    """
    folder = Path(folder)
    written = []
    for chapter in chapters:
        nb = _read(Path(chapter))
        pair = []
        for who, answers in (("student", False), ("teacher", True)):
            target = folder / who / Path(chapter).name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(json.dumps(handout(nb, answers), indent=1, ensure_ascii=False) + "\n",
                              encoding="utf-8")
            pair.append(target)
        written.append((pair[0], pair[1]))
    return written
