"""The configuration model of :mod:`mobilitylab.analysis.finite`: joint variables and loop closure."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from mobilitylab.analysis.instantaneous import scale_vector
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.joints import joint_type, moved_geometry
from mobilitylab.core.kinematics import group
from mobilitylab.core.model import Mechanism, with_geometry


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
        self._sequences = self._loop_sequences()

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

    def _loop_sequences(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Twists (rows, signed) and variable indices of every loop's product of exponentials at q = 0.

        The loop of chord ``c`` (body ``a`` to body ``b``) is the tree path from the ground to ``b``,
        the chord inverted, and the path to ``a`` inverted; the paths are built once per body.
        """
        pairs = self.mechanism.pairs

        def factors(k: int, inverse: bool) -> tuple[np.ndarray, np.ndarray]:
            S = np.asarray(pairs[k].twists, float)
            idx = np.arange(self.col_start[k], self.col_start[k] + S.shape[0])
            return (-S[::-1], idx[::-1]) if inverse else (S, idx)

        seq = {self.mechanism.ground: (np.zeros((0, self.D)), np.zeros(0, int))}
        for y in self.order:                       # parents before children
            x, k = self.parent[y]
            X, i = factors(k, inverse=(pairs[k].a == y))
            seq[y] = (np.concatenate([seq[x][0], X]), np.concatenate([seq[x][1], i]))
        out = []
        for c in self.chords:
            pc = pairs[c]
            (Xb, ib), (Xc, ic), (Xa, ia) = seq[pc.b], factors(c, inverse=True), seq[pc.a]
            out.append((np.concatenate([Xb, Xc, -Xa[::-1]]), np.concatenate([ib, ic, ia[::-1]])))
        return out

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
        L = len(self._sequences)
        lens = np.array([len(i) for _, i in self._sequences], int)
        longest = int(lens.max()) if L else 0
        # loops in chunks, padded to the longest (zero twists add nothing), about 2e6 numbers a chunk
        per = max(1, int(2e6 // max(1, longest * k * max(k, D))))
        for l0 in range(0, L, per):
            ls = range(l0, min(L, l0 + per))
            X = np.zeros((len(ls), longest, D))
            a = np.zeros((len(ls), longest, k))
            for j, l in enumerate(ls):
                Xl, idx = self._sequences[l]
                X[j, :len(idx)] = Xl
                a[j, :len(idx)] = V[idx]
            Y = np.cumsum(a[:, :, :, None] * X[:, :, None, :], axis=1)
            Y = np.concatenate([np.zeros((len(ls), 1, k, D)), Y[:, :-1]], axis=1)   # earlier factors only
            br = _brackets(self.mechanism.motion, Y, X[:, :, None, :])               # (loops, N, k, D)
            B = np.einsum("lnad,lnb->ldab", br, a)
            B = self.scale[None, :, None, None] * (B + B.transpose(0, 1, 3, 2)) / 2
            out[D * l0:D * (l0 + len(ls))] = B.reshape(len(ls) * D, k, k)
        return out

    # ------------------------------------------------------------------ moved geometry
    def moved_mechanism(self, q: Sequence[float]) -> Mechanism:
        """The mechanism with every joint's geometry carried to the configuration ``q``.

        A joint's geometry moves with its first body ``a``; for ``U`` joints the
        second axis, for ``slot`` joints the slot direction and for ``twists``
        joints every later row move with the chain of the earlier rows, as its
        registry entry says (:func:`mobilitylab.core.joints.moved_geometry`).  For a joint shared by more
        than two bodies the pair with its first listed body is used.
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


