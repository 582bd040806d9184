"""One call that runs every analysis and returns plain, JSON-ready results.

>>> from mobilitylab.mechanisms.catalogue import build
>>> r = analyze(build("two systems sharing the fixed body"), only=["grubler", "generic"])
>>> r["grubler"], r["generic"], r["rigid_subsystems"]
(0, 1, [['0', 'a', 'b', 'c']])
"""

from __future__ import annotations

import re
from typing import Any, Iterable

import numpy as np

from mobilitylab.analysis.grubler import grubler_of
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.linalg import DEFAULT_RTOL
from mobilitylab.core.model import Mechanism

ANALYSES = ("counts", "grubler", "generic", "instantaneous", "idle", "finite")
"""Names accepted by ``only`` (``instantaneous`` also gives ``defect``)."""


def analyze(mechanism: Mechanism, only: Iterable[str] | None = None,
            rtol: float = DEFAULT_RTOL) -> dict[str, Any]:
    """All results for ``mechanism`` as a dict of plain Python values.

    Parameters
    ----------
    mechanism
        The mechanism.
    only
        Subset of :data:`ANALYSES` to run (counts are always given).
    rtol
        Rank tolerance for the geometric analyses.

    Returns
    -------
    dict
        Keys ``name, motion, ground, bodies, joints, sum_f, loops, topology,
        grubler, generic, generic_method, rigid_subsystems, instantaneous, defect, rank,
        dependent_constraints, self_stresses, idle, idle_bodies, finite
        (idle freedoms included), finite_idle, finite_without_idle, verdict
        (one of :data:`~mobilitylab.analysis.finite.VERDICTS`, about the mobility
        without idle freedoms, or ``"unavailable: ..."``), finite_evidence (what
        decided, see :mod:`mobilitylab.analysis.finite`), rtol, notes``; values that could not be had are ``None`` and
        ``notes`` says why.
    """
    wanted = set(ANALYSES if only is None else only)
    bad = wanted - set(ANALYSES) - {"defect"}
    if bad:
        raise MechanismError(f"unknown analysis {sorted(bad)[0]!r} in --only "
                             f"(choose from {', '.join(ANALYSES)})")
    if "defect" in wanted:
        wanted.add("instantaneous")
    out: dict[str, Any] = {
        "name": mechanism.name, "motion": mechanism.motion, "ground": mechanism.ground,
        "bodies": mechanism.n, "joints": mechanism.m, "sum_f": mechanism.sum_f,
        "loops": mechanism.loops, "topology": mechanism.topology,
        "grubler": None, "generic": None, "generic_method": None, "rigid_subsystems": None,
        "instantaneous": None, "defect": None, "rank": None, "dependent_constraints": None,
        "self_stresses": None, "idle": None, "idle_bodies": None,
        "finite": None, "finite_idle": None, "finite_without_idle": None, "verdict": None,
        "finite_evidence": None, "rtol": rtol, "notes": [],
    }
    if "grubler" in wanted:
        out["grubler"] = grubler_of(mechanism)
    if "generic" in wanted:
        from mobilitylab.analysis.generic import generic_mobility

        g = generic_mobility(mechanism)
        out["generic"] = g.mobility
        out["generic_method"] = g.method
        out["rigid_subsystems"] = g.rigid_subsystems
    geometric = wanted & {"instantaneous", "idle", "finite"}
    if geometric and not mechanism.has_geometry:
        out["notes"].append("no geometry (or not for every joint): only the counts are given")
        return out
    r = None
    if wanted & {"instantaneous", "idle"}:
        from mobilitylab.analysis.instantaneous import instantaneous_mobility

        r = instantaneous_mobility(mechanism, rtol=rtol)
        if "instantaneous" in wanted:
            out["instantaneous"] = r.mobility
            out["defect"] = r.defect
            out["rank"] = r.rank
            out["dependent_constraints"] = r.dependent_rows
            if r.self_stresses is None:
                out["notes"].append("self-stresses not computed (system too large)")
            else:
                out["self_stresses"] = [{k: np.round(v, 12).tolist() for k, v in s.items()
                                         if np.any(np.abs(v) > 1e-9)} for s in r.self_stresses]
        if "idle" in wanted:
            out["idle"] = r.idle
            out["idle_bodies"] = r.idle_bodies
    if "finite" in wanted:
        from mobilitylab.analysis.finite import finite_mobility

        f = finite_mobility(mechanism, rtol=rtol, instantaneous=r)
        out["finite"] = f.mobility
        out["finite_idle"] = f.idle
        out["finite_without_idle"] = f.mobility_without_idle
        out["verdict"] = f.verdict
        out["finite_evidence"] = _plain_evidence(f.evidence)
    return out


