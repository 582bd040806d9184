"""Off-screen rendering of matplotlib figures for the slider explorers.

:func:`figure_bytes` encodes a figure, :func:`close_figure` closes one made
with pyplot, :func:`set_cube_limits` and :func:`bounding_cube` give a 3-D axes
a cubic box, and :class:`FrameRenderer` is the base of the reusable frame
renderers (:class:`~mobilitylab.viz.chains.ChainRenderer`,
:class:`~mobilitylab.viz.bricard_line.LineBricardRenderer`,
:class:`~mobilitylab.viz.couplings.CouplingRenderer`): one figure, not managed
by pyplot, made once with its 3-D axes, its heading, readout and warning
texts; the artists are made once and later only moved.
"""

from __future__ import annotations

import io
from typing import Any, Iterable, Sequence

import numpy as np
from matplotlib.figure import Figure

#: Text shown instead of the mechanism where it cannot be assembled.
CANNOT_ASSEMBLE = "cannot be assembled here"


def figure_bytes(figure: Figure, frame_format: str = "png", dpi: int = 80) -> bytes:
    """Encode a matplotlib figure as image bytes.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure to encode; it is not closed.
    frame_format : str, optional
        Image format understood by :meth:`matplotlib.figure.Figure.savefig`
        and by the browser, ``"png"`` by default.
    dpi : int, optional
        Resolution in dots per inch, 80 by default.

    Returns
    -------
    bytes
        The encoded image.

    Examples
    --------
    >>> figure_bytes(Figure(figsize=(1, 1)))[:4]
    b'\\x89PNG'
    """
    buffer = io.BytesIO()
    figure.savefig(buffer, format=frame_format, dpi=dpi)
    return buffer.getvalue()


def close_figure(figure: Figure) -> None:
    """Close a figure made with pyplot (a no-op for a figure pyplot does not manage).

    >>> import matplotlib.pyplot as plt
    >>> fig = plt.figure(); close_figure(fig); plt.fignum_exists(fig.number)
    False
    """
    import matplotlib.pyplot as plt

    plt.close(figure)


def bounding_cube(points: Any, margin: float = 0.0) -> tuple[float, np.ndarray]:
    """Half-width and centre of the smallest axis-aligned cube around ``points``, widened by ``margin``.

    >>> half, centre = bounding_cube([[0, 0, 0], [2, 1, 0]], margin=0.5)
    >>> half, centre.tolist()
    (1.5, [1.0, 0.5, 0.0])
    """
    pts = np.asarray(points, float).reshape(-1, 3)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return 0.5 * float((hi - lo).max()) + margin, 0.5 * (lo + hi)


def set_cube_limits(ax: Any, centre: Sequence[float], half: float, zoom: float | None = None) -> None:
    """Make the box of a 3-D axes the cube ``centre ± half`` (with box aspect 1:1:1 and ``zoom`` if given).

    >>> fig = Figure(); ax = fig.add_subplot(projection="3d")
    >>> set_cube_limits(ax, (0, 1, 2), 0.5); [float(z) for z in ax.get_zlim()]
    [1.5, 2.5]
    """
    c = np.asarray(centre, float)
    ax.set_xlim(c[0] - half, c[0] + half)
    ax.set_ylim(c[1] - half, c[1] + half)
    ax.set_zlim(c[2] - half, c[2] + half)
    if zoom is not None:
        ax.set_box_aspect((1, 1, 1), zoom=zoom)


class FrameRenderer:
    """Base of the frame renderers: one reused off-screen figure with 3-D axes and three texts.

    The figure is made once with :class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`
    (pyplot does not manage it, so closing it, as
    :func:`~mobilitylab.notebook.explorer.frame_explorer` does, is harmless);
    every call of a subclass returns that same figure, valid until the next
    call.  A subclass makes its moving artists once, lists them in
    ``moving``, and per frame calls :meth:`show` with the readout text or
    :meth:`cannot_assemble` with the reason.

    Parameters
    ----------
    figsize
        Figure size in inches.
    rects
        One ``[left, bottom, width, height]`` per 3-D axes.
    view
        ``(elev, azim)`` in degrees for every axes, or None to keep the default.
    readout_x, heading_y, warning_x
        Positions (figure fraction) of the readout (right, vertically centred),
        the heading (top left) and the warning (centred); None omits that text.
    wrap_warning
        Wrap the warning text.

    Examples
    --------
    >>> r = FrameRenderer((2, 2), [[0, 0, 1, 1]], readout_x=0.7, heading_y=0.95, warning_x=0.3)
    >>> r.cannot_assemble("no real root") is r.figure, r.warning.get_text()
    (True, 'cannot be assembled here\\n(no real root)')
    >>> _ = r.show("angles"); r.warning.get_text(), r.readout.get_text()
    ('', 'angles')
    """

    def __init__(self, figsize: tuple[float, float], rects: Sequence[Sequence[float]], *,
                 view: tuple[float, float] | None = None, readout_x: float | None = None,
                 heading_y: float | None = None, warning_x: float | None = None,
                 wrap_warning: bool = False) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        self.figure = Figure(figsize=figsize)
        FigureCanvasAgg(self.figure)
        self.axes = [self.figure.add_axes(list(rect), projection="3d") for rect in rects]
        for ax in self.axes:
            if view is not None:
                ax.view_init(elev=view[0], azim=view[1])
            ax.set_axis_off()
        self.readout = (None if readout_x is None else
                        self.figure.text(readout_x, 0.5, "", family="monospace", fontsize=9, va="center"))
        self.heading = None if heading_y is None else self.figure.text(0.02, heading_y, "", fontsize=10, va="top")
        self.warning = (None if warning_x is None else
                        self.figure.text(warning_x, 0.5, "", fontsize=13, color="#b00000", ha="center",
                                         va="center", wrap=wrap_warning))
        self.moving: list[Any] = []

    @property
    def ax(self) -> Any:
        """The first (often the only) 3-D axes."""
        return self.axes[0]

    @property
    def text(self) -> Any:
        """The readout text (an alias of ``readout``)."""
        return self.readout

    def set_heading(self, text: str) -> None:
        """Write the heading (top left)."""
        self.heading.set_text(text)

    def _set_visible(self, artists: Iterable[Any], visible: bool) -> None:
        for artist in artists:
            artist.set_visible(visible)

    def show(self, readout: str) -> Figure:
        """Show the moving artists, clear the warning and write ``readout``; return the figure."""
        self._set_visible(self.moving, True)
        if self.warning is not None:
            self.warning.set_text("")
        if self.readout is not None:
            self.readout.set_text(readout)
        return self.figure

    def cannot_assemble(self, reason: str = "") -> Figure:
        """Hide the moving artists and say the mechanism cannot be assembled (``reason`` in parentheses)."""
        self._set_visible(self.moving, False)
        self.warning.set_text(CANNOT_ASSEMBLE + (f"\n({reason})" if reason else ""))
        if self.readout is not None:
            self.readout.set_text("")
        return self.figure
