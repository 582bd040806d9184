"""Answer checks for the chapters' exercises, keyed by the exercise's label.

A handout (:mod:`mobilitylab.notebook.handout`) follows each exercise with an
answer cell, in which the student sets ``answer = ...`` (what to give is said in
the cell, from :attr:`Exercise.prompt`), and a check cell::

    from mobilitylab.notebook.exercises import check
    check("grubler-ex-stephenson", globals())

:func:`check` says ``right``, ``not right yet`` (with a hint that does not give
the answer away) or ``not answered yet``; the assertions live here, not in the
handout.  Each check applies what the chapter's solution asserts; where the
library can compute the value cheaply the check computes it, otherwise it uses
the value the solution asserts (and the tests run every solution through its
check, so the two cannot drift apart).  :attr:`Exercise.solution` is the line the
teacher's notebook appends to the solution cells.

>>> check("grubler-ex-stephenson", {"answer": ...}).status
'not answered yet'
>>> check("grubler-ex-stephenson", {"answer": (6, 7, 7, 2)}).status
'not right yet'
>>> print(check("grubler-ex-stephenson", {"answer": (6, 7, 7, 1)}))
grubler-ex-stephenson: right
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np

__all__ = ["EXERCISES", "Checked", "Exercise", "Wrong", "check"]


class Wrong(Exception):
    """Raised by a checker: the answer is not right; the message is a hint that does not give it away."""


@dataclass(frozen=True)
class Exercise:
    """One exercise: what the student assigns to ``answer``, how it is checked, the teacher's answer."""

    label: str
    prompt: str
    """What to assign, e.g. ``answer = (n, m, sum_f, F)``: shown in the answer cell."""
    checker: Callable[[Any, Mapping[str, Any]], None]
    """Raises :class:`Wrong` (or fails an assertion) unless ``answer`` is right; gets the notebook's names too."""
    solution: str
    """Python run after the solution's cells in the teacher's notebook; it sets ``answer``."""


@dataclass(frozen=True)
class Checked:
    """The outcome of :func:`check`: ``status`` is ``right``, ``not right yet`` or ``not answered yet``."""

    label: str
    status: str
    hint: str = ""

    @property
    def right(self) -> bool:
        """Whether the answer is right."""
        return self.status == "right"

    def __str__(self) -> str:
        return f"{self.label}: {self.status}" + (f" ({self.hint})" if self.hint else "")

    __repr__ = __str__


EXERCISES: dict[str, Exercise] = {}


def _exercise(label: str, prompt: str, solution: str) -> Callable[[Callable], Callable]:
    def deco(fn: Callable[[Any, Mapping[str, Any]], None]) -> Callable:
        EXERCISES[label] = Exercise(label, prompt, fn, solution)
        return fn
    return deco


def check(label: str, namespace: Mapping[str, Any]) -> Checked:
    """Check the student's ``answer`` (in ``namespace``, usually ``globals()``) for exercise ``label``.

    Parameters
    ----------
    label
        The exercise's label, e.g. ``"grubler-ex-stephenson"`` (a key of ``EXERCISES``).
    namespace
        The notebook's names; ``answer`` is read from it (``...`` or missing: not answered).

    Returns
    -------
    Checked
        Printed in the notebook as ``label: right`` or ``label: not right yet (hint)``.

    Examples
    --------
    >>> check("tilings-ex-grubler", {"answer": lambda N, M: 5 * (N + M) - 4 * N * M - 6}).right
    True
    >>> check("no-such-exercise", {})
    Traceback (most recent call last):
    ...
    KeyError: "no answer check for exercise 'no-such-exercise'"
    """
    if label not in EXERCISES:
        raise KeyError(f"no answer check for exercise {label!r}")
    answer = namespace.get("answer", ...)
    if answer is ... or answer is None:
        return Checked(label, "not answered yet", f"set {EXERCISES[label].prompt}")
    try:
        EXERCISES[label].checker(answer, namespace)
    except Wrong as err:
        return Checked(label, "not right yet", str(err))
    except AssertionError as err:
        return Checked(label, "not right yet", str(err) or "")
    except (TypeError, ValueError, IndexError, KeyError) as err:
        return Checked(label, "not right yet", f"the answer has the wrong form ({type(err).__name__}); "
                                               f"set {EXERCISES[label].prompt}")
    return Checked(label, "right")


