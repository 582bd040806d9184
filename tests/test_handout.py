"""Handouts: student notebooks without solutions and the teacher's answers, for every chapter with exercises.

The student's notebook executes with its answer cells untouched and every check says "not answered yet";
the teacher's (the solution pasted in) executes and every check says "right".
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import nbformat
import pytest
from jupyter_client.manager import KernelManager
from nbclient import NotebookClient

from mobilitylab.cli import main
from mobilitylab.notebook.exercises import EXERCISES, check
from mobilitylab.notebook.handout import cell_text, chapters_with_exercises, exercise_labels, handout

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = chapters_with_exercises(ROOT / "book")


def _load(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def test_every_exercise_of_the_book_has_a_check():
    labels = [label for ch in sorted((ROOT / "book").glob("*.ipynb")) for label in exercise_labels(_load(ch))]
    assert len(labels) >= 15 and len(set(labels)) == len(labels)
    assert sorted(labels) == sorted(EXERCISES), "an exercise without a check, or a check without an exercise"


@pytest.mark.parametrize("chapter", CHAPTERS, ids=[c.stem for c in CHAPTERS])
def test_student_notebook_has_no_solution(chapter):
    nb = _load(chapter)
    student, teacher = handout(nb), handout(nb, answers=True)
    labels = exercise_labels(nb)
    for version in (student, teacher):
        texts = [cell_text(c) for c in version["cells"]]
        assert not any(re.search(r"\{(exercise|solution)-(start|end)\}", t) for t in texts)
        checks = [t for t in texts if "check(" in t and "from mobilitylab.notebook.exercises import check" in t]
        assert [re.search(r'check\("([^"]+)"', t).group(1) for t in checks] == labels
        nbformat.validate(nbformat.from_dict(version))
        assert len({c["id"] for c in version["cells"]}) == len(version["cells"])
    # every line of every solution cell is gone from the student's notebook (and kept in the teacher's)
    teacher_text = "\n".join(cell_text(c) for c in teacher["cells"])
    solution_lines = _solution_lines(nb)
    assert solution_lines, "the chapter's solutions were not found"
    for line in solution_lines:
        assert line in teacher_text
    own = {ln.strip() for c in student["cells"] for ln in cell_text(c).splitlines()}
    leaked = [ln for ln in solution_lines if ln.strip() in own and ln.strip() not in _outside_solutions(nb)]
    assert not leaked, leaked[:3]
    answers = [cell_text(c) for c in student["cells"] if "answer" in c["metadata"].get("tags", [])]
    assert len(answers) == len(labels) and all(a.rstrip().endswith("answer = ...") for a in answers)


def _solution_lines(nb: dict) -> list[str]:
    """Lines of the cells between solution-start and solution-end (whole cells only), long enough to be telling."""
    lines, inside = [], False
    for cell in nb["cells"]:
        text = cell_text(cell)
        if "{solution-start}" in text:
            inside = True
            continue
        if "{solution-end}" in text:
            inside = False
            continue
        if inside:
            lines += [ln for ln in text.splitlines() if len(ln.strip()) > 25]
    return lines


def _outside_solutions(nb: dict) -> set[str]:
    out, inside = set(), False
    for cell in nb["cells"]:
        text = cell_text(cell)
        if "{solution-start}" in text:
            inside = True
        if not inside:
            out |= {ln.strip() for ln in text.splitlines()}
        if "{solution-end}" in text:
            inside = False
    return out


def _execute(path: Path) -> list[str]:
    """Run a notebook in its folder; the text output of each check cell."""
    nb = nbformat.read(path, as_version=4)
    km = KernelManager(kernel_name="python3")
    if hasattr(km, "transport_encryption"):   # jupyter_client >= 8.10: no "TCP without encryption" warning
        try:
            km.transport_encryption = "auto"
        except Exception:                     # pyzmq without CurveZMQ
            pass
    NotebookClient(nb, km=km, timeout=600, resources={"metadata": {"path": str(path.parent)}}).execute()
    outs = []
    for cell in nb.cells:
        if "check" in cell.metadata.get("tags", []):
            text = "".join(o.get("text", "") or o.get("data", {}).get("text/plain", "") for o in cell.outputs)
            outs.append(text.strip())
    return outs


@pytest.mark.parametrize("chapter", CHAPTERS, ids=[c.stem for c in CHAPTERS])
def test_handouts_execute(chapter, tmp_path):
    """`handout CHAPTER -o DIR`; the student's checks say "not answered yet", the teacher's "right"."""
    assert main(["handout", str(chapter), "-o", str(tmp_path)]) == 0
    labels = exercise_labels(_load(chapter))
    student = _execute(tmp_path / "student" / chapter.name)
    assert student == [f"{label}: not answered yet (set {EXERCISES[label].prompt})" for label in labels]
    teacher = _execute(tmp_path / "teacher" / chapter.name)
    assert teacher == [f"{label}: right" for label in labels]


@pytest.mark.parametrize("label", sorted(EXERCISES))
def test_a_wrong_answer_is_not_right_and_the_hint_does_not_give_it_away(label):
    for wrong in (object(), 12345, (12345, 12345), "nonsense"):
        got = check(label, {"answer": wrong})
        assert got.status == "not right yet", (label, wrong, got)
        assert "Traceback" not in got.hint


def test_specific_wrong_answers():
    assert check("grubler-ex-stephenson", {"answer": (6, 7, 7, 0)}).hint == "look again at F"
    assert check("five-point-contact-ex-parallel", {"answer": (2, 3)}).status == "not right yet"
    assert check("tilings-ex-grubler", {"answer": lambda N, M: 5 * (N + M) - 4 * N * M}).status == "not right yet"
    assert check("shaky-truss-ex-slide", {"answer": (1, 1, 1)}).hint == "look again at the finite mobility"
    assert check("lb-ex-quarter", {"answer": ((90, -180), (-90, 0))}).right      # -180 deg is 180 deg
    assert not check("lb-ex-quarter", {"answer": ((90, 180), (90, 0))}).right
    assert check("performance-ex-predict", {"answer": 3.0}).hint.startswith("the recorded benchmark results")


def test_handout_all_and_bad_input(tmp_path, capsys):
    assert main(["handout", "--all", "--book", str(ROOT / "book"), "-o", str(tmp_path)]) == 0
    written = sorted(p.name for p in (tmp_path / "student").glob("*.ipynb"))
    assert written == sorted(c.name for c in CHAPTERS) == sorted(p.name for p in (tmp_path / "teacher").glob("*.ipynb"))
    capsys.readouterr()
    (tmp_path / "broken.ipynb").write_text("{")
    assert main(["handout", str(tmp_path / "broken.ipynb"), "-o", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("not a notebook (malformed JSON at line 1)") and len(err.splitlines()) == 1
    assert main(["handout", "-o", str(tmp_path / "x")]) == 2
