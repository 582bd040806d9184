"""Finite (local) mobility: the dimension of the set of assembled configurations near the given one.

The rank of the loop equations (:mod:`mobilitylab.analysis.instantaneous`) counts the
*first-order* motions at one configuration.  That count can overstate what the
mechanism can do: two bars pinned end to end between two fixed points, in a
straight line, have one first-order motion (the middle pin may start to move
sideways) and cannot move at all.  The book's overconstrained mechanisms
(Bennett, Sarrus, Bricard, Sect. 4.2) are the opposite case: Grübler's formula
says they are rigid, but the dependent constraints persist along a finite
motion (Wittenburg, Kinematics, Sect. 4.1-4.2).  This module decides which
case is at hand, numerically and with stated tolerances.

The configuration model
-----------------------
Every joint freedom gets one joint variable ``q`` (radians for turns, lengths
for slides), zero at the given configuration.  A joint with ``f`` freedom
twists ``S_1, ..., S_f`` (the rows of its twist basis, :mod:`mobilitylab.core.model`)
is modelled as a chain of ``f`` one-freedom joints: body ``b`` has the pose
``exp(S_1 q_1) ... exp(S_f q_f)`` relative to body ``a`` (:mod:`mobilitylab.core.kinematics`).
So the first row is fixed in body ``a`` and every later row is carried by the
previous ones.  This is exact for

* spatial ``R``, ``P``, ``H``, ``C`` (the two rows commute), ``S`` (three turns
  about axes through the centre: every rotation near the identity), ``E``
  (turn about the normal and two slides: every planar displacement), ``U``
  (``axes[0]`` is fixed in body ``a``, ``axes[1]`` in body ``b``, as in a Hooke's
  joint);
* planar ``R``, ``P`` and ``slot``; for the slot the model is a pin fixed in
  body ``a`` sliding in a slot of body ``b`` (the slot direction turns with ``b``);
* spherical ``R``.

For ``twists`` joints the chain is the model, by definition (the file states
only first-order freedoms).  For ``lines`` joints (point contacts, two-ball
rods) the finite motion depends on the shapes of the contacting surfaces, which
a mechanism file does not give; :func:`finite_mobility` then returns
``mobility=None`` with a verdict that says so, and chapters model rods as bodies
with ball joints instead.

Loop closure
------------
The cycle basis is the one of :func:`mobilitylab.analysis.instantaneous.loop_system`
(the spanning tree of :meth:`~mobilitylab.core.model.Mechanism.spanning_tree`):
tree joints give every body a pose ``T``, and the chord joining body ``a`` to
body ``b`` (relative pose ``G``) closes its loop when
``E = T_b (T_a G)^{-1}`` is the identity.  The residual of the loop is the
``D``-vector ``log E`` (the twist whose exponential is ``E``), with its
translational part divided by the length scale as in the instantaneous
analysis.  Its Jacobian at ``q = 0`` is the instantaneous loop matrix
(``tests/test_finite.py`` checks this).  Newton's method uses the
fixed-frame velocity Jacobian of the loop poses, which equals the derivative
of the residual wherever the loops are closed.

Deciding the finite mobility
----------------------------
``x`` below is ``q`` with slides divided by the length scale ``L``, so that all
variables are dimensionless.  Let ``A`` be the Jacobian at ``x = 0``, ``r`` its
rank (relative tolerance ``rtol``), ``F = n_x - r`` the instantaneous mobility.

1. ``F = 0``: rigid (first order already).
2. No loops, or ``A`` of full row rank (no self-stress): by the implicit
   function theorem the assembled configurations form a manifold of dimension
   ``F`` near ``x = 0``, and the rank cannot change nearby: mobile with
   finite mobility ``F``.
3. Second order.  With ``V`` an orthonormal basis of the first-order flexes
   (the null space of ``A``) and ``W`` one of the self-stresses (the left null
   space), a flex ``v = V a`` extends to a second-order motion
   ``x(t) = t v + t^2 w / 2`` exactly when ``A w + H(v, v) = 0`` is solvable,
   i.e. when ``W^T H(v, v) = 0``.  ``H(v, v)`` is the second derivative of the
   residual along ``t v``: ``sum_{i<j} v_i v_j [X_i, X_j]`` over the twists
   ``X_i`` in the order of the loop's product of exponentials (the second
   term of the Baker-Campbell-Hausdorff series).  We compute the quadratic map
   ``a -> Q(a) = W^T H(V a, V a)`` as one symmetric ``F x F`` matrix per
   self-stress (:attr:`FiniteResult.second_order_forms`), and search for a
   combination of self-stresses ``w`` that makes ``sum_j w_j Q_j`` positive
   definite (projected supergradient ascent on its smallest eigenvalue, which
   is concave in ``w``).  If one is found the configuration is *prestress
   stable*, which implies that it is isolated (Connelly and Whiteley's
   argument: ``w . residual`` would grow quadratically along any motion):
   finite mobility 0.  With one flex this is exactly "``Q(1) != 0``".
4. Otherwise, numerical slicing and continuation.  The local dimension is at
   least ``k`` when a random ``(F - k)``-dimensional slice of the flex space at
   distance ``h`` from the configuration meets the set of assembled
   configurations: solve ``residual(x) = 0, M^T x = b`` (``M`` a random
   orthonormal ``k``-frame in the flex space, ``|b| = h``) by Gauss-Newton from
   ``x = M b``.  The test is monotone in ``k``; the largest ``k`` that passes
   (binary search) is the finite mobility.  A solution ``x`` is a hit when its
   residual is at most ``10 rtol`` and it lies within ``4 h`` of the start;
   it counts only when confirmed as a tangent-cone branch is (step 5): the
   slice in the same direction at distance ``h / 2`` (``M^T x = b / 2``) must
   meet the assembled configurations too (within ``2 h``), and
   ``max(path_steps, 3)`` continuation steps of ``h`` from ``x``, starting away
   from ``x = 0``, must all succeed and move away from it.  Otherwise the
   slice is recorded as not found, with the reason in its ``"why"``.  The
   confirmation is needed because near-singular shaky configurations can leave
   an irremovable residual ``c h^p`` below ``10 rtol`` (the elliptic trammel
   whose tracing point is pinned to a bar from its centre of curvature, at
   bar angle 0.1 and tracing point at 0.7 of the bar: about ``5e-9``); the
   residual grows along the continuation, which stops (there the Jacobian
   has full rank) or creeps.  Requiring Gauss-Newton to converge
   quadratically to round-off instead was rejected: a real hit on a
   partly shaky mechanism (a four-bar next to collinear bars) lies on a
   singular slice system and converges only linearly.
   With ``k = F`` the mechanism is then followed for ``path_steps`` steps of
   length ``h`` (:func:`finite_motion`), and the rank is recorded at every
   configuration found.
5. Tangent cone, before ``k = 1`` is rejected.  At a bifurcation the random
   slices can miss a real branch: the branch crosses the slice far from the
   start ``M b`` when its tangent is nearly parallel to the slice, and
   Gauss-Newton from a random first-order flex, far from the tangent of any
   branch, does not converge (the flat quadrilateral tiling, whose folded
   family passes through it, is the example of :mod:`mobilitylab.mechanisms.tilings`).
   The tangent of every curve of assembled configurations through ``x = 0``
   lies in the *second-order tangent cone*: the unit flexes ``v = V a`` with
   ``Q_j(a, a) = 0`` for every self-stress ``j``.  So before ``k = 1`` fails
   (and in particular before the answer 0 is given when the prestress test did
   not decide) we search that cone: minimise ``sum_j Q_j(a, a)^2`` on the unit
   sphere (Levenberg-Marquardt in its tangent plane) from :data:`CONE_STARTS`
   seeded random starts, the eigenvectors of every ``Q_j`` and those of
   ``sum_j Q_j^2``, and accept ``a`` when
   ``sqrt(sum_j Q_j(a, a)^2) <= CONE_TOL * s``, ``s`` the largest Frobenius
   norm of the second-derivative forms on the flex space (one per residual
   row; ``|Q_j| <= s``).  At most :data:`MAX_CONE_DIRECTIONS` distinct
   directions are tried, each with both signs (a cusp has one half-branch).
   For each, the second-order predictor ``x = d v + (d^2 / 2) u``, with ``u``
   the least-squares solution of ``A u = -H(v, v)`` (solvable because
   ``W^T H(v, v) = 0``), is corrected by Gauss-Newton on the closure equations
   and the single slice condition ``v . x = d``, for ``d = h`` and ``d = h / 2``
   (a curve through ``x = 0``, not another piece of the assembled set passing
   nearby); both must converge (residual at most ``10 rtol``, within ``4 d``).
   The point at ``h`` is then continued for ``max(path_steps, 3)`` steps of
   ``h``, which must all succeed and move away from ``x = 0``.  Then ``k = 1``
   passes (finite mobility at least 1); the slices of this search are marked
   ``"tangent_cone": True`` in :attr:`FiniteResult.slices`, and the
   continuation supplies :attr:`FiniteResult.path_ranks`.  A second-order flex
   that does not extend (an obstruction of order ``p >= 3``) leaves a residual
   of order ``h^p`` on the slice that Gauss-Newton cannot remove, and one
   that grows along the continuation; the correction fails and the search
   goes on.  If the cone is empty (up to ``CONE_TOL``) the configuration is
   second-order rigid, hence isolated (by the curve selection lemma a
   non-isolated configuration has an analytic curve through it, whose first
   non-zero derivative is a second-order flex), and the answer 0 stands.
   The search only helps ``k = 1``: a branch of dimension ``k >= 2`` through a
   bifurcation that the random slices miss is reported with dimension 1.

``h`` is :data:`DEFAULT_STEP` ``= 0.02`` (radians, or ``0.02 L`` of slide): small
against the size of the mechanism, large against the tolerances, so that an
infinitesimal-only flex leaves a residual of order ``h^2 = 4e-4`` that no Newton
iteration can remove.  A configuration closer than about ``h`` to another
singular configuration can be misjudged; pass a smaller ``step``.  So can a
flex whose obstruction is of high order with a small coefficient: its residual
``c h^p`` may fall below ``10 rtol``; a larger ``step`` separates it.

Verdicts (:attr:`FiniteResult.verdict`): one vocabulary
---------------------------------------------------------
Idle freedoms (``idle``, :func:`~mobilitylab.analysis.instantaneous.instantaneous_mobility`:
a body or a chain of bodies that moves alone, such as a rod spinning between
two balls) are real finite motions that move nothing else; every verdict is
about the mobility *without* them, ``F' = F - idle`` (instantaneous) and
``f' = finite - idle`` (finite), and both numbers are reported
(:attr:`FiniteResult.mobility` with the idle freedoms,
:attr:`FiniteResult.mobility_without_idle` without).

``"rigid"``
    ``F' = 0``: no first-order motion apart from idle ones (so ``f' = 0``).
    A platform on six generic rods is rigid, with its six idle spins.
``"shaky"``
    ``F' > 0`` but ``f' = 0``: no assembled configuration near the given one
    apart from idle motions; the first-order flexes do not extend.
``"mobile"``
    ``f' = F' > 0`` and the rank of the loop equations the same at every
    configuration found nearby.
``"singular"``
    ``0 < f' < F'`` (some flexes extend, others do not: a bifurcation or a
    partly shaky mechanism), or a rank along the motion that differs from the
    rank at the given configuration.
``"unavailable: ..."``
    ``lines`` joints (the finite motion depends on the contact surfaces) and
    ``twists`` joints (they state first-order freedoms only); ``mobility`` is
    ``None`` and the verdict says why.

Evidence (:attr:`FiniteResult.evidence`)
----------------------------------------
A dict whose ``"argument"`` names what decided, with its numbers: ``"first
order"`` (no first-order motion but idle ones); ``"no loops"`` (a tree: the
configurations are the product of the joint motions); ``"constant rank
(implicit function theorem)"`` (full row rank: a manifold); ``"prestress
stability"`` with the ``"stress"`` (coefficients on the self-stress basis) and
the ``"smallest_eigenvalue"`` of its second-order form; ``"second-order
rigidity"`` (no second-order flex extends, no slice met); ``"traced arc"``
with its ``"length"``, ``"steps"`` and ``"largest_residual"``; a singular
verdict adds the ``"branches"`` found (slices that met the assembled
configurations).  Parts of the mechanism joined only through joints on no
loop (bridges) are analysed one by one and their results added, so a tree or
a long open chain never builds a loop system; each part is bounded by
:data:`MAX_DENSE_ENTRIES`.

Examples
--------
>>> from mobilitylab.mechanisms.catalogue import build
>>> r = finite_mobility(build("Bennett linkage"))
>>> r.instantaneous, r.mobility, r.verdict
(1, 1, 'mobile')
>>> from mobilitylab.core.model import Joint, Mechanism
>>> straight = Mechanism([Joint("R", ("frame", "bar1"), point=(0, 0)),
...                       Joint("R", ("bar1", "bar2"), point=(1, 0)),
...                       Joint("R", ("bar2", "frame"), point=(2, 0))], motion="planar")
>>> r = finite_mobility(straight)
>>> r.instantaneous, r.mobility, r.verdict
(1, 0, 'shaky')

The flat quadrilateral tiling is a bifurcation point of its folded family;
the random slices miss the branches here, the tangent cone (step 5) finds one:

>>> from mobilitylab.mechanisms.tilings import DEFAULT_QUAD, flat_patch, patch_mechanism
>>> r = finite_mobility(patch_mechanism(flat_patch(DEFAULT_QUAD, 3, 3)))
>>> r.instantaneous, r.mobility, r.verdict
(4, 1, 'singular')
>>> [s["k"] for s in r.slices if s["found"]], r.slices[-1].get("tangent_cone")
([1], True)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from mobilitylab.analysis.instantaneous import (
    InstantaneousResult,
    instantaneous_mobility,
    scale_vector,
)
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.joints import JOINTS, joint_type, moved_geometry
from mobilitylab.core.kinematics import group
from mobilitylab.core.linalg import DEFAULT_RTOL, numerical_rank
from mobilitylab.core.model import Mechanism, with_geometry

DEFAULT_STEP = 0.02
"""Distance ``h`` of the slices and continuation steps of :func:`finite_mobility` (dimensionless)."""

DEFAULT_MOTION_STEP = 0.05
"""Default step of :func:`finite_motion` (radians, or this fraction of the length scale for slides)."""

RESIDUAL_FACTOR = 10.0
"""A configuration counts as assembled when its scaled loop residual is at most ``RESIDUAL_FACTOR * rtol``."""

MAX_NEWTON = 40
"""Most Gauss-Newton iterations of one correction."""

CONE_TOL = 1e-8
"""A unit flex coordinate vector ``a`` is a second-order flex (lies in the tangent cone) when
``sqrt(sum_j Q_j(a, a)^2) <= CONE_TOL * max_j |Q_j|_F`` (module notes, step 5)."""

CONE_STARTS = 16
"""Random starts of the tangent-cone search, besides the eigenvectors of the forms."""

CONE_ITERATIONS = 60
"""Levenberg-Marquardt iterations of the tangent-cone search (all starts at once)."""

MAX_CONE_DIRECTIONS = 8
"""Most distinct tangent-cone directions (each with both signs) tried as branch tangents."""

VERDICTS = ("rigid", "shaky", "mobile", "singular")
"""The verdicts for mechanisms whose finite mobility can be computed; idle freedoms (a rod spinning
between two balls) are left out of every verdict and reported on their own (module notes)."""

MAX_DENSE_ENTRIES = 20_000_000
"""Largest dense matrix (numbers, about 160 MB) that the finite analysis of one loop part allocates."""
"""The verdicts for mechanisms whose finite mobility can be computed."""


# --------------------------------------------------------------------------- configuration model
class LoopModel:
    """Joint variables and loop closure equations of a mechanism (see the module notes).

    Parameters
    ----------
    mechanism
        A mechanism with the geometry of every joint and no ``lines`` joints.

    Attributes
    ----------
    mechanism, group
        The mechanism and its :class:`~mobilitylab.core.kinematics.MotionGroup`.
    columns
        For every joint variable, the index into ``mechanism.pairs`` and the row
        of that joint's twist basis (the column order of
        :func:`mobilitylab.analysis.instantaneous.loop_system`).
    labels
        A readable name for every variable.
    var_scale
        1 for turns, the length scale for slides (twists with zero rotation):
        ``q = var_scale * x``.
    scale
        Row scaling of the residual (:func:`~mobilitylab.analysis.instantaneous.scale_vector`).

    Examples
    --------
    >>> from mobilitylab.mechanisms.catalogue import build
    >>> model = LoopModel(build("planar four-bar"))
    >>> model.nvars, model.nrows
    (4, 3)
    >>> float(np.abs(model.residual(np.zeros(4))).max())
    0.0
    """

    def __init__(self, mechanism: Mechanism) -> None:
        if not mechanism.has_geometry:
            missing = [p.label for p in mechanism.pairs if p.twists is None]
            raise MechanismError(f"finite mobility needs the geometry of every joint; {missing[0]} has none")
        lines = [p.label for p in mechanism.pairs
                 if not joint_type(mechanism.motion, mechanism.joints[p.index].type).finite]
        if lines:
            raise MechanismError(f"{lines[0]}: finite motion is not defined for 'lines' (point contact) joints: "
                                 f"it depends on the contact surfaces, which the mechanism does not give")
        self.mechanism = mechanism
        self.group = group(mechanism.motion)
        self.D = mechanism.D
        self.tree, self.chords, self.parent = mechanism.spanning_tree()
        pairs = mechanism.pairs
        self.columns: list[tuple[int, int]] = []
        self.col_start: list[int] = []
        for k, p in enumerate(pairs):
            self.col_start.append(len(self.columns))
            self.columns.extend((k, t) for t in range(p.twists.shape[0]))
        self.nvars = len(self.columns)
        self.nrows = self.D * len(self.chords)
        self.labels = [f"{pairs[k].label} [{t + 1}]" if pairs[k].twists.shape[0] > 1 else pairs[k].label
                       for k, t in self.columns]
        L = mechanism.length_scale()
        self.length = L
        self.scale = scale_vector(mechanism)
        vs = []
        for k, t in self.columns:
            S = pairs[k].twists[t]
            rot = S[:3] if mechanism.motion != "planar" else S[:1]
            vs.append(L if (mechanism.motion != "spherical" and np.linalg.norm(rot) == 0.0) else 1.0)
        self.var_scale = np.array(vs)
        # bodies in breadth-first order (the parent dict is filled that way)
        self.order = [b for b in self.parent if self.parent[b][1] is not None]
        self._sequences = [self._loop_sequence(c) for c in self.chords]

        def tree_path(body: str) -> list[int]:
            ks = []
            while self.parent[body][1] is not None:
                ks.append(self.parent[body][1])
                body = self.parent[body][0]
            return ks

        self._paths = [(tree_path(pairs[c].b), tree_path(pairs[c].a)) for c in self.chords]

    # ------------------------------------------------------------------ pieces
    def _joint(self, k: int, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Relative pose ``G`` of joint ``k`` and its twists ``Z`` (columns) in the frame of body ``a``."""
        g = self.group
        S = self.mechanism.pairs[k].twists
        c0 = self.col_start[k]
        G = g.identity()
        Z = np.empty((self.D, S.shape[0]))
        for t in range(S.shape[0]):
            Z[:, t] = S[t] if t == 0 else g.adjoint(G) @ S[t]
            G = G @ g.exp(S[t], float(q[c0 + t]))
        return G, Z

    def _loop_sequence(self, c: int) -> tuple[np.ndarray, np.ndarray]:
        """Twists (rows, signed) and variable indices of loop ``c``'s product of exponentials at q = 0."""
        pairs = self.mechanism.pairs

        def factors(k: int, inverse: bool) -> list[tuple[np.ndarray, int]]:
            S = pairs[k].twists
            c0 = self.col_start[k]
            out = [(S[t], c0 + t) for t in range(S.shape[0])]
            return [(-s, i) for s, i in reversed(out)] if inverse else out

        def path(body: str) -> list[tuple[np.ndarray, int]]:
            seq: list[tuple[np.ndarray, int]] = []
            chain = []
            while self.parent[body][1] is not None:
                chain.append(body)
                body = self.parent[body][0]
            for y in reversed(chain):
                k = self.parent[y][1]
                seq += factors(k, inverse=(pairs[k].a == y))
            return seq

        pc = pairs[c]
        seq = path(pc.b) + factors(c, inverse=True)
        seq += [(-s, i) for s, i in reversed(path(pc.a))]
        return np.array([s for s, _ in seq]), np.array([i for _, i in seq], dtype=int)

    def poses(self, q: Sequence[float]) -> dict[str, np.ndarray]:
        """Pose of every body (fixed frame) for the joint variables ``q``.

        Spatial: 4 x 4 homogeneous; planar: 3 x 3 homogeneous; spherical: 3 x 3
        rotation about the mechanism's centre.  Loops are not closed here: the
        poses follow the spanning tree.
        """
        return self._evaluate(np.asarray(q, float), jacobian=False)[2]

    def _evaluate(self, q: np.ndarray, jacobian: bool = True):
        g = self.group
        pairs = self.mechanism.pairs
        if q.shape != (self.nvars,):
            raise MechanismError(f"expected {self.nvars} joint variables, got shape {q.shape}")
        T = {self.mechanism.ground: g.identity()}
        cur: dict[int, np.ndarray] = {}      # fixed-frame twists of tree joints, signed child-from-parent
        joints = {}
        for y in self.order:
            x, k = self.parent[y]
            G, Z = self._joint(k, q)
            joints[k] = (G, Z)
            if pairs[k].b == y:
                T[y] = T[x] @ G
                if jacobian:
                    cur[k] = g.adjoint(T[x]) @ Z
            else:
                T[y] = T[x] @ g.inverse(G)
                if jacobian:
                    cur[k] = -(g.adjoint(T[y]) @ Z)
        res = np.zeros(self.nrows)
        Jac = np.zeros((self.nrows, self.nvars)) if jacobian else None
        D = self.D
        for l, c in enumerate(self.chords):
            p = pairs[c]
            G, Z = self._joint(c, q)
            joints[c] = (G, Z)
            E = T[p.b] @ g.inverse(T[p.a] @ G)
            res[D * l:D * (l + 1)] = self.scale * g.log(E)
            if jacobian:
                # d(E) E^-1 = xi_b - Ad_E (xi_a + Ad_{T_a} Z_c dq_c), xi = fixed-frame body velocities
                Jl = np.zeros((D, self.nvars))
                AdE = g.adjoint(E)
                path_b, path_a = self._paths[l]
                for k in path_b:
                    c0 = self.col_start[k]
                    Jl[:, c0:c0 + cur[k].shape[1]] += cur[k]
                for k in path_a:
                    c0 = self.col_start[k]
                    Jl[:, c0:c0 + cur[k].shape[1]] -= AdE @ cur[k]
                c0 = self.col_start[c]
                Jl[:, c0:c0 + Z.shape[1]] -= AdE @ (g.adjoint(T[p.a]) @ Z)
                Jac[D * l:D * (l + 1)] = self.scale[:, None] * Jl
        return res, Jac, T, joints

    # ------------------------------------------------------------------ public evaluation
    def residual(self, q: Sequence[float]) -> np.ndarray:
        """Scaled loop residual ``(scale * log E_l)`` stacked over the loops, for variables ``q``."""
        return self._evaluate(np.asarray(q, float), jacobian=False)[0]

    def jacobian(self, q: Sequence[float]) -> np.ndarray:
        """Scaled fixed-frame velocity Jacobian of the loop poses (``nrows x nvars``) at ``q``.

        At ``q = 0`` it is the matrix ``A`` of :func:`~mobilitylab.analysis.instantaneous.loop_system`.
        """
        return self._evaluate(np.asarray(q, float))[1]

    def second_derivative(self, v: Sequence[float]) -> np.ndarray:
        """``d^2/dt^2 residual(t v)`` at ``t = 0`` (``v`` in the units of ``q``).

        ``sum_{i<j} v_i v_j [X_i, X_j]`` over each loop's product of exponentials.

        >>> from mobilitylab.mechanisms.catalogue import build
        >>> model = LoopModel(build("planar four-bar"))
        >>> model.second_derivative(np.zeros(4))
        array([0., 0., 0.])
        """
        v = np.asarray(v, float)
        return self.second_order_forms(v[:, None])[:, 0, 0]

    def second_order_forms(self, V: np.ndarray) -> np.ndarray:
        """Symmetric second-derivative forms on the span of the columns of ``V``.

        Returns ``S`` of shape ``(nrows, k, k)`` with
        ``d^2/dt^2 residual(t V a) = sum_{alpha, beta} a_alpha a_beta S[:, alpha, beta]`` at ``t = 0``.
        """
        V = np.asarray(V, float)
        k = V.shape[1]
        D = self.D
        out = np.zeros((self.nrows, k, k))
        for l, (X, idx) in enumerate(self._sequences):
            a = V[idx]                                        # (N, k) coefficients of each factor
            Y = np.cumsum(a[:, :, None] * X[:, None, :], axis=0)
            Y = np.concatenate([np.zeros((1, k, D)), Y[:-1]])  # sum over earlier factors, (N, k, D)
            br = _brackets(self.mechanism.motion, Y, X[:, None, :])       # (N, k, D)
            B = np.einsum("nad,nb->dab", br, a)
            out[D * l:D * (l + 1)] = self.scale[:, None, None] * (B + B.transpose(0, 2, 1)) / 2
        return out

    # ------------------------------------------------------------------ moved geometry
    def moved_mechanism(self, q: Sequence[float]) -> Mechanism:
        """The mechanism with every joint's geometry carried to the configuration ``q``.

        A joint's geometry moves with its first body ``a``; for ``U`` joints the
        second axis, for ``slot`` joints the slot direction and for ``twists``
        joints every later row move with the chain of the earlier rows, as its
        registry entry says (:func:`mobilitylab.core.joints.moved_geometry`).  For a joint shared by more
        than two bodies the pair
        with its first listed body is used.
        """
        q = np.asarray(q, float)
        _, _, T, joints = self._evaluate(q, jacobian=False)
        mech = self.mechanism
        motion = mech.motion
        g = self.group
        first_pair: dict[int, int] = {}
        for k, p in enumerate(mech.pairs):
            first_pair.setdefault(p.index, k)
        new = []
        for i, joint in enumerate(mech.joints):
            k = first_pair[i]
            Ta = T[mech.pairs[k].a]
            S = mech.pairs[k].twists
            c0 = self.col_start[k]
            inner = [g.identity()]
            for t in range(S.shape[0] - 1):
                inner.append(inner[-1] @ g.exp(S[t], float(q[c0 + t])))
            geo = moved_geometry(joint, motion, [Ta @ M for M in inner], mech.center)
            new.append(with_geometry(joint, **geo))
        return Mechanism(new, motion=motion, ground=mech.ground, name=mech.name, center=mech.center,
                         bodies=mech.bodies)


