"""Deciding the finite mobility (:func:`finite_mobility`): the steps of :mod:`mobilitylab.analysis.finite`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from mobilitylab.analysis.finite import (
    DEFAULT_STEP,
    MAX_CONE_DIRECTIONS,
    MAX_DENSE_ENTRIES,
    RESIDUAL_FACTOR,
    SPARSE_ENTRIES,
    _second_order,
)
from mobilitylab.analysis.finite._model import LoopModel
from mobilitylab.analysis.finite._numerics import _continue, _correct, _Scaled, _svd_rank
from mobilitylab.analysis.finite._sparse import SparseScaled
from mobilitylab.analysis.instantaneous import InstantaneousResult, instantaneous_mobility
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.joints import JOINTS, joint_type
from mobilitylab.core.linalg import DEFAULT_RTOL
from mobilitylab.core.model import Mechanism


@dataclass
class FiniteResult:
    """Result of :func:`finite_mobility`.

    Attributes
    ----------
    mobility
        Finite (local) mobility: the dimension of the set of assembled
        configurations near the given one; ``None`` when unavailable.
    verdict
        One of :data:`VERDICTS`, or ``"unavailable: <why>"`` (see the module notes).
    instantaneous
        The instantaneous mobility of :func:`~mobilitylab.analysis.instantaneous.instantaneous_mobility`.
    rank
        Rank of the loop Jacobian at the configuration (dimensionless variables).
    method
        How the answer was reached: ``"first order"``, ``"regular"``,
        ``"second order (prestress stable)"`` or ``"slicing and continuation"``.
    flexes
        First-order motions (columns, joint variables in radians and lengths).
    second_order_forms
        ``Q_j`` (shape ``(self-stresses, F, F)``): the quadratic map of the
        flex coordinates into the self-stresses (module notes, step 3);
        ``None`` when not computed.
    prestress_margin
        Largest smallest eigenvalue of ``sum_j w_j Q_j`` found over unit ``w``;
        positive means prestress stable.
    slices
        For every slice tried: ``k``, whether an assembled configuration was
        found, its residual and its distance from the start; an ordinary slice
        whose Gauss-Newton correction converged also has ``"why"``: why its
        confirmation (module notes, step 4) failed (``None`` when it passed);
        the slices along second-order flexes (step 5) have ``"tangent_cone": True``
        and ``"why"``: why the branch test failed (``None`` when it passed).
    path_ranks
        Rank of the loop Jacobian at each configuration found along the
        continuation and on the slices (the first is the start).
    path_residuals
        Scaled loop residuals of the configurations along the continuation.
    step
        The distance ``h`` used.
    notes
        Remarks, for example why the finite mobility is unavailable.
    idle
        Idle freedoms (from the instantaneous analysis), included in ``mobility``.
    evidence
        What decided (module notes, "Evidence").
    """

    mobility: int | None
    verdict: str
    instantaneous: int
    rank: int | None = None
    method: str = ""
    flexes: np.ndarray | None = field(default=None, repr=False)
    second_order_forms: np.ndarray | None = field(default=None, repr=False)
    prestress_margin: float | None = None
    slices: list[dict[str, Any]] = field(default_factory=list, repr=False)
    path_ranks: list[int] = field(default_factory=list)
    path_residuals: list[float] = field(default_factory=list, repr=False)
    step: float = DEFAULT_STEP
    notes: list[str] = field(default_factory=list)
    idle: int = 0
    evidence: dict[str, Any] = field(default_factory=dict)

    @property
    def mobility_without_idle(self) -> int | None:
        """Finite mobility without the idle freedoms (``None`` when unavailable)."""
        return None if self.mobility is None else max(self.mobility - self.idle, 0)


def _has_lines(mechanism: Mechanism) -> bool:
    return any(not joint_type(mechanism.motion, j.type).finite for j in mechanism.joints)


def _verdict(finite: int, F: int, ranks: Sequence[int], r0: int, idle: int = 0) -> str:
    """The verdict of the module notes from the mobilities with idle freedoms and the ranks found.

    >>> _verdict(6, 6, [0], 0, idle=6), _verdict(6, 7, [3], 3, idle=6), _verdict(1, 2, [3, 3], 3)
    ('rigid', 'shaky', 'singular')
    """
    Fi, fi = max(F - idle, 0), max(finite - idle, 0)
    if Fi == 0:
        return "rigid"
    if fi == 0:
        return "shaky"
    if fi == Fi and all(r == r0 for r in ranks):
        return "mobile"
    return "singular"


def _unavailable(mechanism: Mechanism) -> str | None:
    """Why the finite mobility cannot be had (the joint registry's reason, in registry order), or ``None``."""
    kinds = {j.type for j in mechanism.joints}
    return next((spec.finite_unavailable for (motion, kind), spec in JOINTS.items()
                 if motion == mechanism.motion and kind in kinds and spec.finite_unavailable), None)


def finite_mobility(mechanism: Mechanism, rtol: float = DEFAULT_RTOL, *, step: float = DEFAULT_STEP,
                    samples: int = 3, path_steps: int = 4, seed: int = 0,
                    instantaneous: InstantaneousResult | None = None, method: str = "auto") -> FiniteResult:
    """Finite (local) mobility of ``mechanism`` at its given configuration.

    Parameters
    ----------
    mechanism
        A mechanism with the geometry of every joint.
    rtol
        Relative singular-value tolerance for every rank decision (as in
        :func:`~mobilitylab.analysis.instantaneous.instantaneous_mobility`); a
        configuration counts as assembled when its scaled residual is at most
        ``RESIDUAL_FACTOR * rtol``.
    step
        Slice distance and continuation step ``h`` (dimensionless, see the module notes).
    samples
        Random slices tried per dimension before the dimension is rejected.
    path_steps
        Continuation steps taken to check that the rank stays constant.
    seed
        Seed of the random slices and of the prestress search.
    instantaneous
        The result of :func:`~mobilitylab.analysis.instantaneous.instantaneous_mobility`
        for the same mechanism and ``rtol``, if already at hand (it is then
        not computed again).
    method
        ``"dense"`` (SVDs and dense least squares), ``"sparse"`` (the sparse path of
        ``mobilitylab.analysis.finite._sparse``: the same decisions, sparse linear algebra) or
        ``"auto"``: sparse when a loop part has more than :data:`SPARSE_ENTRIES` Jacobian entries.

    Returns
    -------
    FiniteResult

    Raises
    ------
    MechanismError
        If a joint has no geometry, or ``method`` is not one of the three.
    """
    if method not in ("auto", "dense", "sparse"):
        raise MechanismError(f"method must be 'auto', 'dense' or 'sparse', got {method!r}")
    inst = instantaneous or instantaneous_mobility(mechanism, rtol=rtol, self_stress=False)
    idle = int(inst.idle or 0)
    why = _unavailable(mechanism)
    if why is not None:
        notes = ["model rods with two ball joints as bodies instead"] if _has_lines(mechanism) else []
        return FiniteResult(None, f"unavailable: {why}", inst.mobility, idle=idle, notes=notes,
                            evidence={"argument": "none", "reason": why})
    parts, free = _loop_parts(mechanism)
    kw = dict(rtol=rtol, step=step, samples=samples, path_steps=path_steps, seed=seed, method=method)
    if len(parts) == 1 and free == 0:
        return _finite_part(parts[0], inst.mobility, idle, **kw)
    results = [_finite_part(part, None, 0, **kw) for part in parts]
    if any(r.mobility is None for r in results):
        bad = next(r for r in results if r.mobility is None)
        return FiniteResult(None, bad.verdict, inst.mobility, idle=idle, evidence=bad.evidence, notes=bad.notes)
    finite = free + sum(r.mobility for r in results)
    F = free + sum(r.instantaneous for r in results)
    changed = any(any(x != r.path_ranks[0] for x in r.path_ranks) for r in results if r.path_ranks)
    verdict = _verdict(finite, F, [0, 1] if changed else [0], 0, idle)
    notes = [f"{free} freedom(s) of joints on no loop (a tree part) add to {len(parts)} loop part(s) "
             f"analysed one by one"]
    parts_evidence = [dict(r.evidence, bodies=len(part.bodies), finite=r.mobility)
                      for part, r in zip(parts, results)]
    evidence: dict[str, Any] = {"argument": "no loops" if not parts else "loop parts", "free_joint_freedoms": free,
                                "parts": parts_evidence}
    branches = [b for r in results for b in r.evidence.get("branches", [])]
    if branches:
        evidence["branches"] = branches
    return FiniteResult(finite, verdict, inst.mobility, rank=sum(r.rank or 0 for r in results),
                        method="no loops" if not parts else "loop parts", idle=idle, evidence=evidence,
                        notes=notes + [n for r in results for n in r.notes],
                        path_ranks=[x for r in results for x in r.path_ranks])


def _loop_parts(mechanism: Mechanism) -> tuple[list[Mechanism], int]:
    """The parts of ``mechanism`` that hold loops (joined to the rest only by joints on no loop), and the
    total freedom of the joints on no loop (bridges).  A pin shared by several bodies keeps it whole."""
    if mechanism.loops == 0:
        return [], mechanism.sum_f
    if any(len(j.bodies) > 2 for j in mechanism.joints):
        return [mechanism], 0
    adj: dict[str, list[tuple[str, int]]] = {b: [] for b in mechanism.bodies}
    for k, p in enumerate(mechanism.pairs):
        adj[p.a].append((p.b, k))
        adj[p.b].append((p.a, k))
    # bridges by an iterative depth-first search (low links), no recursion
    disc: dict[str, int] = {}
    low: dict[str, int] = {}
    bridges: set[int] = set()
    for root in mechanism.bodies:
        if root in disc:
            continue
        disc[root] = low[root] = len(disc)
        stack = [(root, -1, iter(adj[root]))]
        while stack:
            v, via, it = stack[-1]
            for w, k in it:
                if k == via:
                    continue
                if w in disc:
                    low[v] = min(low[v], disc[w])
                else:
                    disc[w] = low[w] = len(disc)
                    stack.append((w, k, iter(adj[w])))
                    break
            else:
                stack.pop()
                if stack:
                    u = stack[-1][0]
                    low[u] = min(low[u], low[v])
                    if low[v] > disc[u]:
                        bridges.add(via)
    if not bridges:
        return [mechanism], 0
    free = sum(mechanism.pairs[k].f for k in bridges)
    # components of the loop joints
    rep = {b: b for b in mechanism.bodies}

    def find(x: str) -> str:
        while rep[x] != x:
            rep[x] = rep[rep[x]]
            x = rep[x]
        return x

    for k, p in enumerate(mechanism.pairs):
        if k not in bridges:
            rep[find(p.a)] = find(p.b)
    groups: dict[str, list[int]] = {}
    for k, p in enumerate(mechanism.pairs):
        if k not in bridges:
            groups.setdefault(find(p.a), []).append(p.index)
    parts = []
    for idx in groups.values():
        joints = [mechanism.joints[i] for i in sorted(set(idx))]
        bodies = {b for j in joints for b in j.bodies}
        ground = mechanism.ground if mechanism.ground in bodies else joints[0].bodies[0]
        parts.append(Mechanism(joints, motion=mechanism.motion, ground=ground, name=mechanism.name,
                               center=mechanism.center))
    return parts, free


def _finite_part(mechanism: Mechanism, inst_mobility: int | None, idle: int, *, rtol: float, step: float,
                 samples: int, path_steps: int, seed: int, method: str = "auto") -> FiniteResult:
    """:func:`finite_mobility` of one connected part with loops (``idle`` enters only the verdict)."""
    if inst_mobility is None:
        inst_mobility = instantaneous_mobility(mechanism, rtol=rtol, self_stress=False).mobility
    sizes = sum(p.f for p in mechanism.pairs)
    rows = mechanism.D * mechanism.loops
    sparse = rows * sizes > SPARSE_ENTRIES if method == "auto" else method == "sparse"
    F = max(int(inst_mobility), 1)
    if sparse and max(sizes, rows) * F * (F + 1) > MAX_DENSE_ENTRIES:
        why = (f"the loop part of {mechanism.n} bodies has {F} first-order motions: its flexes and "
               f"second-order forms on {max(sizes, rows)} rows would exceed {MAX_DENSE_ENTRIES:,} numbers")
        return FiniteResult(None, f"unavailable: {why}", inst_mobility, idle=idle,
                            evidence={"argument": "none", "reason": why})
    if not sparse and max(sizes, rows) * sizes > MAX_DENSE_ENTRIES:
        why = (f"the loop part of {mechanism.n} bodies has {sizes} joint variables and "
               f"{mechanism.D * mechanism.loops} loop equations: its dense analysis would exceed "
               f"{MAX_DENSE_ENTRIES:,} numbers")
        return FiniteResult(None, f"unavailable: {why}", inst_mobility, idle=idle,
                            evidence={"argument": "none", "reason": why})
    s = _Search(mechanism, rtol, step, samples, path_steps, seed, sparse=sparse, expected=inst_mobility)
    out = FiniteResult(0, "rigid", inst_mobility, rank=s.r0, flexes=s.V * s.model.var_scale[:, None], step=step,
                       idle=idle)
    if s.F != inst_mobility:
        out.notes.append(f"with slides measured in length scales the rank gives mobility {s.F}, "
                         f"the instantaneous analysis {inst_mobility}")
    out.path_ranks = [s.r0]
    if s.F == 0:
        out.method = "first order"
        out.evidence = {"argument": "first order", "rank": s.r0, "variables": s.n}
        return out
    if s.r0 == s.model.nrows:
        out.mobility, out.method = s.F, "regular"
        out.verdict = _verdict(s.F, s.F, [s.r0], s.r0, idle)
        out.evidence = {"argument": "constant rank (implicit function theorem)", "rank": s.r0,
                        "equations": s.model.nrows, "variables": s.n}
        if out.verdict == "rigid":
            out.evidence["argument"] = "first order (idle freedoms only; constant rank)"
        return out
    margin, wbest = s.second_order(out)
    if margin > max(1e-8, s.tol):
        out.verdict = _verdict(0, s.F, [s.r0], s.r0, 0)
        out.method = "second order (prestress stable)"
        out.evidence = {"argument": "prestress stability", "stress": np.round(wbest, 12).tolist(),
                        "smallest_eigenvalue": float(margin)}
        return out
    out.method = "slicing and continuation"
    finite = s.largest_dimension(out)
    s.finish(out, finite, idle)
    return out


def _canonical_basis(V: np.ndarray, seed: int) -> np.ndarray:
    """The orthonormal basis of the span of ``V`` (orthonormal columns) that depends on the span only:
    the QR factor, with a positive diagonal, of the projection of a seeded random frame ``E``.  The
    random slices are drawn in this basis, so the dense and the sparse path (whose null-space bases
    differ by a rotation) try the same slices.

    >>> V = np.linalg.qr(np.random.default_rng(0).normal(size=(5, 2)))[0]
    >>> R = np.array([[0.6, -0.8], [0.8, 0.6]])
    >>> bool(np.allclose(_canonical_basis(V, 0), _canonical_basis(V @ R, 0)))
    True
    """
    if V.shape[1] == 0:
        return V
    E = np.random.default_rng([seed, 5]).standard_normal(V.shape)
    Q, R = np.linalg.qr(V @ (V.T @ E))
    return Q * np.where(np.diag(R) < 0, -1.0, 1.0)[None, :]


SPAN_TOL = 1e-12
"""Sparse path: projections of the second-order forms onto the self-stresses below ``SPAN_TOL`` times the
largest form (round-off of the projection) span no stress direction."""


class _Search:
    """The state of one finite-mobility decision (module notes, steps 1-5)."""

    def __init__(self, mechanism: Mechanism, rtol: float, step: float, samples: int, path_steps: int,
                 seed: int, sparse: bool = False, expected: int | None = None) -> None:
        self.model = LoopModel(mechanism)
        self.sparse = sparse
        self.sm = SparseScaled(self.model) if sparse else _Scaled(self.model)
        self.rng = np.random.default_rng(seed)
        self.seed, self.rtol, self.step, self.samples, self.path_steps = seed, rtol, step, samples, path_steps
        self.tol = RESIDUAL_FACTOR * rtol
        self.n = self.model.nvars
        self.x0 = np.zeros(self.n)
        _, self.J0 = self.sm.eval(self.x0)
        if sparse:
            # a seeded random frame of the expected number of flexes borders the first rank decision
            F = min(max(int(expected or 0), 0), self.n)
            hint = np.linalg.qr(np.random.default_rng([seed, 3]).standard_normal((self.n, F)))[0]
            self.r0, self.V = self.sm.rank_null(self.J0, rtol, hint)
            self.sm.flexes0 = self.V
        else:
            self.r0, self.U, _, Vt = _svd_rank(self.J0, rtol, left=True)
            self.V = Vt[self.r0:].T
        self.F = self.n - self.r0
        self.V = _canonical_basis(self.V, seed)
        if sparse:
            self.sm.flexes0 = self.V
        self.found: dict[int, np.ndarray] = {}
        self.cone_path: list[Any] = []          # the branch found along a tangent-cone direction, if any
        self.cone_empty = False

    def second_order(self, out: FiniteResult) -> tuple[float, np.ndarray]:
        """Step 3: the second-order forms and the best prestress found."""
        self.S2 = self.sm.forms(self.V)
        if self.sparse:
            W, PS = self._stress_span()
            self.Qs = np.einsum("rc,rab->cab", W, PS)
        else:
            self.Qs = np.einsum("rc,rab->cab", self.U[:, self.r0:], self.S2)
        out.second_order_forms = self.Qs
        rng = self.rng
        if self.sparse:
            # the dense path's search draws its random starts from the stream of the slices, one
            # coordinate per self-stress: draw as many, so that both paths try the same slices
            c = self.model.nrows - self.r0
            self.rng.normal(size=(min(32, 4 * c), c))
            rng = np.random.default_rng([self.seed, 2])
        margin, wbest = _second_order._prestress(self.Qs, rng)
        out.prestress_margin = margin
        return margin, wbest

    def _stress_span(self) -> tuple[np.ndarray, np.ndarray]:
        """Sparse path: the forms projected onto the self-stresses (least-squares residuals of
        ``J0 y = S[:, a, b]``) and an orthonormal basis of their span (``._sparse``,
        "Self-stresses"); one column at least (a zero one when they all vanish)."""
        PS = np.zeros_like(self.S2)
        for a, b in zip(*np.triu_indices(self.F)):
            s = self.S2[:, a, b]
            PS[:, a, b] = PS[:, b, a] = s - self.J0.J @ self.sm.min_norm(self.J0, self.V, s)
        P = PS.reshape(PS.shape[0], -1)
        U, sv, _ = np.linalg.svd(P, full_matrices=False)
        size = float(np.linalg.norm(self.S2.reshape(self.S2.shape[0], -1), axis=1).max(initial=0.0))
        keep = sv > SPAN_TOL * size
        return (U[:, keep] if keep.any() else np.zeros((self.model.nrows, 1))), PS

    def along_cone(self, out: FiniteResult) -> bool:
        """k = 1 along the second-order flexes (module notes, step 5)."""
        size = float(np.linalg.norm(self.S2.reshape(self.S2.shape[0], -1), axis=1).max())
        cone = _second_order._tangent_cone(self.Qs, size, np.random.default_rng([self.seed, 1]))
        tried = 0
        for a, _ in cone[:MAX_CONE_DIRECTIONS]:
            for sign in (1.0, -1.0):
                br = _second_order._cone_branch(self.sm, self.J0, sign * (self.V @ a), self.step, self.rtol,
                                                self.tol, max(self.path_steps, 3))
                tried += 1
                out.slices.append({"k": 1, "found": br["ok"], "residual": br["residual"],
                                   "distance": br["distance"], "tangent_cone": True, "why": br.get("why")})
                if br["ok"]:
                    self.found[1] = br["x"]
                    self.cone_path.append(br["path"])
                    out.notes.append("the random slices of dimension 1 missed; a branch was found along a "
                                     "second-order flex (tangent cone) and followed for "
                                     f"{len(br['path'][0]) - 1} steps")
                    return True
        self.cone_empty = not cone
        if cone:
            out.notes.append(f"{len(cone)} second-order flex direction(s) found; {tried} tried, none extends "
                             f"to a curve of assembled configurations")
        else:
            out.notes.append("no second-order flex found: the tangent cone is {0} to the search's tolerance")
        return False

    def passes(self, k: int, out: FiniteResult) -> bool:
        """Step 4: does a random slice of dimension ``F - k`` meet the assembled configurations?"""
        h = self.step
        for _ in range(self.samples):
            B = np.linalg.qr(self.rng.normal(size=(self.F, k)))[0]
            M = self.V @ B
            b = self.rng.normal(size=k)
            b *= h / np.linalg.norm(b)
            ok, x, res, _ = _correct(self.sm, M @ b, M, b, self.tol, radius=4 * h)
            dist = float(np.linalg.norm(x))
            ok = ok and dist <= 4 * h
            entry: dict[str, Any] = {"k": k, "found": ok, "residual": res, "distance": dist}
            if ok:
                why = _second_order._confirm_hit(self.sm, x, M, b, h, self.rtol, self.tol,
                                                 max(self.path_steps, 3))
                entry["found"], entry["why"] = why is None, why
            out.slices.append(entry)
            if entry["found"]:
                self.found[k] = x
                return True
        return k == 1 and self.along_cone(out)

    def largest_dimension(self, out: FiniteResult) -> int:
        """The largest ``k`` that passes (binary search; ``k = 0`` always does)."""
        lo, hi = 0, self.F
        if self.passes(self.F, out):
            return self.F
        hi = self.F - 1
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if self.passes(mid, out):
                lo = mid
            else:
                hi = mid - 1
        return lo

    def finish(self, out: FiniteResult, finite: int, idle: int) -> None:
        """Ranks along what was found, the verdict and the evidence."""
        sm, ranks, arc = self.sm, [self.r0], []
        for k in sorted(self.found):
            ranks.append(sm.rank(sm.eval(self.found[k])[1], self.rtol, hint=self.V))
        if self.cone_path:
            xs, pr, res = self.cone_path[0]
            arc, ranks = list(xs), ranks + pr[1:]
            out.path_residuals = [float(np.linalg.norm(sm.eval(self.x0)[0]))] + res
        elif finite == self.F and self.path_steps > 0:
            xs, pr, res, stopped = _continue(sm, self.x0, self.V[:, 0], self.path_steps, self.step, self.rtol,
                                             self.tol)
            arc, ranks = list(xs), ranks + pr[1:]
            out.path_residuals = res
            if stopped:
                out.notes.append(f"continuation stopped after {len(xs) - 1} steps: {stopped}")
        out.mobility, out.path_ranks = finite, ranks
        if finite < idle:
            out.notes.append(f"finite mobility {finite} is below the {idle} idle freedom(s): no slice of dimension "
                             f"{finite + 1} met a confirmed configuration; an idle freedom of lower pairs (every "
                             f"joint type but U and slot) is a finite motion, so unless a U or slot joint carries "
                             f"one this is a failure of the slices, not a result (run again with another seed)")
        out.verdict = _verdict(finite, self.F, ranks, self.r0, idle)
        if finite == 0:
            what = ("second-order rigidity: the tangent-cone search found no second-order flex" if self.cone_empty else
                    "no assembled configuration found: no slice met them and no second-order flex extends")
            out.evidence = {"argument": what, "slices": len(out.slices)}
            return
        if len(arc) > 1:
            length = float(np.sum(np.linalg.norm(np.diff(np.array(arc), axis=0), axis=1)))
            out.evidence = {"argument": "traced arc", "length": length, "steps": len(arc) - 1,
                            "largest_residual": float(max(out.path_residuals, default=0.0)), "step": self.step}
        else:
            out.evidence = {"argument": "confirmed slices (each continued away from the configuration)",
                            "step": self.step}
        if out.verdict == "singular":
            out.evidence["branches"] = [{k: v for k, v in sl.items() if k != "why"}
                                        for sl in out.slices if sl["found"]]
