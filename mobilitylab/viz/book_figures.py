"""The figures of Chapter 4 of the book (Figs. 4.1-4.12), drawn from the library's models.

Our copy of Wittenburg's text has the captions of Figs. 4.1-4.12 but not the
pictures.  Every function here draws one of them from the model the chapters
analyse (nothing is placed by hand except label offsets), labelled with the
symbols of the text: body numbers, joint names, axes ``e_i``, angles ``phi_i``
and ``gamma``, the points ``P`` and ``O_i``, the plane ``Sigma``, the
quadrilaterals ``Q``, ``Q'`` and the translations ``t1``, ``t2``.

Each ``fig_4_*`` function returns a new :class:`matplotlib.figure.Figure`
(not managed by pyplot, so a notebook shows it only where it is glued).  The
figures are meant to be saved as SVG at their natural size, at most
:data:`FIGURE_WIDTH` inches wide (the text column of the website), and every
text in them is at least :data:`MIN_FONT_PT` points high: 1 pt is 4/3 CSS
pixels, so labels are at least 13 px on the page.  :func:`smallest_font`
measures that.

Examples
--------
>>> fig = fig_4_7()
>>> bool(smallest_font(fig) >= MIN_FONT_PT and fig.get_figwidth() <= FIGURE_WIDTH)
True
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from matplotlib.figure import Figure

from mobilitylab.core.model import Joint, Mechanism

__all__ = [
    "FIGURE_WIDTH", "MIN_FONT_PT", "FIGURES", "smallest_font", "readable",
    "fig_4_1", "fig_4_2", "fig_4_3", "fig_4_4", "fig_4_5", "fig_4_6", "fig_4_7",
    "fig_4_8", "fig_4_9", "fig_4_10", "fig_4_11", "fig_4_12",
    "tree_example", "single_loop_example",
]

FIGURE_WIDTH = 7.0
"""Largest figure width in inches (672 CSS px, the text column of the website)."""

MIN_FONT_PT = 10.0
"""Smallest font size (points) of any text in these figures (13.3 CSS px at natural size)."""

_RC = {"font.size": 11.0, "axes.titlesize": 12.0, "legend.fontsize": 10.0,
       "xtick.labelsize": 10.0, "ytick.labelsize": 10.0, "axes.labelsize": 11.0,
       "svg.fonttype": "path", "svg.hashsalt": "mobilitylab"}


def _figure(width: float, height: float) -> Figure:
    import matplotlib

    with matplotlib.rc_context(_RC):
        fig = Figure(figsize=(min(width, FIGURE_WIDTH), height))
    fig.set_layout_engine(None)
    return fig


def readable(fig: Any, minimum: float = MIN_FONT_PT) -> Any:
    """Raise every text of ``fig`` (titles, labels, legends, ticks) to at least ``minimum`` points.

    The library's drawings use 8-9 pt labels; a figure shown at most
    :data:`FIGURE_WIDTH` inches wide needs :data:`MIN_FONT_PT` to stay legible.

    >>> fig = Figure(); t = fig.text(0.5, 0.5, "P", fontsize=7)
    >>> readable(fig) is fig, t.get_fontsize()
    (True, 10.0)
    """
    return _finish(fig, minimum)


def _finish(fig: Figure, minimum: float = MIN_FONT_PT) -> Figure:
    """Raise every text of ``fig`` to at least ``minimum`` points (drawings of the library use 8-9 pt)."""
    MIN_FONT = minimum
    for text in fig.findobj(lambda a: hasattr(a, "get_fontsize") and hasattr(a, "set_fontsize")):
        if text.get_fontsize() < MIN_FONT:
            text.set_fontsize(MIN_FONT)
    for ax in fig.axes:
        for tick in ax.get_xticklabels() + ax.get_yticklabels():
            if tick.get_fontsize() < MIN_FONT:
                tick.set_fontsize(MIN_FONT)
    return fig


def smallest_font(fig: Figure) -> float:
    """Smallest font size (points) of the visible texts of ``fig``, tick labels included.

    >>> fig = Figure(); _ = fig.text(0.5, 0.5, "x", fontsize=7); smallest_font(fig)
    7.0
    """
    sizes = [t.get_fontsize() for t in fig.findobj(lambda a: hasattr(a, "get_fontsize"))
             if getattr(t, "get_visible", lambda: True)() and str(getattr(t, "get_text", lambda: "x")()).strip()]
    return float(min(sizes)) if sizes else float("inf")


def _label(ax: Any, xyz: Sequence[float], text: str, **kw: Any) -> Any:
    """A label at a 2-D or 3-D point, with a white halo so it stays legible over lines."""
    import matplotlib.patheffects as pe

    kw.setdefault("fontsize", 12)
    kw.setdefault("zorder", 10)
    t = ax.text(*xyz, text, **kw)
    t.set_path_effects([pe.withStroke(linewidth=3, foreground="white")])
    return t


# --------------------------------------------------------------------------- Fig. 4.1
def tree_example() -> Mechanism:
    """A planar tree (Fig. 4.1a): fixed body 0 and six bodies on six revolutes, m = n - 1.

    >>> m = tree_example(); (m.n, m.m, m.topology)
    (7, 6, 'tree')
    """
    pts = {"01": (0, 0), "12": (1.0, 1.0), "23": (2.2, 1.3), "14": (0.6, 2.2), "45": (0.0, 3.2),
           "46": (1.5, 3.0)}
    return Mechanism([Joint("R", (k[0], k[1]), name="", point=p) for k, p in pts.items()],
                     motion="planar", ground="0", name="")


def single_loop_example() -> Mechanism:
    """A planar single loop with side branches (Fig. 4.1b): m = n.

    Bodies 0, 1, 2, 3 form the simple closed chain; bodies 4 and 5 hang on it.

    >>> m = single_loop_example(); (m.n, m.m)
    (6, 6)
    """
    pts = {"01": (0, 0), "12": (0.4, 1.6), "23": (2.0, 2.0), "30": (2.6, 0.0), "24": (1.5, 3.0),
           "15": (-0.8, 2.4)}
    return Mechanism([Joint("R", (k[0], k[1]), name="", point=p) for k, p in pts.items()],
                     motion="planar", ground="0", name="")


def fig_4_1() -> Figure:
    """Fig. 4.1: (a) a tree, m = n - 1; (b) a single closed chain, m = n, the simple closed chain shaded."""
    from mobilitylab.analysis.instantaneous import instantaneous_mobility
    from mobilitylab.viz.planar import draw_planar_mechanism

    fig = _figure(7.0, 3.6)
    axes = fig.subplots(1, 2)
    tree, loop = tree_example(), single_loop_example()
    draw_planar_mechanism(tree, ax=axes[0])
    loop_bodies = ["0", "1", "2", "3"]
    draw_planar_mechanism(loop, ax=axes[1], highlight=[loop_bodies])
    if axes[1].get_legend() is not None:
        axes[1].get_legend().remove()
    for ax, mech, tag in ((axes[0], tree, "(a) tree"), (axes[1], loop, "(b) single closed chain")):
        F = instantaneous_mobility(mech).mobility
        ax.set_title(f"{tag}\nn = {mech.n}, m = {mech.m}, F = {F}", fontsize=12)
    axes[1].text(0.5, -0.04, "shaded: the simple closed chain 0-1-2-3", transform=axes[1].transAxes,
                 ha="center", va="top", fontsize=11)
    fig.subplots_adjust(left=0.02, right=0.98, top=0.84, bottom=0.08, wspace=0.1)
    return _finish(fig)


# --------------------------------------------------------------------------- Figs. 4.2, 4.3
def fig_4_2() -> Figure:
    """Fig. 4.2: the platform on five rods with its screw axis (the linear complex of (4.6), (4.7))."""
    from mobilitylab.mechanisms.platform import platform_complex, platform_geometry
    from mobilitylab.viz.platform import draw_platform

    base, top = platform_geometry("generic")
    fig = _figure(6.4, 5.0)
    ax = fig.add_subplot(projection="3d")
    screw = platform_complex(base, top).screw_axis()
    draw_platform(base, top, ax, screw=screw)
    for t in ax.texts:                      # the rod numbers of draw_platform
        t.set_fontsize(13)
    for i, p in enumerate(top, start=1):
        _label(ax, p + [0, 0, 0.15], f"$P_{i}$", color="C1", ha="center", fontsize=14)
    _label(ax, base.mean(axis=0) + [0, 0, -0.7], "frame (body 0)", ha="center", color="k")
    _label(ax, top.mean(axis=0) + [0, 0, 0.6], "platform", ha="center", color="C1")
    _label(ax, screw.point + 1.6 * screw.direction, f"screw axis, p = {screw.pitch:.2f}", color="C3")
    ax.set_axis_off()
    ax.view_init(elev=18, azim=-60)
    ax.set_box_aspect((1, 1, 1), zoom=1.45)
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    fig.subplots_adjust(left=0, right=1, top=1, bottom=0)
    return _finish(fig)


def fig_4_3() -> Figure:
    """Fig. 4.3: the five-point wheel suspension: five rods from the car body to the wheel carrier."""
    from mobilitylab.mechanisms.platform import wheel_suspension_geometry
    from mobilitylab.viz.platform import draw_wheel_suspension

    fig = _figure(6.8, 5.4)
    ax = fig.add_subplot(projection="3d")
    draw_wheel_suspension(ax, screw=True)
    g = wheel_suspension_geometry()
    for i, (b, c) in enumerate(zip(g["body"], g["carrier"]), start=1):
        _label(ax, 0.5 * (b + c), str(i), fontsize=12, weight="bold")
    _label(ax, g["hub"] + [0.0, 0.1, -0.2], "wheel carrier", color="C1")
    _label(ax, [-0.5, 0.15, 0.65], "car body", color="0.35")
    leg = ax.get_legend()
    if leg is not None:
        leg.set_bbox_to_anchor((0.0, 1.0))
    ax.view_init(elev=20, azim=-50)
    fig.subplots_adjust(left=0, right=1, top=1, bottom=0)
    return _finish(fig)


# --------------------------------------------------------------------------- Fig. 4.4
def fig_4_4() -> Figure:
    """Fig. 4.4: the truss with rod 6 (a) and without it (b), with the poles P13 and its construction."""
    from mobilitylab.analysis.poles import instant_centres
    from mobilitylab.mechanisms.truss import shaky_truss
    from mobilitylab.viz.poles import draw_poles

    fig = _figure(6.4, 7.6)
    axes = fig.subplots(2, 1)
    truss, without6 = shaky_truss(), shaky_truss(rod6=False)
    draw_poles(truss, instant_centres(truss), ax=axes[0], pairs=[("1", "3")], construction=False,
               extra_lines=[(("1", "6"), ("1", "3"))])
    draw_poles(without6, instant_centres(without6), ax=axes[1], pairs=[("1", "2"), ("2", "3"), ("1", "3")])
    p13 = instant_centres(truss).pole("1", "3").xy
    p36 = np.asarray(next(j.point for j in truss.joints if j.name == "P36"), float)[:2]
    axes[0].plot(*np.array([p13, p36]).T, color="C3", lw=1.2, ls="--")
    _label(axes[0], 0.5 * (p13 + p36) + [0, 0.15], "$P_{13}$ lies on the line of rod 6", color="C3")
    axes[0].set_title(f"(a) n = {truss.n}, m = {truss.m}")
    axes[1].set_title(f"(b) rod 6 removed: n = {without6.n}, m = {without6.m}")
    for ax in axes:
        if ax.get_legend() is not None:
            ax.get_legend().remove()
    fig.subplots_adjust(left=0.01, right=0.99, top=0.95, bottom=0.01, hspace=0.12)
    return _finish(fig)


# --------------------------------------------------------------------------- Fig. 4.5
def fig_4_5() -> Figure:
    """Fig. 4.5: bodies 1-4 joined by the four-bars 1, 2, 3 and the cut four-bar 4 (rods l4, a4)."""
    from mobilitylab.mechanisms.fourbars import FourFourBars

    chain = FourFourBars.generic()
    ref = chain.reference()
    fig = _figure(6.0, 5.6)
    ax = fig.add_subplot()
    chain.draw(ax, ref["phi1"], ref["phi2"], ref["phi3"], ref["modes"])
    X = chain._pivots(ref["phi1"], ref["phi2"], ref["phi3"], ref["modes"])
    for fb in chain.fourbars:
        mid = np.mean([X[(fb.name, k)] for k in ("O", "Q", "Oc", "Qc")], axis=0)
        _label(ax, mid, f"four-bar {fb.name}", color="C3", ha="center", va="center", fontsize=11)
    P = {k: np.asarray(X[k]) for k in ("P1", "P2", "P3", "P4")}
    mid4 = np.mean(list(P.values()), axis=0)
    _label(ax, mid4 + [0.0, 0.0], "four-bar 4 (cut)", color="C3", ha="center", va="center")
    for a, b, name in (("P1", "P2", r"$\ell_4$"), ("P3", "P4", "$a_4$")):
        m = 0.5 * (P[a] + P[b])
        _label(ax, m + [0, 0.12], name, ha="center")
    # the x, y frame on body 1 (on the fixed link l1 of four-bar 1)
    O = np.asarray(X[("1", "O")])
    for d, name in (((0.9, 0), "x"), ((0, 0.9), "y")):
        ax.annotate("", O + np.array(d), O, arrowprops=dict(arrowstyle="->", lw=1.5))
        _label(ax, O + 1.1 * np.array(d), name, ha="center", va="center")
    ax.set_axis_off()
    ax.set_title("bodies 1-4 and four-bars 1-4")
    fig.subplots_adjust(left=0.01, right=0.99, top=0.93, bottom=0.01)
    return _finish(fig)


# --------------------------------------------------------------------------- Bricard helpers
def _cube(ax: Any, points: np.ndarray) -> None:
    """The dashed cube whose corners the chain's corner points span."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    for a in range(3):
        for u in (lo, hi):
            for v in (lo, hi):
                b, c = [k for k in range(3) if k != a]
                p, q = np.empty(3), np.empty(3)
                p[a], q[a] = lo[a], hi[a]
                p[b] = q[b] = u[b]
                p[c] = q[c] = v[c]
                ax.plot(*np.array([p, q]).T, color="0.55", lw=0.9, ls="--", zorder=0)


