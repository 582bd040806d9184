"""Gluing the book's figures into a chapter as crisp SVG (MyST-NB ``glue:figure``).

A chapter cell computes a figure (usually one of
:mod:`mobilitylab.viz.book_figures`) and calls :func:`glue_figure`; the
markdown places it, numbered and captioned::

    ```{glue:figure} fig-tri-cube
    :name: fig-tri-cube

    The mechanism in its cube configuration (cf. Fig. 4.6 of the book).
    ```

and the prose refers to it with ``{numref}`fig-tri-cube```.  The figure is
glued as SVG (vector graphics, sharp at any zoom) and not displayed where it
is computed.
"""

from __future__ import annotations

from typing import Any

from IPython.display import SVG

from mobilitylab.viz.renderer import close_figure, figure_bytes

__all__ = ["svg_of", "glue_figure"]


def svg_of(fig: Any) -> SVG:
    """The figure as an IPython :class:`~IPython.display.SVG` object (the figure is closed).

    >>> from matplotlib.figure import Figure
    >>> fig = Figure(figsize=(1, 1)); _ = fig.add_subplot().plot([0, 1])
    >>> svg_of(fig).data.lstrip().startswith("<svg")
    True
    """
    data = figure_bytes(fig, "svg")
    close_figure(fig)
    return SVG(data)


def glue_figure(key: str, fig: Any) -> None:
    """Glue ``fig`` as SVG under ``key`` for a ``glue:figure`` directive; nothing is displayed here."""
    from myst_nb import glue

    glue(key, svg_of(fig), display=False)