# --------------------------------------------------------------------------- numerics
def _brackets(motion: str, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Lie brackets ``[A, B]`` of arrays of twists (last axis), broadcast like the
    functions :func:`~mobilitylab.core.kinematics.bracket` and friends."""
    A, B = np.broadcast_arrays(A, B)
    if motion == "spatial":
        w = np.cross(A[..., :3], B[..., :3])
        v = np.cross(A[..., :3], B[..., 3:]) - np.cross(B[..., :3], A[..., 3:])
        return np.concatenate([w, v], axis=-1)
    if motion == "planar":
        out = np.zeros(A.shape)
        out[..., 1] = B[..., 0] * A[..., 2] - A[..., 0] * B[..., 2]
        out[..., 2] = A[..., 0] * B[..., 1] - B[..., 0] * A[..., 1]
        return out
    return np.cross(A, B)


def _svd_rank(J: np.ndarray, rtol: float, left: bool = False) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Rank and SVD; the full ``U`` only when the left null space is wanted (``Vt`` is always complete)."""
    U, s, Vt = np.linalg.svd(J, full_matrices=left or J.shape[0] < J.shape[1])
    rank = int(np.sum(s > rtol * s[0])) if s.size and s[0] > 0 else 0
    return rank, U, s, Vt


def _lstsq(G: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Minimum-norm least-squares step (complete orthogonal factorization, rank-revealing)."""
    import scipy.linalg

    return scipy.linalg.lstsq(G, rhs, lapack_driver="gelsy", check_finite=False, cond=1e-12)[0]


class _Scaled:
    """The model in the dimensionless variables ``x = q / var_scale``."""

    def __init__(self, model: LoopModel) -> None:
        self.model = model
        self.vs = model.var_scale

    def eval(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r, J, _, _ = self.model._evaluate(x * self.vs)
        return r, J * self.vs[None, :]

    def forms(self, V: np.ndarray) -> np.ndarray:
        return self.model.second_order_forms(V * self.vs[:, None])


def _correct(sm: _Scaled, x: np.ndarray, M: np.ndarray, b: np.ndarray, tol: float,
             radius: float) -> tuple[bool, np.ndarray, float, int]:
    """Gauss-Newton on ``residual(x) = 0, M^T x = b``; returns (converged, x, residual norm, iterations)."""
    history: list[float] = []
    best = np.inf
    for it in range(MAX_NEWTON):
        r, J = sm.eval(x)
        lin = M.T @ x - b
        nr = float(np.linalg.norm(r))
        norm = nr + float(np.linalg.norm(lin))
        best = min(best, norm)
        if nr <= tol and float(np.linalg.norm(lin)) <= tol:
            # one more (quadratically convergent) step polishes the configuration to round-off
            dx = _lstsq(np.vstack([J, M.T]), -np.concatenate([r, lin]))
            r2 = float(np.linalg.norm(sm.eval(x + dx)[0]))
            if r2 < nr:
                return True, x + dx, r2, it + 1
            return True, x, nr, it
        history.append(norm)
        if it >= 6 and norm > 0.5 * history[-4]:
            return False, x, nr, it          # stagnates: no assembled configuration on this slice
        if not np.all(np.isfinite(x)) or np.linalg.norm(x) > radius:
            return False, x, nr, it
        G = np.vstack([J, M.T])
        dx = _lstsq(G, -np.concatenate([r, lin]))
        x = x + dx
    r, _ = sm.eval(x)
    nr = float(np.linalg.norm(r))
    return nr <= tol, x, nr, MAX_NEWTON


def _continue(sm: _Scaled, x0: np.ndarray, t0: np.ndarray, steps: int, h: float, rtol: float,
              tol: float) -> tuple[list[np.ndarray], list[int], list[float], str | None]:
    """Predictor-corrector continuation (pseudo-arclength) from ``x0`` along ``t0``."""
    xs, ranks, residuals = [x0.copy()], [], [float(np.linalg.norm(sm.eval(x0)[0]))]
    x, t = x0.copy(), t0 / np.linalg.norm(t0)
    stopped = None
    for _ in range(steps):
        r, J = sm.eval(x)
        rank, _, _, Vt = _svd_rank(J, rtol) if J.size else (0, None, None, np.eye(sm.model.nvars))
        if len(ranks) < len(xs):
            ranks.append(rank)
        N = Vt[rank:].T
        if N.shape[1] == 0:
            stopped = "no first-order motion at this configuration"
            break
        tt = N @ (N.T @ t)
        if np.linalg.norm(tt) < 1e-6:
            stopped = "the direction of motion left the space of first-order motions"
            break
        tt /= np.linalg.norm(tt)
        hh = h
        for _attempt in range(5):
            y = x + hh * tt
            ok, xn, res, _ = _correct(sm, y, tt[:, None], np.array([tt @ y]), tol, radius=np.inf)
            if ok and np.linalg.norm(xn - y) < 0.5 * hh:
                break
            hh /= 2
        else:
            stopped = "the corrector found no assembled configuration ahead"
            break
        t = (xn - x) / np.linalg.norm(xn - x)
        x = xn
        xs.append(x.copy())
        residuals.append(res)
    if len(ranks) < len(xs):
        _, J = sm.eval(x)
        ranks.append(numerical_rank(J, rtol))
    return xs, ranks, residuals, stopped


def _prestress(Qs: np.ndarray, rng: np.random.Generator, iterations: int = 200) -> tuple[float, np.ndarray]:
    """Largest smallest eigenvalue of ``sum_j w_j Q_j`` over unit ``w`` found (concave ascent)."""
    c = Qs.shape[0]

    def lam(w: np.ndarray) -> tuple[float, np.ndarray]:
        vals, vecs = np.linalg.eigh(np.tensordot(w, Qs, axes=1))
        return float(vals[0]), vecs[:, 0]

    starts = [np.eye(c)[j] * s for j in range(c) for s in (1, -1)]
    starts += list(rng.normal(size=(min(32, 4 * c), c)))
    best_val, best_w = -np.inf, starts[0]
    for w in starts:
        w = w / np.linalg.norm(w)
        val = lam(w)[0]
        if val > best_val:
            best_val, best_w = val, w
    w = best_w.copy()
    size = max(float(np.abs(Qs).max()), 1e-300)
    for it in range(iterations):
        val, u = lam(w)
        if val > best_val:
            best_val, best_w = val, w.copy()
        grad = np.einsum("i,jik,k->j", u, Qs, u)
        step = 0.5 / np.sqrt(it + 1)
        w = w + step * grad / size
        w /= np.linalg.norm(w)
    return best_val, best_w


def _tangent_cone(Qs: np.ndarray, size: float, rng: np.random.Generator) -> list[tuple[np.ndarray, float]]:
    """Unit ``a`` (flex coordinates) with ``Q_j(a, a) = 0`` for every ``j``, distinct up to sign.

    Minimises ``sum_j Q_j(a, a)^2`` on the unit sphere by Levenberg-Marquardt in
    the tangent plane of the sphere, from :data:`CONE_STARTS` random starts, the
    eigenvectors of every form and those of ``sum_j Q_j^2``, all at once.
    ``size`` is the scale of the forms: the largest Frobenius norm of the
    second-derivative forms ``S_i`` on the flex space, one per residual row,
    of which the ``Q_j`` are the combinations by the (orthonormal)
    self-stresses, so ``|Q_j| <= size``.  (The forms' own size would not do:
    when they vanish up to round-off, every direction is second order.)
    Returns ``(a, relative objective)`` for the accepted minima (objective
    ``sqrt(sum_j Q_j(a, a)^2) / size <= CONE_TOL``), best first.
    """
    F = Qs.shape[1]
    Qn = Qs / size if size > 0 else np.zeros_like(Qs)
    starts = [rng.normal(size=(CONE_STARTS, F))]
    eig = [np.linalg.eigh(Q)[1].T for Q in Qn]
    if len(eig) * F > 400:                               # keep the batch small for large patches
        eig = [eig[j] for j in sorted(rng.choice(len(eig), size=max(1, 400 // F), replace=False))]
    starts += eig
    starts.append(np.linalg.eigh(np.einsum("jab,jbc->ac", Qn, Qn))[1].T)
    A = np.concatenate(starts)
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    eye = np.eye(F)

    def objective(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = np.einsum("jab,sa,sb->sj", Qn, A, A)
        return g, np.einsum("sj,sj->s", g, g)

    g, f = objective(A)
    lam = np.full(A.shape[0], 1e-6)
    for _ in range(CONE_ITERATIONS):
        if f.max() <= (0.01 * CONE_TOL) ** 2:
            break
        P = eye[None] - A[:, :, None] * A[:, None, :]            # tangent plane of the sphere
        JP = 2 * np.einsum("jab,sb->sja", Qn, A) @ P
        H = np.einsum("sja,sjb->sab", JP, JP) + A[:, :, None] * A[:, None, :] + lam[:, None, None] * eye
        d = np.linalg.solve(H, -np.einsum("sja,sj->sa", JP, g)[..., None])[..., 0]
        An = A + d
        An /= np.linalg.norm(An, axis=1, keepdims=True)
        gn, fn = objective(An)
        better = fn <= f
        A, g, f = np.where(better[:, None], An, A), np.where(better[:, None], gn, g), np.where(better, fn, f)
        lam = np.clip(np.where(better, lam / 10, lam * 10), 1e-15, 1e6)
    res = np.sqrt(f)
    out: list[tuple[np.ndarray, float]] = []
    for i in np.argsort(res, kind="stable"):
        if res[i] > CONE_TOL:
            break
        if all(abs(float(A[i] @ b)) < 1 - 1e-6 for b, _ in out):
            out.append((A[i].copy(), float(res[i])))
    return out


def _cone_branch(sm: _Scaled, J0: np.ndarray, v: np.ndarray, h: float, rtol: float, tol: float,
                 steps: int) -> dict[str, Any]:
    """Look for a branch of assembled configurations through ``x = 0`` with the tangent ``v``.

    Second-order predictor ``x = d v + (d^2 / 2) u`` with ``J0 u = -H(v, v)``
    (least squares), corrected by Gauss-Newton on the closure equations and the
    slice ``v . x = d``, for ``d = h`` and ``d = h / 2``; then ``steps`` steps of
    continuation from the point at ``h``.  ``ok`` when both corrections converge
    within ``4 d`` and the continuation goes all the way, moving away from ``x = 0``.
    """
    H = sm.model.second_derivative(v * sm.vs)
    u = _lstsq(J0, -H)
    out: dict[str, Any] = {"ok": False, "x": None, "residual": np.inf, "distance": np.inf, "path": None}
    for d in (h, h / 2):
        ok, x, res, _ = _correct(sm, d * v + d * d / 2 * u, v[:, None], np.array([d]), tol, radius=4 * d)
        dist = float(np.linalg.norm(x))
        ok = ok and dist <= 4 * d
        if d == h:
            out.update(x=x, residual=res, distance=dist)
        if not ok:
            out["why"] = f"no assembled configuration on the slice at distance {d:g}"
            return out
    x1 = out["x"]
    xs, ranks, residuals, stopped = _continue(sm, x1, x1 / np.linalg.norm(x1), steps, h, rtol, tol)
    out["path"] = (xs, ranks, residuals)
    if stopped is not None:
        out["why"] = f"the continuation from it stopped: {stopped}"
        return out
    if np.linalg.norm(xs[-1]) < out["distance"] + steps * h / 2:
        out["why"] = "the continuation from it does not move away from the configuration"
        return out
    out["ok"] = True
    return out


def _confirm_hit(sm: _Scaled, x: np.ndarray, M: np.ndarray, b: np.ndarray, h: float, rtol: float, tol: float,
                 steps: int) -> str | None:
    """Confirm an ordinary slice hit ``x`` (``M^T x = b``, ``|b| = h``) as :func:`_cone_branch` confirms
    a branch; ``None`` when confirmed, else why not (module notes, step 4).

    The slice in the same direction at distance ``h / 2`` (``M^T x = b / 2``, from ``M b / 2``) must
    meet the assembled configurations too, within ``2 h``, and ``steps`` steps of continuation from
    ``x``, starting away from ``x = 0``, must all succeed and move away from it.  A residual that
    Gauss-Newton cannot remove but that is below ``RESIDUAL_FACTOR * rtol`` at ``h`` (an obstruction
    ``c h^p`` with a small ``c``) grows along the continuation, and the continuation stops or creeps.
    """
    ok, xh, _, _ = _correct(sm, M @ (b / 2), M, b / 2, tol, radius=2 * h)
    if not (ok and float(np.linalg.norm(xh)) <= 2 * h):
        return f"no assembled configuration on the same slice direction at distance {h / 2:g}"
    dist = float(np.linalg.norm(x))
    xs, _, _, stopped = _continue(sm, x, x / dist, steps, h, rtol, tol)
    if stopped is not None:
        return f"the continuation from it stopped: {stopped}"
    if np.linalg.norm(xs[-1]) < dist + steps * h / 2:
        return "the continuation from it does not move away from the configuration"
    return None


# --------------------------------------------------------------------------- results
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
                    instantaneous: InstantaneousResult | None = None) -> FiniteResult:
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

    Returns
    -------
    FiniteResult

    Raises
    ------
    MechanismError
        If a joint has no geometry.
    """
    inst = instantaneous or instantaneous_mobility(mechanism, rtol=rtol, self_stress=False)
    idle = int(inst.idle or 0)
    why = _unavailable(mechanism)
    if why is not None:
        notes = ["model rods with two ball joints as bodies instead"] if _has_lines(mechanism) else []
        return FiniteResult(None, f"unavailable: {why}", inst.mobility, idle=idle, notes=notes,
                            evidence={"argument": "none", "reason": why})
    parts, free = _loop_parts(mechanism)
    kw = dict(rtol=rtol, step=step, samples=samples, path_steps=path_steps, seed=seed)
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
                 samples: int, path_steps: int, seed: int) -> FiniteResult:
    """:func:`finite_mobility` of one connected part with loops (``idle`` enters only the verdict)."""
    if inst_mobility is None:
        inst_mobility = instantaneous_mobility(mechanism, rtol=rtol, self_stress=False).mobility
    sizes = sum(p.f for p in mechanism.pairs)
    if max(sizes, mechanism.D * mechanism.loops) * sizes > MAX_DENSE_ENTRIES:
        why = (f"the loop part of {mechanism.n} bodies has {sizes} joint variables and "
               f"{mechanism.D * mechanism.loops} loop equations: its dense analysis would exceed "
               f"{MAX_DENSE_ENTRIES:,} numbers")
        return FiniteResult(None, f"unavailable: {why}", inst_mobility, idle=idle,
                            evidence={"argument": "none", "reason": why})
    model = LoopModel(mechanism)
    sm = _Scaled(model)
    rng = np.random.default_rng(seed)
    tol = RESIDUAL_FACTOR * rtol
    n = model.nvars
    x0 = np.zeros(n)
    _, J0 = sm.eval(x0)
    if J0.size:
        r0, U, s, Vt = _svd_rank(J0, rtol, left=True)
    else:
        r0, U, Vt = 0, np.zeros((0, 0)), np.eye(n)
    F = n - r0
    V = Vt[r0:].T
    notes = []
    if F != inst_mobility:
        notes.append(f"with slides measured in length scales the rank gives mobility {F}, "
                     f"the instantaneous analysis {inst_mobility}")
    out = FiniteResult(0, "rigid", inst_mobility, rank=r0, flexes=V * model.var_scale[:, None], step=step,
                       notes=notes, idle=idle)
    if F == 0:
        out.method = "first order"
        out.path_ranks = [r0]
        out.evidence = {"argument": "first order", "rank": r0, "variables": n}
        return out
    if r0 == model.nrows:
        out.mobility, out.method = F, "regular"
        out.verdict = _verdict(F, F, [r0], r0, idle)
        out.path_ranks = [r0]
        out.evidence = {"argument": "constant rank (implicit function theorem)", "rank": r0,
                        "equations": model.nrows, "variables": n}
        if out.verdict == "rigid":
            out.evidence["argument"] = "first order (idle freedoms only; constant rank)"
        return out
    # second order
    W = U[:, r0:]
    S2 = sm.forms(V)
    Qs = np.einsum("rc,rab->cab", W, S2)
    out.second_order_forms = Qs
    margin, wbest = _prestress(Qs, rng)
    out.prestress_margin = margin
    if margin > max(1e-8, tol):
        out.mobility = 0
        out.verdict = _verdict(0, F, [r0], r0, 0)
        out.method = "second order (prestress stable)"
        out.path_ranks = [r0]
        out.evidence = {"argument": "prestress stability", "stress": np.round(wbest, 12).tolist(),
                        "smallest_eigenvalue": float(margin)}
        return out
    # slicing: the largest k whose random slices meet the assembled configurations
    out.method = "slicing and continuation"
    found: dict[int, np.ndarray] = {}
    cone_path: list[Any] = []          # the branch found along a tangent-cone direction, if any

    def along_cone() -> bool:
        """k = 1 along the second-order flexes (module notes, step 5)."""
        size = float(np.linalg.norm(S2.reshape(S2.shape[0], -1), axis=1).max())
        cone = _tangent_cone(Qs, size, np.random.default_rng([seed, 1]))
        tried = 0
        for a, _ in cone[:MAX_CONE_DIRECTIONS]:
            for sign in (1.0, -1.0):
                br = _cone_branch(sm, J0, sign * (V @ a), step, rtol, tol, max(path_steps, 3))
                tried += 1
                out.slices.append({"k": 1, "found": br["ok"], "residual": br["residual"],
                                   "distance": br["distance"], "tangent_cone": True,
                                   "why": br.get("why")})
                if br["ok"]:
                    found[1] = br["x"]
                    cone_path.append(br["path"])
                    out.notes.append("the random slices of dimension 1 missed; a branch was found along a "
                                     "second-order flex (tangent cone) and followed for "
                                     f"{len(br['path'][0]) - 1} steps")
                    return True
        if cone:
            out.notes.append(f"{len(cone)} second-order flex direction(s) found; {tried} tried, none extends "
                             f"to a curve of assembled configurations")
        else:
            out.notes.append("no second-order flex found: the tangent cone is {0} to the search's tolerance")
        return False

    def passes(k: int) -> bool:
        for _ in range(samples):
            B = np.linalg.qr(rng.normal(size=(F, k)))[0]
            M = V @ B
            b = rng.normal(size=k)
            b *= step / np.linalg.norm(b)
            ok, x, res, _ = _correct(sm, M @ b, M, b, tol, radius=4 * step)
            dist = float(np.linalg.norm(x))
            ok = ok and dist <= 4 * step
            entry: dict[str, Any] = {"k": k, "found": ok, "residual": res, "distance": dist}
            if ok:
                why = _confirm_hit(sm, x, M, b, step, rtol, tol, max(path_steps, 3))
                entry["found"], entry["why"] = why is None, why
            out.slices.append(entry)
            if entry["found"]:
                found[k] = x
                return True
        return k == 1 and along_cone()

    lo, hi = 0, F          # passes(lo) holds (k = 0: the configuration itself)
    if passes(F):
        lo = F
    else:
        hi = F - 1
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if passes(mid):
                lo = mid
            else:
                hi = mid - 1
    finite = lo
    ranks = [r0]
    for k in sorted(found):
        _, J = sm.eval(found[k])
        ranks.append(numerical_rank(J, rtol))
    arc_xs: list[np.ndarray] = []
    if cone_path:
        xs, pr, res = cone_path[0]
        arc_xs = list(xs)
        ranks += pr[1:]
        out.path_residuals = [float(np.linalg.norm(sm.eval(x0)[0]))] + res
    elif finite == F and path_steps > 0:
        xs, pr, res, stopped = _continue(sm, x0, V[:, 0], path_steps, step, rtol, tol)
        arc_xs = list(xs)
        ranks += pr[1:]
        out.path_residuals = res
        if stopped:
            out.notes.append(f"continuation stopped after {len(xs) - 1} steps: {stopped}")
    out.mobility = finite
    out.path_ranks = ranks
    out.verdict = _verdict(finite, F, ranks, r0, idle)
    if finite == 0:
        out.evidence = {"argument": "second-order rigidity: no slice met the assembled configurations and no "
                        "second-order flex extends", "slices": len(out.slices)}
    else:
        arc = arc_xs if arc_xs else []
        length = float(sum(np.linalg.norm(np.diff(np.array(arc), axis=0), axis=1))) if len(arc) > 1 else 0.0
        out.evidence = ({"argument": "traced arc", "length": length, "steps": len(arc) - 1,
                         "largest_residual": float(max(out.path_residuals, default=0.0)), "step": step}
                        if len(arc) > 1 else {"argument": "confirmed slices (each continued away from the "
                                              "configuration)", "step": step})
        if out.verdict == "singular":
            out.evidence["branches"] = [{k: v for k, v in sl.items() if k != "why"}
                                        for sl in out.slices if sl["found"]]
    return out


# --------------------------------------------------------------------------- motion paths
@dataclass
class MotionPath:
    """A finite motion found by continuation (:func:`finite_motion`).

    Attributes
    ----------
    model
        The :class:`LoopModel` (variables, labels).
    q
        Joint variables per configuration, shape ``(len(path), nvars)``; row 0 is
        the given configuration (all zero).  Radians for turns, lengths for slides.
    ranks, mobilities
        Rank of the loop Jacobian and instantaneous mobility ``nvars - rank``
        at every configuration.
    residuals
        Scaled loop residual at every configuration.
    step
        Step length used (dimensionless).
    stopped
        Why the continuation stopped early, or ``None``.
    """

    model: LoopModel
    q: np.ndarray
    ranks: list[int]
    mobilities: list[int]
    residuals: list[float]
    step: float
    stopped: str | None = None

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def labels(self) -> list[str]:
        """Names of the joint variables (columns of :attr:`q`)."""
        return self.model.labels

    def poses(self, i: int) -> dict[str, np.ndarray]:
        """Pose of every body at configuration ``i`` (see :meth:`LoopModel.poses`)."""
        return self.model.poses(self.q[i])

    def mechanism(self, i: int) -> Mechanism:
        """The mechanism moved to configuration ``i`` (joint points and axes in the fixed frame)."""
        return self.model.moved_mechanism(self.q[i])

    def distance(self) -> float:
        """Length of the path in the dimensionless variables."""
        x = self.q / self.model.var_scale[None, :]
        return float(np.sum(np.linalg.norm(np.diff(x, axis=0), axis=1)))


def finite_motion(mechanism: Mechanism, steps: int = 20, step: float = DEFAULT_MOTION_STEP,
                  direction: Sequence[float] | None = None, rtol: float = DEFAULT_RTOL) -> MotionPath:
    """Follow a finite motion of ``mechanism`` from its given configuration.

    Predictor-corrector continuation: a step of length ``step`` along the
    current first-order motion (the one closest to the previous direction), then
    Gauss-Newton back onto the assembled configurations within the hyperplane
    orthogonal to the step (pseudo-arclength).  A failed correction halves the
    step, at most four times; then the path ends and :attr:`MotionPath.stopped`
    says why (a shaky configuration stops at once).

    Parameters
    ----------
    mechanism
        A mechanism with the geometry of every joint (no ``lines`` joints).
    steps
        Number of steps.
    step
        Step length in dimensionless variables (radians; slides in length scales).
    direction
        Initial direction in joint variables (radians and lengths, one per
        column of :attr:`LoopModel.columns`); projected onto the first-order
        motions.  Default: the first flex, signed so its largest entry is positive.
    rtol
        Rank tolerance; configurations are assembled to ``RESIDUAL_FACTOR * rtol``.

    Returns
    -------
    MotionPath

    Examples
    --------
    >>> from mobilitylab.mechanisms.catalogue import build
    >>> path = finite_motion(build("Bennett linkage"), steps=10, step=0.05)
    >>> len(path), path.stopped, set(path.mobilities)
    (11, None, {1})
    >>> m = path.mechanism(10)
    >>> from mobilitylab.analysis.instantaneous import instantaneous_mobility
    >>> instantaneous_mobility(m).mobility
    1
    """
    model = LoopModel(mechanism)
    sm = _Scaled(model)
    n = model.nvars
    x0 = np.zeros(n)
    _, J0 = sm.eval(x0)
    r0, _, _, Vt = _svd_rank(J0, rtol) if J0.size else (0, None, None, np.eye(n))
    V = Vt[r0:].T
    tol = RESIDUAL_FACTOR * rtol
    if V.shape[1] == 0:
        return MotionPath(model, x0[None, :].copy(), [r0], [n - r0], [0.0], step,
                          "no first-order motion (rigid)")
    if direction is None:
        t = V[:, 0].copy()
        if t[np.argmax(np.abs(t))] < 0:
            t = -t
    else:
        d = np.asarray(direction, float)
        if d.shape != (n,):
            raise MechanismError(f"direction must have {n} joint variables ({', '.join(model.labels)}), "
                                 f"got shape {d.shape}")
        d = d / model.var_scale
        t = V @ (V.T @ d)
        if np.linalg.norm(t) < 1e-9 * max(1.0, float(np.linalg.norm(d))):
            raise MechanismError("direction is not a first-order motion of the mechanism "
                                 "(its projection onto the flexes is zero)")
    xs, ranks, res, stopped = _continue(sm, x0, t, steps, step, rtol, tol)
    q = np.array(xs) * model.var_scale[None, :]
    return MotionPath(model, q, ranks, [n - r for r in ranks], res, step, stopped)