def _triad(ax: Any, origin: Sequence[float], body: int = 0, length: float = 0.45) -> None:
    """The basis e^body (unit vectors along x, y, z) at ``origin``."""
    o = np.asarray(origin, float)
    for k in range(3):
        d = np.eye(3)[k] * length
        ax.quiver(*o, *d, color="C3", lw=1.8, arrow_length_ratio=0.25)
        _label(ax, o + 1.25 * d, rf"$\mathbf{{e}}^{{{body}}}_{{{k + 1}}}$", color="C3", ha="center",
               fontsize=14)


def _chain_axes3d(fig: Figure, rect: Sequence[float] | None = None) -> Any:
    ax = fig.add_subplot(projection="3d") if rect is None else fig.add_axes(rect, projection="3d")
    ax.set_proj_type("ortho")
    ax.set_axis_off()
    return ax


def _frame_chain(ax: Any, config: Any, plates: np.ndarray, margin: float = 0.25) -> None:
    pts = np.vstack([plates.reshape(-1, 3), config.points])
    lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
    mid, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))


def _body_labels(ax: Any, config: Any, plates: np.ndarray) -> None:
    for b in range(config.n_bodies):
        c = plates[b].reshape(-1, 3).mean(axis=0)
        _label(ax, c, config.body_names[b], fontsize=12, weight="bold", ha="center", va="center",
               color="0.1")