# ----------------------------------------------------------------------------- helpers

def _tuple(answer: Any, k: int, what: str) -> tuple:
    if not isinstance(answer, (tuple, list)) or len(answer) != k:
        raise Wrong(f"give {what}: {k} values in a tuple")
    return tuple(answer)


def _integers(values: tuple, names: str) -> tuple[int, ...]:
    out = []
    for v, name in zip(values, names.split(", ")):
        if isinstance(v, bool) or not float(v).is_integer():
            raise Wrong(f"{name} must be a whole number")
        out.append(int(v))
    return tuple(out)


def _compare(given: tuple, expected: tuple, names: str) -> None:
    wrong = [name for g, e, name in zip(given, expected, names.split(", ")) if g != e]
    if wrong:
        raise Wrong(f"look again at {', '.join(wrong)}")


def _close(given: Any, expected: float, rel: float, what: str) -> None:
    if isinstance(given, bool) or not isinstance(given, (int, float, np.floating, np.integer)):
        raise Wrong(f"{what} must be a number")
    if not math.isfinite(float(given)) or abs(float(given) - expected) > rel * abs(expected):
        raise Wrong(f"{what} is not right")


def _function_of(answer: Any, symbols: int = 1) -> Callable[..., float]:
    """A SymPy expression (in its free symbols, sorted by name) or a callable, as a numeric function."""
    if callable(answer):
        return answer
    import sympy as sp

    expr = sp.sympify(answer)
    free = sorted(expr.free_symbols, key=lambda s: s.name)
    if len(free) > symbols:
        raise Wrong(f"the expression should depend on {symbols} variable(s), not on {', '.join(map(str, free))}")
    f = sp.lambdify(free, expr, "numpy")
    return (lambda *x: f(*x[:len(free)])) if free else (lambda *x: float(expr))


# ------------------------------------------------------------------ Grübler's formula

@_exercise("grubler-ex-stephenson", "answer = (n, m, sum_f, F) of the Stephenson six-bar",
           "answer = (six.n, six.m, six.sum_f, F_six)")
