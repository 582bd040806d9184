"""One call that runs every analysis and returns plain, JSON-ready results.

>>> from mobilitylab.mechanisms.catalogue import build
>>> r = analyze(build("two systems sharing the fixed body"), only=["grubler", "generic"])
>>> r["grubler"], r["generic"], r["rigid_subsystems"]
(0, 1, [['0', 'a', 'b', 'c']])
"""

from __future__ import annotations

from typing import Any, Iterable

import numpy as np

from mobilitylab.analysis.finite import finite_mobility
from mobilitylab.analysis.generic import generic_mobility
from mobilitylab.analysis.grubler import grubler_of
from mobilitylab.analysis.instantaneous import instantaneous_mobility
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
        grubler, generic, rigid_subsystems, instantaneous, defect, rank,
        dependent_constraints, self_stresses, idle, idle_bodies, finite,
        verdict, rtol, notes``; values that could not be had are ``None`` and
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
        "grubler": None, "generic": None, "rigid_subsystems": None,
        "instantaneous": None, "defect": None, "rank": None, "dependent_constraints": None,
        "self_stresses": None, "idle": None, "idle_bodies": None,
        "finite": None, "verdict": None, "rtol": rtol, "notes": [],
    }
    if "grubler" in wanted:
        out["grubler"] = grubler_of(mechanism)
    if "generic" in wanted:
        g = generic_mobility(mechanism)
        out["generic"] = g.mobility
        out["rigid_subsystems"] = g.rigid_subsystems
    geometric = wanted & {"instantaneous", "idle", "finite"}
    if geometric and not mechanism.has_geometry:
        out["notes"].append("no geometry (or not for every joint): only the counts are given")
        return out
    r = None
    if wanted & {"instantaneous", "idle"}:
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
        f = finite_mobility(mechanism, rtol=rtol, instantaneous=r)
        out["finite"] = f.mobility
        out["verdict"] = f.verdict
    return out


def report(result: dict[str, Any]) -> str:
    """A readable multi-line report of :func:`analyze`'s result."""
    lines = []
    title = result["name"] or "mechanism"
    lines.append(f"{title} ({result['motion']}, fixed body {result['ground']!r})")
    lines.append(f"  bodies n = {result['bodies']}, joints m = {result['joints']}, "
                 f"sum of joint freedoms = {result['sum_f']}")
    lines.append(f"  loops = m - n + 1 = {result['loops']} ({result['topology']})")

    def show(label: str, key: str, extra: str = "") -> None:
        if result[key] is not None:
            lines.append(f"  {label:<34} {result[key]}{extra}")

    show("Grübler's formula (d = 0):", "grubler")
    show("generic (rigid subsystems merged):", "generic")
    if result.get("rigid_subsystems"):
        for comp in result["rigid_subsystems"]:
            lines.append(f"    rigid subsystem: {', '.join(comp)}")
    show("instantaneous (rank):", "instantaneous")
    show("defect d:", "defect")
    if result.get("dependent_constraints"):
        lines.append("    dependent constraints:")
        lines += [f"      {row}" for row in result["dependent_constraints"]]
    show("idle freedoms:", "idle")
    if result.get("idle_bodies"):
        for group, k in result["idle_bodies"].items():
            lines.append(f"    {group}: {k}")
    if result["finite"] is not None:
        lines.append(f"  {'finite (local) mobility:':<34} {result['finite']} ({result['verdict']})")
    elif result["verdict"]:
        lines.append(f"  {'finite (local) mobility:':<34} {result['verdict']}")
    for note in result["notes"]:
        lines.append(f"  note: {note}")
    return "\n".join(lines)