def _relabel_joints(artists: dict[str, Any]) -> None:
    for t in artists["labels"]:
        t.set_fontsize(11)
        t.set_color("0.1")
        import matplotlib.patheffects as pe

        t.set_path_effects([pe.withStroke(linewidth=3, foreground="white")])


def _triangle_angle(tri: np.ndarray, k: int) -> float:
    a, b = tri[(k + 1) % 3] - tri[k], tri[(k + 2) % 3] - tri[k]
    return float(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))


# --------------------------------------------------------------------------- Figs. 4.6, 4.7
def fig_4_6(gamma_deg: float = 30.0) -> Figure:
    """Fig. 4.6: the trihedral Bricard mechanism in its cube configuration, with P, e^0 and gamma."""
    from mobilitylab.mechanisms import bricard_trihedral as bt
    from mobilitylab.mechanisms.chains import body_plates, flap_lengths
    from mobilitylab.viz.chains import draw_chain

    gamma = np.radians(gamma_deg)
    cfg = bt.configuration(0.0)
    s = bt.flap_length(gamma)
    fig = _figure(6.0, 5.6)
    ax = _chain_axes3d(fig)
    _cube(ax, cfg.points)
    artists = draw_chain(ax, cfg, flap=s, axis_extra=0.25, alpha=0.6)
    _relabel_joints(artists)
    plates = body_plates(cfg, flap_lengths(cfg, s))
    _body_labels(ax, cfg, plates)
    P = cfg.points[5]
    ax.scatter(*P, color="k", s=30, depthshade=False)
    _label(ax, P + [-0.12, 0.1, 0.08], "P", fontsize=13, weight="bold")
    _triad(ax, P)
    # gamma: the angle of a flap triangle at the far end of its edge (body 1, first flap)
    tri = plates[1][0]
    k = int(np.argmin([abs(_triangle_angle(tri, j) - gamma) for j in range(3)]))
    v, a, b = tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]
    ua, ub = (a - v) / np.linalg.norm(a - v), (b - v) / np.linalg.norm(b - v)
    arc = np.array([v + 0.3 * (np.cos(t) * ua + np.sin(t) * (ub - (ub @ ua) * ua)
                               / np.linalg.norm(ub - (ub @ ua) * ua))
                    for t in np.linspace(0, _triangle_angle(tri, k), 20)])
    ax.plot(*arc.T, color="k", lw=1.5)
    _label(ax, v + 0.42 * (ua + ub) / np.linalg.norm(ua + ub), r"$\gamma$", fontsize=13, ha="center")
    ax.view_init(elev=22, azim=-58)
    _frame_chain(ax, cfg, plates, margin=0.3)
    ax.set_title(f"cube configuration, all φ_i = 0, γ = {gamma_deg:g}°".replace("φ_i", "$\\varphi_i$"))
    fig.subplots_adjust(left=0, right=1, top=0.95, bottom=0)
    return _finish(fig)