def _stephenson(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.analysis.instantaneous import instantaneous_mobility
    from mobilitylab.mechanisms.catalogue import build

    six = build("Stephenson six-bar")
    names = "n, m, sum_f, F"
    given = _integers(_tuple(answer, 4, names), names)
    _compare(given, (six.n, six.m, six.sum_f, instantaneous_mobility(six).mobility), names)


@_exercise("grubler-ex-stewart", "answer = (F with UPS legs, F with SPS legs, freedoms that move the platform "
           "with SPS legs), all by (4.1) and the idle count",
           'answer = (ups["grubler"], sps["grubler"], sps["instantaneous"] - sps["idle"])')
def _stewart(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.analysis.report import analyze
    from mobilitylab.mechanisms.catalogue import build

    ups = analyze(build("Stewart platform (UPS legs)"), only=["grubler"])
    sps = analyze(build("Stewart platform (SPS legs)"), only=["grubler", "instantaneous", "idle"])
    names = "F with UPS legs, F with SPS legs, the platform's freedoms"
    given = _integers(_tuple(answer, 3, names), names)
    _compare(given, (ups["grubler"], sps["grubler"], sps["instantaneous"] - sps["idle"]), names)


@_exercise("grubler-ex-parallelogram", "answer = (Grübler's count, generic mobility, rank mobility, defect d, "
           "rank mobility with the middle link 1 % too long)",
           "answer = (grubler_of(par), generic_mobility(par).mobility, rp.mobility, rp.defect, "
           "instantaneous_mobility(bad).mobility)")
def _parallelogram(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.analysis.generic import generic_mobility
    from mobilitylab.analysis.grubler import grubler_of
    from mobilitylab.analysis.instantaneous import instantaneous_mobility
    from mobilitylab.core.model import Mechanism, with_geometry
    from mobilitylab.mechanisms.catalogue import build

    par = build("parallelogram with a redundant link")
    rp = instantaneous_mobility(par)
    joints = [with_geometry(j, point=(1.6, 1.01)) if j.name == "F" else j for j in par.joints]
    long = instantaneous_mobility(Mechanism(joints, motion="planar", ground="frame")).mobility
    names = "Grübler's count, the generic mobility, the rank mobility, d, the mobility with the long link"
    given = _integers(_tuple(answer, 5, names), names)
    _compare(given, (grubler_of(par), generic_mobility(par).mobility, rp.mobility, rp.defect, long), names)


# ------------------------------------------------------------- analyse your own mechanism

@_exercise("analyze-ex-own", "answer = (watt, F): your mechanism-file dictionary of a Watt six-bar and the F "
           "you predicted", "answer = (watt, 3 * (6 - 1 - 7) + 7)")
def _own(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.analysis.instantaneous import instantaneous_mobility
    from mobilitylab.core.errors import MechanismError
    from mobilitylab.core.io import mechanism_from_dict

    data, predicted = _tuple(answer, 2, "the dictionary and your predicted F")
    try:
        mech = mechanism_from_dict(data)
    except MechanismError as err:
        raise Wrong(f"the dictionary is not a valid mechanism file: {err}") from None
    if mech.motion != "planar" or any(j.type != "R" for j in mech.joints):
        raise Wrong("a Watt six-bar is planar with revolute joints only")
    if (mech.n, mech.m) != (6, 7):
        raise Wrong(f"a six-bar has 6 bodies and 7 joints; yours has {mech.n} and {mech.m}")
    degree = {b: 0 for b in mech.bodies}
    for j in mech.joints:
        for b in j.bodies:
            degree[b] += 1
    ternary = [b for b, k in degree.items() if k == 3]
    if len(ternary) != 2 or not any(set(ternary) <= set(j.bodies) for j in mech.joints):
        raise Wrong("in a Watt six-bar the two ternary links (three joints each) are joined to each other")
    F = instantaneous_mobility(mech).mobility
    if F != 1:
        raise Wrong(f"your linkage has F = {F} at the coordinates you chose: are three pins on a line?")
    if isinstance(predicted, bool) or predicted != 1:
        raise Wrong("your prediction does not match the analysis")


# ---------------------------------------------------------------- five-point contact

@_exercise("five-point-contact-ex-parallel", "answer = (f, d) for five parallel rods",
           "answer = (par.freedom, par.defect)")
def _parallel_rods(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.core.screws import linear_complex

    rng = np.random.default_rng(11)
    pts = np.column_stack([rng.normal(size=(5, 2)), np.zeros(5)])
    par = linear_complex([(q, [0, 0, 1]) for q in pts])
    given = _integers(_tuple(answer, 2, "f, d"), "f, d")
    _compare(given, (par.freedom, par.defect), "f, d")


@_exercise("five-point-contact-ex-pitch0", "answer = (f, pitch): the platform's freedom and the pitch of its "
           "screw when all five rods meet one line", "answer = (meet.freedom, sa.pitch)")
def _pitch0(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.core.screws import linear_complex

    rng = np.random.default_rng(12)
    g_point, g_dir = np.array([0.5, 0.0, 0.7]), np.array([1.0, 1.0, 0.2])
    lines = [(g_point + rng.normal() * g_dir, rng.normal(size=3)) for _ in range(5)]
    meet = linear_complex(lines)
    f, pitch = _tuple(answer, 2, "f, pitch")
    _compare(_integers((f,), "f"), (meet.freedom,), "f")
    expected = meet.screw_axis().pitch
    if isinstance(pitch, bool) or abs(float(pitch) - expected) > 1e-6:
        raise Wrong("look again at the pitch")


# ------------------------------------------------------------------ four four-bars

@_exercise("four-fourbars-ex-one", "answer = (identical, F): are the two constraints (4.8) identical (True or "
           "False), and F at a solution", 'answer = (bool(np.nanmax(np.abs(f1 - f2)) < 1e-9), r["instantaneous"])')
def _one_parallelogram(answer: Any, ns: Mapping[str, Any]) -> None:
    identical, F = _tuple(answer, 2, "identical, F")
    if not isinstance(identical, (bool, np.bool_)):
        raise Wrong("identical must be True or False")
    # as the chapter's solution asserts: not identical (max |f1 - f2| > 0.1), isolated solutions, F = 1
    if identical:
        raise Wrong("look again at whether the constraints are identical")
    _compare(_integers((F,), "F"), (1,), "F")


@_exercise("four-fourbars-ex-dependent", "answer = (component, moment): the component of the dependent loop "
           "equation as instantaneous_mobility names it (e.g. 'vx'), and the size of the moment of the "
           "self-stress in each joint (the self-stress scaled so that its largest entry is 1)",
           'answer = (res.dependent_rows[0].split(": ")[-1], float(abs(next(iter(stress.values()))[2])))')
def _dependent(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.analysis.instantaneous import instantaneous_mobility

    component, moment = _tuple(answer, 2, "component, moment")
    if "para" in ns and "p_id" in ns:
        res = instantaneous_mobility(ns["para"].joint_mechanism(*ns["p_id"], (1, 1, 1)))
        expected = res.dependent_rows[0].split(": ")[-1]
        size = float(max(abs(w[2]) for w in res.self_stresses[0].values()))
    else:  # outside the chapter: what its solution asserts
        expected, size = "w", 1.0
    if str(component).split(": ")[-1].strip() != expected:
        raise Wrong("look again at which component of the loop equation is dependent")
    _close(moment, size, 1e-6, "the moment")


# ------------------------------------------------------------ homokinetic coupling

@_exercise("homokinetic-ex-double", "answer = the largest |dphi3/dphi1 - 1| for beta1 = 30°, beta2 = 20°",
           "answer = err")
def _double_hooke(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.mechanisms.couplings import hooke_output_angle

    p = np.linspace(0, 2 * np.pi, 7201)
    phi2 = hooke_output_angle(p, np.radians(30))
    phi3 = hooke_output_angle(phi2 + np.pi / 2, np.radians(20)) - np.pi / 2
    err = float(np.max(np.abs(np.gradient(np.unwrap(phi3), p) - 1)))
    _close(answer, err, 0.02, "the largest velocity error")


@_exercise("homokinetic-ex-range", "answer = the largest shaft angle beta in degrees (to within one degree) for "
           "full turns on the symmetric branch", "answer = lo")
def _largest_angle(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.mechanisms.couplings import HomokineticCoupling

    _close(answer, 45.0, 0.2, "the angle")   # a first sanity bound; the real test follows
    cp = HomokineticCoupling()
    grid = np.linspace(0, 2 * np.pi, 73)

    def worst(bd: float) -> float:
        b = np.radians(bd)
        try:
            sol = cp.trace(grid, b)
        except Exception:
            return 0.0
        return min(cp.condition(q, b, x) for q, x in zip(grid, sol))

    a = float(answer)
    if worst(a - 1.0) <= 1e-3:
        raise Wrong("one degree below your angle shaft 1 cannot turn fully: your angle is too large")
    if worst(a + 1.0) > 1e-3:
        raise Wrong("one degree above your angle shaft 1 still turns fully: your angle is too small")


# ----------------------------------------------------------------------- shaky truss

def _truss_slid() -> Any:
    from mobilitylab.core.model import relabel, with_geometry
    from mobilitylab.mechanisms.catalogue import build
    from mobilitylab.mechanisms.truss import shaky_p36

    truss = build("shaky truss")
    p36 = shaky_p36(x=5.5)
    joints = [with_geometry(jt, point=tuple(p36)) if jt.name == "P36" else jt for jt in truss.joints]
    return relabel(truss, joints=joints, name="shaky truss, P36 slid")


@_exercise("shaky-truss-ex-slide", "answer = (rank mobility, defect d, finite mobility) with P36 slid to x = 5.5",
           'answer = (r["instantaneous"], r["defect"], r["finite"])')
def _slide(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.analysis.report import analyze

    r = analyze(_truss_slid())
    names = "the rank mobility, d, the finite mobility"
    _compare(_integers(_tuple(answer, 3, names), names), (r["instantaneous"], r["defect"], r["finite"]), names)


@_exercise("shaky-truss-ex-rod4", "answer = (Grübler's count, rank mobility, defect d, finite mobility) without "
           "rod 4", 'answer = (r["grubler"], r["instantaneous"], r["defect"], r["finite"])')
def _rod4(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.analysis.report import analyze
    from mobilitylab.core.model import Joint, Mechanism
    from mobilitylab.mechanisms.catalogue import build

    truss = build("shaky truss")
    kept = [jt for jt in truss.joints if jt.name != "P14"]
    kept = [Joint("R", ("2", "5"), name="P25", point=jt.point) if jt.name == "P245" else jt for jt in kept]
    r = analyze(Mechanism(kept, motion="planar", ground="0"))
    names = "Grübler's count, the rank mobility, d, the finite mobility"
    _compare(_integers(_tuple(answer, 4, names), names),
             (r["grubler"], r["instantaneous"], r["defect"], r["finite"]), names)


# ------------------------------------------------------------------------- tilings

@_exercise("tilings-ex-grubler", "answer = a function F(N, M): Grübler's count of the N x M patch",
           "answer = lambda N, M: 5 * (N + M) - 4 * N * M - 6")
def _tilings_grubler(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.analysis.grubler import grubler_of
    from mobilitylab.mechanisms import tilings as T

    F = _function_of(answer, 2)
    for N, M in ((7, 3), (2, 2), (3, 4), (2, 5)):
        mech = T.patch_mechanism(T.flat_patch(T.DEFAULT_QUAD, N, M))
        if F(N, M) != grubler_of(mech):
            raise Wrong("your formula disagrees with the library for some patch sizes")


@_exercise("tilings-ex-mode", "answer = (k_largest, k_odd): k of the largest angle alpha_k of cluster 1, and k "
           "of the axis n_k with the odd fold sign", "answer = (int(np.argmax(al2)) + 1, odd + 1)")
def _tilings_mode(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.mechanisms import tilings as T

    Q2 = np.array([[0.0, 0.0], [1.0, 0.0], [1.1, 0.8], [-0.3, 0.9]])
    al2 = T.cluster_angles(Q2)
    s = np.sign(T.folded_patch(Q2, 5, 4, 0.5, mode=-1).phis)
    odd = [k for k in range(4) if s[k] != np.sign(s.sum())][0]
    names = "the largest angle, the odd axis"
    _compare(_integers(_tuple(answer, 2, names), names), (int(np.argmax(al2)) + 1, odd + 1), names)


# ------------------------------------------------------------- the Bricard mechanisms

@_exercise("bricard-tri-ex-cosines", "answer = the cosine of the angle between the axes 2 and 4 along the motion, "
           "as a SymPy expression in varphi1 or a Python function of phi1 (radians)",
           "answer = -cos24_motion")
def _cosines(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.mechanisms import bricard_trihedral as bricard

    f = _function_of(answer, 1)
    for deg in (-80.0, -50.0, -10.0, 20.0):
        cfg = bricard.configuration(np.radians(deg))
        if abs(float(f(np.radians(deg))) - float(cfg.axes[1] @ cfg.axes[3])) > 1e-9:
            raise Wrong("your cosine disagrees with the mechanism's axes at some angles "
                        "(axis 4 points along -e^3_1)")


@_exercise("bricard-tri-ex-thick", "answer = the smallest distance between the plates of bodies 0 and 3 over the "
           "motion (edge 1, gamma = 28°)", "answer = best")
def _thick(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.mechanisms import bricard_trihedral as bricard
    from mobilitylab.mechanisms import chains

    fl = bricard.flap_length(np.radians(28.0))
    best = min(min(chains.triangle_distance(plates[0, i], plates[3, j]) for i in range(2) for j in range(2))
               for plates in (chains.body_plates(bricard.configuration(p1, br), fl)
                              for p1, br in bricard.motion_loop(61)))
    _close(answer, best, 0.05, "the smallest distance")


@_exercise("lb-ex-quarter", "answer = ((phi2, phi3) on branch 1, (phi2, phi3) on branch 2), in degrees, for "
           "phi1 = 90°", "answer = ((a1[1], a1[2]), (a2[1], a2[2]))")
def _quarter(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.mechanisms import bricard_line as bl

    pairs = _tuple(answer, 2, "a (phi2, phi3) pair for each branch")
    for k, pair in zip((1, 2), pairs):
        given = _tuple(pair, 2, f"(phi2, phi3) on branch {k}")
        expected = np.degrees(bl.joint_angles(np.pi / 2, k))[1:3]
        for g, e, name in zip(given, expected, ("phi2", "phi3")):
            if abs((float(g) - e + 180.0) % 360.0 - 180.0) > 1e-6:
                raise Wrong(f"look again at {name} on branch {k}")


@_exercise("lb-ex-reverse", "answer = (count, rigid): how many isolated solutions the search finds with joint 2 "
           "re-closed reversed, and whether they are rigid (True or False)",
           'answer = (len(sols2), all(analyze(bl.to_mechanism(bl.reversed_configuration(x, 2)), '
           'only=["instantaneous"])["instantaneous"] == 0 for x in sols2))')
def _reverse(answer: Any, ns: Mapping[str, Any]) -> None:
    count, rigid = _tuple(answer, 2, "count, rigid")
    # the search (bl.rigid_positions(2, starts=80, seed=1)) takes seconds: the chapter's solution asserts 8
    _compare(_integers((count,), "the count"), (8,), "the count")
    if rigid is not True and not (isinstance(rigid, np.bool_) and rigid):
        raise Wrong("look again at whether they are rigid")


# --------------------------------------------------------------------- performance

@_exercise("performance-ex-predict", "answer = your estimate, in seconds, of the dense rank test on a 50 x 50 patch",
           "answer = estimate")
def _predict(answer: Any, ns: Mapping[str, Any]) -> None:
    scaling = ns.get("scaling")
    if not isinstance(scaling, Mapping):
        raise Wrong("the recorded benchmark results (scaling) are not loaded, so there is nothing to check against")
    a = scaling["analyses"]["instantaneous (dense)"]
    last = a["runs"][-1]
    _close(answer, last["seconds"] * (2500 / last["bodies"]) ** a["exponent"], 0.1, "the estimate")


@_exercise("performance-ex-band", "answer = [w5, w10, w20]: the largest front (bodies one step of sparse_factor "
           "reaches) for K = 5, 10, 20", "answer = widths")
def _band(answer: Any, ns: Mapping[str, Any]) -> None:
    from mobilitylab.analysis.instantaneous import constraint_system
    from mobilitylab.core.linalg import sparse_factor
    from mobilitylab.mechanisms import tilings as T

    names = "w5, w10, w20"
    given = _integers(_tuple(answer, 3, names), names)
    # K = 5 and 10 are computed here (K = 20 takes long): they must agree, and the growth must be about linear
    for K, w in zip((5, 10), given):
        cs = constraint_system(T.patch_mechanism(T.folded_patch(T.DEFAULT_QUAD, K, K, 0.6).vertices))
        fac = sparse_factor(cs.K, np.repeat(np.arange(len(cs.order)), 6))
        if w != max(1 + len(step[3]) // 6 for step in fac.steps):
            raise Wrong(f"look again at K = {K}")
    ratios = np.array(given) / np.array([5, 10, 20])
    if not (ratios.max() / ratios.min() < 1.6 and given[2] < 20 * 20 / 4):
        raise Wrong("look again at K = 20")
