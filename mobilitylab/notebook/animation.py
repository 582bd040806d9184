"""Animations that work on the static website: matplotlib's JavaScript HTML without its CDN stylesheet.
"""

from __future__ import annotations

import re
from typing import Any

_CDN_STYLESHEET = re.compile(r"<link[^>]*href=\"https?://[^\"]*font-awesome[^\"]*\"[^>]*>\s*")


def animation_html(animation: Any, **to_jshtml_options: Any) -> Any:
    """Offline-safe HTML player of a matplotlib animation.

    ``animation.to_jshtml()`` gives a player (frames embedded, buttons and a
    slider in JavaScript) that works on the static website, but it links a
    Font Awesome 4 stylesheet on a CDN: offline that request fails and the
    buttons lose their icons.  This drops the link; the book's theme (and
    JupyterLab) already provide Font Awesome, which draws the same icons.

    Parameters
    ----------
    animation : matplotlib.animation.Animation
        For example a :class:`matplotlib.animation.FuncAnimation`.  Close its
        figure afterwards (``plt.close(fig)``), or Jupyter also shows a still.
    **to_jshtml_options
        Passed to ``animation.to_jshtml`` (``fps``, ``embed_frames``,
        ``default_mode``).

    Returns
    -------
    IPython.display.HTML
        The player, to be the last expression of a cell.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from matplotlib.animation import FuncAnimation
    >>> fig, ax = plt.subplots(figsize=(1, 1))
    >>> player = animation_html(FuncAnimation(fig, lambda k: [], frames=2))
    >>> plt.close(fig)
    >>> "maxcdn" in player.data, "anim-slider" in player.data
    (False, True)
    """
    from IPython.display import HTML

    return HTML(_CDN_STYLESHEET.sub("", animation.to_jshtml(**to_jshtml_options)))