def fig_4_7(samples: int = 481) -> Figure:
    """Fig. 4.7: phi2 against phi1 by (4.22), both assembly branches."""
    from mobilitylab.mechanisms import bricard_trihedral as bt

    lo, hi = bt.PHI1_RANGE_DEG
    phi1 = np.linspace(lo, hi, samples)
    fig = _figure(6.0, 4.2)
    ax = fig.add_subplot()
    for branch, style in ((1, "-"), (2, "--")):
        phi2 = [np.degrees(bt.phi2_of(np.radians(p), branch)) for p in phi1]
        ax.plot(phi1, phi2, style, color="C0", lw=2, label=f"branch {branch}")
    ax.plot([0], [0], "ko")
    ax.annotate("cube configuration\n(Fig. 4.6)", (0, 0), (-95, -25), fontsize=11,
                arrowprops=dict(arrowstyle="->"))
    ax.set_xlabel(r"$\varphi_1$ [deg]")
    ax.set_ylabel(r"$\varphi_2$ [deg]")
    ax.set_xticks(np.arange(-210, 31, 30))
    ax.set_yticks(np.arange(-30, 211, 30))
    ax.grid(alpha=0.4)
    ax.legend(loc="center")
    ax.set_title(r"$\sin\varphi_2 = \sin\varphi_1 / (1 - \sin\varphi_1)$  (4.22)")
    fig.subplots_adjust(left=0.13, right=0.97, top=0.9, bottom=0.13)
    return _finish(fig)


