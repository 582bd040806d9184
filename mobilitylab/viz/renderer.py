"""Off-screen rendering of matplotlib figures into image bytes for the slider explorers.
"""

from __future__ import annotations

import io

from matplotlib.figure import Figure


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