def _plural(k: int, word: str) -> str:
    return f"{k} {word}" if k == 1 else f"{k} {word}s"


def _and(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _why(result: dict[str, Any]) -> str:
    """Why the mobility differs from Grübler's count, or that it does not."""
    g, d = result.get("grubler"), result.get("defect")
    if g is None:
        return ""
    if d is None:
        generic = result.get("generic")
        if generic is not None and generic != g:
            return f"Grübler says {g}, generic geometry of these joints gives {generic}"
        return f"Grübler says {g}"
    if d == 0:
        return "Grübler's count is right: no dependent constraints"
    rows = result.get("dependent_constraints")
    if rows is None:
        return f"Grübler says {g}, the defect d = {d} (dependent constraints not listed)"
    loops = []
    for row in rows:
        m = re.match(r"loop (\d+)", row)
        if m and m.group(1) not in loops:
            loops.append(m.group(1))
    parts = []
    if rows:
        where = (f" in loop {loops[0]}" if len(loops) == 1
                 else f" in loops {_and(loops)}" if loops else "")
        parts.append(f"{_plural(len(rows), 'dependent constraint')}{where}")
    if d > len(rows):
        parts.append(f"{_plural(d - len(rows), 'dependent constraint')} within joints "
                     f"(their freedom exceeds the nominal f)")
    return f"Grübler says {g}, the defect d = {d} comes from {' and '.join(parts)}"


def _idle_words(result: dict[str, Any]) -> str:
    idle = result.get("idle")
    if not idle:
        return ""
    groups = list(result.get("idle_bodies") or {})
    named = f" ({_and(groups)} {'turns' if len(groups) == 1 else 'each turn'} alone)" if groups else ""
    rest = result.get("finite_without_idle")
    if rest is None and result.get("finite") is None and result.get("instantaneous") is not None:
        rest = result["instantaneous"] - idle
    without = f", {rest} without {'it' if idle == 1 else 'them'}" if rest is not None else ""
    return f"{_plural(idle, 'idle freedom')}{named}{without}"


def headline(result: dict[str, Any]) -> str:
    """The first line of the report: ``F = ...``, what kind of mobility it is, and why.

    ``F`` is the finite mobility where it is known, otherwise the instantaneous
    (first-order, rank) mobility, otherwise the generic count (no geometry),
    otherwise Grübler's count; the line says which, gives the verdict, explains a
    difference from Grübler's count by the defect and its dependent
    constraints, and names idle freedoms.

    Parameters
    ----------
    result
        The dict of :func:`analyze`.

    Returns
    -------
    str
        One line starting with ``F =``.

    Examples
    --------
    >>> from mobilitylab.mechanisms.catalogue import build
    >>> print(headline(analyze(build("planar four-bar as spatial"))))
    F = 1 (finite mobility: mobile; Grübler says -2, the defect d = 3 comes from 3 dependent constraints in loop 1)
    >>> print(headline(analyze(build("shaky truss"))))  # doctest: +NORMALIZE_WHITESPACE
    F = 0 (finite mobility: shaky, 1 first-order motion that does not extend; Grübler says 0,
    the defect d = 1 comes from 1 dependent constraint in loop 3)
    """
    fin, inst, verdict = result.get("finite"), result.get("instantaneous"), result.get("verdict") or ""
    why, idle = _why(result), _idle_words(result)
    if fin is not None:
        F = fin
        if verdict.startswith("shaky") and inst is not None and inst > fin:
            verb = "does" if inst - fin == 1 else "do"
            state = f"shaky, {_plural(inst - fin, 'first-order motion')} that {verb} not extend"
        elif verdict.startswith("singular") and inst is not None:
            state = f"singular, the rank changes here: {inst} first-order, {fin} finite"
        else:
            state = verdict.split(" (")[0] or "finite"
        kind = f"finite mobility: {state}"
    elif inst is not None:
        F = inst
        reason = verdict.removeprefix("unavailable: ").split(";")[0] if verdict else "not computed"
        kind = f"instantaneous (first-order) mobility; finite mobility unavailable: {reason}"
    elif result.get("generic") is not None:
        F = result["generic"]
        kind = "generic count; no geometry given, so no rank or finite analysis"
        why = why if why != f"Grübler says {F}" else ""
    else:
        F = result.get("grubler")
        kind = "Grübler count only"
        why = ""
    parts = [kind] + [p for p in (idle, why) if p]
    return f"F = {F} ({'; '.join(parts)})"


def report(result: dict[str, Any]) -> str:
    """A readable multi-line report of :func:`analyze`'s result, opening with :func:`headline`.

    Examples
    --------
    >>> from mobilitylab.mechanisms.catalogue import build
    >>> print(report(analyze(build("planar four-bar"))))
    F = 1 (finite mobility: mobile; Grübler's count is right: no dependent constraints)
    planar four-bar (planar, fixed body 'frame')
      bodies n = 4, joints m = 4, sum of joint freedoms = 4
      loops = m - n + 1 = 1 (single loop)
      Grübler count (no defect):               1
      generic count (rigid subsystems merged): 1
        generic method: pebble game (Tay)
      instantaneous mobility (rank):           1
      defect d (rank count - Grübler count):   0
      idle freedoms:                           0
      finite (local) mobility:                 1 (mobile)
        evidence: constant rank (implicit function theorem)
    """
    lines = [headline(result)]
    title = result["name"] or "mechanism"
    lines.append(f"{title} ({result['motion']}, fixed body {result['ground']!r})")
    lines.append(f"  bodies n = {result['bodies']}, joints m = {result['joints']}, "
                 f"sum of joint freedoms = {result['sum_f']}")
    lines.append(f"  loops = m - n + 1 = {result['loops']} ({result['topology']})")

    def show(label: str, key: str, extra: str = "") -> None:
        if result.get(key) is not None:
            lines.append(f"  {label:<40} {result[key]}{extra}")

    show("Grübler count (no defect):", "grubler")
    show("generic count (rigid subsystems merged):", "generic")
    if result.get("generic_method"):
        lines.append(f"    generic method: {result['generic_method']}")
    if result.get("rigid_subsystems"):
        for comp in result["rigid_subsystems"]:
            lines.append(f"    rigid subsystem: {', '.join(comp)}")
    show("instantaneous mobility (rank):", "instantaneous")
    show("defect d (rank count - Grübler count):", "defect")
    if result.get("dependent_constraints"):
        lines.append("    dependent constraints:")
        lines += [f"      {row}" for row in result["dependent_constraints"]]
    show("idle freedoms:", "idle")
    if result.get("idle_bodies"):
        for group, k in result["idle_bodies"].items():
            lines.append(f"    {group}: {k}")
    if result.get("finite") is not None:
        idle = result.get("finite_idle") or 0
        extra = f"; {result['finite_without_idle']} without the {idle} idle" if idle else ""
        lines.append(f"  {'finite (local) mobility:':<40} {result['finite']} ({result['verdict']}{extra})")
    elif result.get("verdict"):
        lines.append(f"  {'finite (local) mobility:':<40} {result['verdict']}")
    if result.get("finite_evidence"):
        lines.append(f"    evidence: {evidence_line(result['finite_evidence'])}")
    for note in result["notes"]:
        lines.append(f"  note: {note}")
    return "\n".join(lines)


def _plain_evidence(evidence: dict[str, Any]) -> dict[str, Any]:
    """The evidence dict with numpy values turned into plain ones (JSON-ready)."""
    def plain(v: Any) -> Any:
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        if isinstance(v, np.ndarray):
            return v.tolist()
        if isinstance(v, (np.floating, np.integer, np.bool_)):
            return v.item()
        return v
    return plain(evidence)


def evidence_line(evidence: dict[str, Any]) -> str:
    """One line that says what decided the finite mobility.

    >>> evidence_line({"argument": "traced arc", "length": 0.08, "steps": 4, "largest_residual": 1e-15})
    'traced arc: length 0.08, steps 4, largest residual 1e-15'
    >>> evidence_line({"argument": "prestress stability", "stress": [1.0], "smallest_eigenvalue": 0.25})
    'prestress stability: smallest eigenvalue 0.25 of the stress form'
    """
    arg = evidence.get("argument", "")
    if arg == "traced arc":
        return (f"traced arc: length {evidence['length']:.3g}, steps {evidence['steps']}, "
                f"largest residual {evidence['largest_residual']:.1g}")
    if arg == "prestress stability":
        return f"prestress stability: smallest eigenvalue {evidence['smallest_eigenvalue']:.3g} of the stress form"
    extra = []
    if "branches" in evidence:
        extra.append(f"{len(evidence['branches'])} branch(es) found")
    if "parts" in evidence:
        extra.append(f"{len(evidence['parts'])} loop part(s) and {evidence['free_joint_freedoms']} free joint "
                     f"freedom(s)")
    if "reason" in evidence:
        extra.append(evidence["reason"])
    return arg + (f" ({'; '.join(extra)})" if extra else "")