# --------------------------------------------------------------------------- Figs. 4.8-4.10
def _line_chain(ax: Any, cfg: Any, title: str, cube: bool = True, leg: float = 0.5) -> None:
    """The line-symmetric chain: triangular plates, thick joint axes (hinges), numbers and P."""
    import matplotlib.patheffects as pe
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from mobilitylab.mechanisms import bricard_line as bl
    from mobilitylab.viz.chains import BODY_COLORS

    if cube:
        _cube(ax, cfg.points)
    plates = bl.body_plates(cfg, leg)
    for b in range(6):
        ax.add_collection3d(Poly3DCollection([plates[b]], facecolor=BODY_COLORS[b], edgecolor="k",
                                             linewidths=0.6, alpha=0.6))
    for k in range(6):
        a, s = bl.EDGE_TERMS[k]
        e = s * cfg.rotations[k][:, a]
        p = cfg.points[k]
        seg = np.array([p - 0.3 * e, p + 1.3 * e])
        ax.plot(*seg.T, color="k", lw=2.6)
        t = ax.text(*(p + 1.45 * e), cfg.joint_names[k], fontsize=11, color="k", ha="center", va="center")
        t.set_path_effects([pe.withStroke(linewidth=3, foreground="white")])
    _body_labels(ax, cfg, plates[:, None])
    P = cfg.points[0]
    ax.scatter(*P, color="k", s=30, depthshade=False)
    _label(ax, P + [-0.15, 0.12, -0.18], "P", fontsize=13, weight="bold")
    ax.view_init(elev=22, azim=-62)
    _frame_chain(ax, cfg, plates[:, None], margin=0.3)
    ax.set_title(title)


