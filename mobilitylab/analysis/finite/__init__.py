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
   from ``x = 0``, must all succeed and move away from it, and the Jacobian at
   ``x`` must have at least ``k`` first-order motions (rank at most ``n_x - k``:
   the tangent space of a ``k``-dimensional set of assembled configurations lies
   in its null space).  Otherwise the
   slice is recorded as not found, with the reason in its ``"why"``.  The
   confirmation is needed because near-singular shaky configurations can leave
   an irremovable residual ``c h^p`` below ``10 rtol`` (the elliptic trammel
   whose tracing point is pinned to a bar from its centre of curvature, at
   bar angle 0.1 and tracing point at 0.7 of the bar: about ``5e-9``); the
   residual grows along the continuation, which stops (there the Jacobian
   has full rank) or creeps.  Requiring Gauss-Newton to converge
   quadratically to round-off instead was rejected: a real hit on a
   partly shaky mechanism (a four-bar next to collinear bars) lies on a
   singular slice system and converges only linearly.  The rank condition
   catches a hit next to a set of lower dimension whose obstruction is small
   along the slice: on the six-rod platform in a linear complex (shaky, six
   idle spins, ``F = 7``) the platform's obstruction is about ``0.008 t^2``
   for a platform coordinate ``t``, and a point slice (``k = 7``) whose random
   offset has ``|t| < 1.1e-3`` of its ``h = 0.02`` (the rest along the spins)
   met configurations within ``10 rtol``, confirmed by the half slice and by a
   continuation along the spins; there the rank is 30 (6 first-order motions),
   29 at ``x = 0``.  Slices that do not converge can also make the count too
   small, and nothing here corrects that: on the same mechanism the sparse
   path with ``seed=13`` answers 5, one fewer than its six idle spins (finite
   motions: the rods end in balls), because its three ``k = 6`` slices do not converge
   (dense, and every other seed from 0 to 59 on both paths: 6).  A finite
   mobility below :attr:`FiniteResult.idle` (of lower pairs) is a failure of
   the slices, not a result, and :attr:`FiniteResult.notes` says so; run it again with another
   ``seed`` (known limitation, 2026-12-23).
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
   The theorem needs the cone to be empty; the search only fails to find a
   direction in it, from finitely many starts, so this step is numerical
   evidence, not a proof (the evidence says "the tangent-cone search found no
   second-order flex").  On 109 random pairs of forms in three coordinates with
   real common zeros, checked against a brute-force search of the sphere, it
   found at least one direction every time; with more coordinates it can miss
   some of several directions.
   The search only helps ``k = 1``: a branch of dimension ``k >= 2`` through a
   bifurcation that the random slices miss is reported with dimension 1.

``h`` is :data:`DEFAULT_STEP` ``= 0.02`` (radians, or ``0.02 L`` of slide): small
against the size of the mechanism, large against the tolerances, so that an
infinitesimal-only flex leaves a residual of order ``h^2 = 4e-4`` that no Newton
iteration can remove.  A configuration closer than about ``h`` to another
singular configuration can be misjudged; pass a smaller ``step``.  So can a
flex whose obstruction is of high order with a small coefficient: its residual
``c h^p`` may fall below ``10 rtol``; a larger ``step`` separates it.

The sparse path
---------------
Above :data:`SPARSE_ENTRIES` Jacobian entries (or with ``method="sparse"``) the same steps
run on sparse linear algebra (``mobilitylab.analysis.finite._sparse``): batched
evaluation and a sparse Jacobian; exact Gauss-Newton steps (the dense ``lstsq``'s, to
conjugate-gradient tolerance) preconditioned by a sparse factorisation of the incidence
form of the loop equations; ranks by a bordered test with the dense rule's tolerance,
falling back to the rank-revealing elimination; the second-order forms projected onto
the self-stresses without a basis of them (dense ``rows x self-stresses``).  Slices of
positive dimension need minimum-norm steps and take the dense ones within
:data:`MAX_DENSE_ENTRIES`.  The flexes of ``x = 0`` are put in a basis that depends on
their span only (``_canonical_basis`` in ``mobilitylab.analysis.finite._decide``), so both
paths draw the same random slices; ``tests/test_finite_sparse.py`` checks that they give
the same mobilities, verdicts and ranks on the catalogue and on small tiling patches.
:attr:`FiniteResult.second_order_forms` then has one form per direction of the span of
the projected forms instead of one per self-stress (the same prestress and cone tests).

Verdicts (:attr:`FiniteResult.verdict`): one vocabulary
---------------------------------------------------------
Idle freedoms (``idle``, :func:`~mobilitylab.analysis.instantaneous.instantaneous_mobility`:
a body or a chain of bodies that moves alone, such as a rod spinning between
two balls) are real finite motions that move nothing else when lower pairs
carry them (the group turns or slides by ``exp(t xi)`` for a twist ``xi`` of
every joint that ties it to the rest, and each of these joint types is a group
of motions; U and slot joints are not, so an idle freedom through one of them
may be first order only); every verdict is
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
with the seed 1 the random slices miss the branches here, the tangent cone (step 5) finds one
(with the seed 0 a random slice of dimension 1 happens to meet a branch):

>>> from mobilitylab.mechanisms.tilings import DEFAULT_QUAD, flat_patch, patch_mechanism
>>> r = finite_mobility(patch_mechanism(flat_patch(DEFAULT_QUAD, 3, 3)), seed=1)
>>> r.instantaneous, r.mobility, r.verdict
(4, 1, 'singular')
>>> [s["k"] for s in r.slices if s["found"]], r.slices[-1].get("tangent_cone")
([1], True)
"""

from __future__ import annotations

from mobilitylab.core.linalg import DEFAULT_RTOL  # noqa: F401 - the default of every rtol here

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

SPARSE_ENTRIES = 20_000
"""Above this many Jacobian entries (loop equations times joint variables) of a loop part,
``method="auto"`` takes the sparse path (``mobilitylab.analysis.finite._sparse``).  The catalogue
(at most 1,260) and the book's patches (up to 6 x 6 tiles, 9,000) stay dense; from about 6 x 6
tiles on the sparse path is the faster (8 x 8: 0.34 s against 1.3 s of CPU, 12 x 12: 0.5 s against 4 s)."""

# the pieces (defined after the constants above, which they import)
from mobilitylab.analysis.finite import _numerics, _second_order  # noqa: E402, F401
from mobilitylab.analysis.finite._decide import FiniteResult, _verdict, finite_mobility  # noqa: E402, F401
from mobilitylab.analysis.finite._model import LoopModel  # noqa: E402
from mobilitylab.analysis.finite._motion import MotionPath, finite_motion  # noqa: E402
from mobilitylab.analysis.finite._second_order import _prestress, _tangent_cone  # noqa: E402, F401

__all__ = ["DEFAULT_STEP", "DEFAULT_MOTION_STEP", "RESIDUAL_FACTOR", "MAX_NEWTON", "CONE_TOL", "CONE_STARTS",
           "CONE_ITERATIONS", "MAX_CONE_DIRECTIONS", "VERDICTS", "MAX_DENSE_ENTRIES", "SPARSE_ENTRIES", "LoopModel",
           "FiniteResult", "finite_mobility", "MotionPath", "finite_motion"]