def fig_4_8() -> Figure:
    """Fig. 4.8: the line-symmetric Bricard mechanism in the cube, with P, e^0 and the line of symmetry."""
    from mobilitylab.mechanisms import bricard_line as bl

    cfg = bl.solve(0.0, 2)
    fig = _figure(6.0, 5.6)
    ax = _chain_axes3d(fig)
    _line_chain(ax, cfg, r"cube configuration, all $\varphi_i = 0$")
    _triad(ax, cfg.points[0], length=0.4)
    p, d = bl.symmetry_line(cfg)
    c = p + ((np.array([0.5, -0.5, 0.5]) - p) @ d) * d
    seg = np.array([c - 1.0 * d, c + 1.0 * d])
    ax.plot(*seg.T, color="C4", lw=2.0, ls=":")
    _label(ax, seg[1] + [0.05, 0, 0.05], "line of symmetry", color="C4")
    fig.subplots_adjust(left=0, right=1, top=0.95, bottom=0)
    return _finish(fig)


def fig_4_9(samples: int = 601) -> Figure:
    """Fig. 4.9: phi2k and phi3k (k = 1, 2) against phi1 by (4.37) and (4.34).

    ``phi_3`` is drawn in ``(-270, 90]`` degrees so that every curve is
    continuous; the cube position (Fig. 4.8) and the second configuration
    (Fig. 4.10a) at ``phi_1 = 0`` are marked, and the bounds of ``phi_1``.
    """
    from mobilitylab.mechanisms import bricard_line as bl

    phi1 = np.linspace(bl.PHI1_MIN, bl.PHI1_MAX, samples)
    fig = _figure(6.6, 4.6)
    ax = fig.add_subplot()
    for k, style in ((1, "--"), (2, "-")):
        angles = np.degrees(np.array([bl.joint_angles(p, k) for p in phi1]))
        phi3 = np.where(angles[:, 2] > 90, angles[:, 2] - 360, angles[:, 2])
        ax.plot(angles[:, 0], angles[:, 1], style, color="C0", lw=2, label=rf"$\varphi_{{2_{k}}}$")
        ax.plot(angles[:, 0], phi3, style, color="C1", lw=2, label=rf"$\varphi_{{3_{k}}}$")
    for bound in (bl.PHI1_MIN, bl.PHI1_MAX):
        ax.axvline(np.degrees(bound), color="0.6", lw=0.8)
    ax.plot([0, 0], [0, 90], "ko", ms=5)
    ax.annotate("Fig. 4.8", (0, 0), (25, -40), fontsize=12, arrowprops=dict(arrowstyle="->"))
    ax.annotate("Fig. 4.10a", (0, 90), (25, 130), fontsize=12, arrowprops=dict(arrowstyle="->"))
    ax.set_xlabel(r"$\varphi_1$ [deg]")
    ax.set_ylabel("angle [deg]")
    ax.set_yticks(np.arange(-270, 181, 45))
    ax.grid(alpha=0.4)
    ax.legend(ncol=2, loc="lower left", fontsize=14)
    ax.set_title(r"$k = 1$ dashed, $k = 2$ solid; bounds of $\varphi_1$ in grey")
    fig.subplots_adjust(left=0.12, right=0.97, top=0.9, bottom=0.13)
    return _finish(fig)


def fig_4_10() -> Figure:
    """Fig. 4.10: (a) the second mobile configuration at phi1 = 0; (b) the rigid configuration."""
    from mobilitylab.mechanisms import bricard_line as bl

    fig = _figure(7.0, 3.9)
    a = _chain_axes3d(fig, [0.0, 0.0, 0.5, 0.9])
    b = _chain_axes3d(fig, [0.5, 0.0, 0.5, 0.9])
    second = bl.solve(0.0, 1)
    deg = np.degrees(second.angles).round(0).astype(int) + 0
    _line_chain(a, second, "(a) second configuration\n" + rf"$\varphi_1 = 0$, $\varphi_2 = {deg[1]}°$",
                cube=False)
    rigid = bl.reversed_configuration(bl.RIGID_POSITION, 1)
    _line_chain(b, rigid, "(b) rigid configuration\njoint 1 re-closed reversed", cube=False)
    return _finish(fig)


# --------------------------------------------------------------------------- Fig. 4.11
def fig_4_11(phi1_deg: float = 50.0, beta_deg: float = 30.0) -> Figure:
    """Fig. 4.11: the homokinetic coupling S1 R1 S2 R2 + R3 with the plane Sigma and the point A."""
    from mobilitylab.mechanisms.couplings import HomokineticCoupling
    from mobilitylab.viz.couplings import CouplingRenderer

    cp = HomokineticCoupling()
    renderer = CouplingRenderer(cp, phi1_grid=tuple(np.arange(0.0, 360.0, 10.0)))
    left, _, phi2, _ = renderer.segments(phi1_deg, beta_deg)
    fig = _figure(6.4, 5.4)
    ax = _chain_axes3d(fig)
    for pts, style in left:
        style = dict(style)
        if style.get("ls") == "--":                 # the plane Sigma: a filled square
            from mpl_toolkits.mplot3d.art3d import Poly3DCollection

            ax.add_collection3d(Poly3DCollection([pts[:4]], facecolor="C4", alpha=0.12, edgecolor="C4"))
            low = pts[:4][np.argmin(pts[:4, 2])]
            _label(ax, low + [0, 0, 0.1], r"plane $\Sigma$", fontsize=14, color="C4")
            continue
        ax.plot(*pts.T, **style)
    p1, b = np.radians(phi1_deg), np.radians(beta_deg)
    x = renderer.solution(phi1_deg, beta_deg)
    mech = cp.mechanism(p1, b, x)
    for j in mech.joints:
        offset = {"S1": [0.0, -0.35, -0.3], "S2": [0.1, 0.1, 0.15], "R1": [-0.45, 0.0, 0.1],
                  "R2": [0.1, 0.0, 0.25], "R3": [0.0, -0.2, 0.25]}[j.name]
        ax.scatter(*j.point, color="k", s=18, depthshade=False)
        _label(ax, np.asarray(j.point) + offset, f"${j.name[0]}_{j.name[1]}$", fontsize=14)
    A = cp.point_A(p1, b, x)
    ax.scatter(*A, color="C3", s=30, depthshade=False)
    _label(ax, A + [0.1, 0.1, 0.1], "A", color="C3", fontsize=13, weight="bold")
    T = cp.transforms(p1, b, x)
    pts = cp.body_points()
    for body in ("1", "2", "3", "4"):
        R, t = T[body]
        w = pts[body] @ R.T + t
        where = w[0] if body in ("1", "2") else w[:2].mean(axis=0)
        name = {"1": "shaft 1", "2": "shaft 2"}.get(body, f"link {body}")
        shift = {"3": [-0.9, 0, 0.2], "4": [0.7, 0, 0.1]}.get(body, [0, 0, -0.35])
        _label(ax, where + shift, name, ha="center", fontsize=11)
    ax.view_init(elev=24, azim=-62)
    half = 2.2
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_zlim(-half, half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_title(rf"$\beta = {beta_deg:g}°$, $\varphi_1 = {phi1_deg:g}°$, "
                 rf"$\varphi_2 = {np.degrees(phi2):.1f}°$ (body 0: the frame)")
    fig.subplots_adjust(left=0, right=1, top=0.95, bottom=0)
    return _finish(fig)


# --------------------------------------------------------------------------- Fig. 4.12
def fig_4_12(Q: Sequence[Sequence[float]] | None = None) -> Figure:
    """Fig. 4.12: (a) the tiling of Q with Q' and t1, t2; (b) clusters 1-4 around O1-O4."""
    from matplotlib.patches import Polygon

    from mobilitylab.mechanisms.tilings import DEFAULT_QUAD, as_quad, flat_patch, q_prime, tiling_translations

    A = as_quad(DEFAULT_QUAD if Q is None else Q)
    fig = _figure(7.0, 3.9)
    axa, axb = fig.subplots(1, 2)
    P = flat_patch(A, 5, 5)
    P = P - P[2, 2] + A[0]                    # so that tile (2, 2) is Q itself

    def tile(i: int, j: int) -> np.ndarray:
        return np.array([P[i, j], P[i + 1, j], P[i + 1, j + 1], P[i, j + 1]])

    for ax in (axa, axb):
        for i in range(5):
            for j in range(5):
                ax.add_patch(Polygon(tile(i, j), closed=True, facecolor="none", edgecolor="0.55", lw=0.8))
        ax.set_aspect("equal")
        ax.set_axis_off()
    # (a) Q, Q', t1, t2
    Qp = q_prime(A, 1)
    axa.add_patch(Polygon(A, closed=True, facecolor="C0", alpha=0.45, edgecolor="k", lw=1.5))
    axa.add_patch(Polygon(Qp, closed=True, facecolor="C1", alpha=0.45, edgecolor="k", lw=1.5))
    _label(axa, 0.6 * A.mean(axis=0) + 0.4 * A[1], "Q", ha="center", va="center", fontsize=13,
           weight="bold")
    _label(axa, Qp.mean(axis=0), "Q′", ha="center", va="center", fontsize=13, weight="bold")
    t1, t2 = tiling_translations(A)
    for t, name, start in ((t1, "$\\mathbf{t}_1$", A[0]), (t2, "$\\mathbf{t}_2$", A[1])):
        axa.annotate("", start + t, start, arrowprops=dict(arrowstyle="-|>", lw=2, color="C3"))
        _label(axa, start + 0.8 * t + [0.04, -0.12], name, color="C3", fontsize=13)
    axa.set_title("(a) tiling of Q")
    # (b) clusters: Q1 = tile (2, 2), O1 its corner A2; O2, O3, O4 the corners of Q4
    names = {(2, 2): "$Q_1$", (3, 2): "$Q_2$", (3, 3): "$Q_3$", (2, 3): "$Q_4$", (1, 4): "$Q_5$"}
    centres = {"$O_1$": P[3, 3], "$O_2$": P[2, 3], "$O_3$": P[2, 4], "$O_4$": P[3, 4]}
    shade = ["C0", "C2", "C4", "C1"]
    where = {"$O_1$": [0.08, 0.05], "$O_2$": [-0.3, 0.05], "$O_3$": [-0.3, 0.06], "$O_4$": [0.06, 0.06]}
    for k, (name, c) in enumerate(centres.items()):
        i, j = [(3, 3), (2, 3), (2, 4), (3, 4)][k]
        ring = np.array([P[i - 1, j - 1], P[i, j - 1], P[i + 1, j - 1], P[i + 1, j], P[i + 1, j + 1],
                         P[i, j + 1], P[i - 1, j + 1], P[i - 1, j]])
        if k == 0:
            axb.add_patch(Polygon(ring, closed=True, facecolor=shade[k], alpha=0.35, edgecolor="none"))
        inset = c + 0.93 * (ring - c)
        axb.add_patch(Polygon(inset, closed=True, facecolor="none", edgecolor=shade[k], lw=2.0,
                              ls="-" if k == 0 else (0, (4, 2))))
        axb.plot(*c, "ko", ms=4)
        _label(axb, c + where[name], name, fontsize=14, weight="bold")
    for (i, j), name in names.items():
        _label(axb, tile(i, j).mean(axis=0), name, ha="center", va="center", fontsize=14)
    for ax in (axa, axb):
        lo, hi = P[1:5, 1:6].reshape(-1, 2).min(axis=0), P[1:5, 1:6].reshape(-1, 2).max(axis=0)
        ax.set_xlim(lo[0] - 0.1, hi[0] + 0.1)
        ax.set_ylim(lo[1] - 0.1, hi[1] + 0.1)
    axb.set_title("(b) cluster 1 (shaded) and clusters 2-4\naround $O_1$-$O_4$ (dashed)")
    fig.subplots_adjust(left=0.01, right=0.99, top=0.86, bottom=0.01, wspace=0.05)
    return _finish(fig)


FIGURES = {"4.1": fig_4_1, "4.2": fig_4_2, "4.3": fig_4_3, "4.4": fig_4_4, "4.5": fig_4_5,
           "4.6": fig_4_6, "4.7": fig_4_7, "4.8": fig_4_8, "4.9": fig_4_9, "4.10": fig_4_10,
           "4.11": fig_4_11, "4.12": fig_4_12}
"""Book figure number -> function drawing it."""
