"""3-D views the reader turns with the mouse and poses with sliders, on the static website and in Jupyter.

:func:`show` turns a :class:`~mobilitylab.viz.threejs.PosedScene` into one
self-contained HTML block: the packed scene (JSON in a
``<script type="application/json">``), the viewer (``viewer3d.js``, next to this
module, about 12 KB) and a call that starts it.  The viewer draws the bodies
with three.js, lets the reader turn (drag), pan (right drag) and zoom (wheel)
the camera, and re-poses the bodies from the precomputed frames when a slider
moves: the camera stays where the reader put it.  Sliders are
``<input type="range">`` elements that announce the angle
(``aria-valuetext``), next to a readout of the angles at 16 px and a plot
whose markers follow the sliders.  Nothing needs a kernel or a network.

Where three.js comes from
-------------------------
The vendored bundle ``mobilitylab/notebook/static/three/three-mlab.min.js`` (see
its README) is package data, so a chapter runs anywhere the package is
installed; the website serves it as ``_static/three/three-mlab.min.js``
(``html_static_path`` in ``_config.yml``), and the viewer finds it next to the
page's own Sphinx script ``documentation_options.js``, so one copy serves every
page, from ``http://`` or ``file://``.  In Jupyter there is no ``_static``:
:func:`load_library` puts the same file inline into the notebook once (the
chapters run it in a cell tagged ``remove-cell``, which the website drops).

Examples
--------
>>> from mobilitylab.viz.threejs import trihedral_view
>>> html = view_html(trihedral_view(step_deg=30.0))
>>> html.count('type="application/json"'), "mlabView3d(" in html
(1, True)
"""

from __future__ import annotations

import hashlib
import html as html_lib
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mobilitylab.core.errors import MechanismError

if TYPE_CHECKING:  # pragma: no cover
    from mobilitylab.viz.threejs import PosedScene

__all__ = ["VIEWER_JS", "LIBRARY", "view_html", "show", "load_library", "library_html", "STAGE_HEIGHT"]

VIEWER_JS = Path(__file__).with_name("viewer3d.js")
"""The viewer's JavaScript (inlined into every view)."""

LIBRARY = Path(__file__).with_name("static") / "three" / "three-mlab.min.js"
"""The vendored three.js bundle (served by the website as ``_static/three/three-mlab.min.js``)."""

STAGE_HEIGHT = 460
"""Height of the 3-D canvas in CSS pixels (its width is the page column's)."""

_CSS = """
.mlab3d { margin: 0.5em 0 1em 0; font-family: var(--pst-font-family-base, sans-serif); color: #222; }
.mlab3d-title { font-size: 16px; font-weight: 600; margin-bottom: 0.3em; }
.mlab3d-stage { position: relative; width: 100%; border: 1px solid #d0d0d0; border-radius: 4px;
  overflow: hidden; touch-action: none; cursor: grab; background: #fff; }
.mlab3d-stage canvas { display: block; }
.mlab3d-labels { position: absolute; left: 0; top: 0; right: 0; bottom: 0; pointer-events: none; overflow: hidden; }
.mlab3d-label { position: absolute; left: 0; top: 0; white-space: nowrap; font: 600 14px/1.2 sans-serif; }
.mlab3d-body { color: #fff; border-radius: 1em; min-width: 1.3em; padding: 1px 5px; text-align: center;
  box-shadow: 0 0 0 1.5px #fff; }
.mlab3d-joint { color: #111; background: rgba(255, 255, 255, 0.8); padding: 0 3px; border-radius: 3px;
  font-weight: 500; font-style: italic; }
.mlab3d-note { color: #333; font-size: 15px; background: rgba(255, 255, 255, 0.8); padding: 0 4px; }
.mlab3d-status { font-size: 14px; color: #a33; }
.mlab3d-controls { display: flex; flex-wrap: wrap; align-items: center; gap: 0.4em 1.6em; font-size: 16px;
  margin: 0.6em 0 0.3em 0; }
.mlab3d-control { display: flex; align-items: center; gap: 0.5em; }
.mlab3d-control input[type=range] { width: min(380px, 55vw); }
.mlab3d-control select { font-size: 16px; }
.mlab3d-control output { min-width: 4.5em; font-variant-numeric: tabular-nums; }
.mlab3d-readout { display: flex; flex-wrap: wrap; gap: 0.2em 1.6em; font-size: 16px;
  font-variant-numeric: tabular-nums; margin: 0.2em 0; }
.mlab3d-notes { font-size: 14px; color: #555; }
.mlab3d-plot svg { width: 100%; max-width: 560px; height: auto; display: block; margin-top: 0.4em; }
"""


def _viewer_js() -> str:
    return VIEWER_JS.read_text(encoding="utf-8")


def view_html(scene: "PosedScene", height: int = STAGE_HEIGHT) -> str:
    """The self-contained HTML block of a 3-D view (see the module notes).

    Parameters
    ----------
    scene
        The scene, e.g. :func:`mobilitylab.viz.threejs.trihedral_view`.
    height
        Height of the canvas in CSS pixels.

    Raises
    ------
    MechanismError
        If ``height`` is not a positive number of pixels.

    Examples
    --------
    >>> from mobilitylab.viz.threejs import trihedral_view
    >>> view_html(trihedral_view(step_deg=30.0), height=300).count('class="mlab3d-stage" style="height: 300px"')
    1
    """
    if not (isinstance(height, int) and height > 0):
        raise MechanismError(f"height must be a positive number of pixels, got {height!r}")
    data = scene.json_text()
    uid = "mlab3d-" + hashlib.sha1(data.encode("utf-8")).hexdigest()[:12]
    notes = "".join(f"<div>{html_lib.escape(n)}</div>" for n in scene.notes)
    return (
        f"<style>{_CSS}</style>\n"
        f'<div class="mlab3d" id="{uid}">\n'
        f'<div class="mlab3d-title">{html_lib.escape(scene.title)}</div>\n'
        f'<div class="mlab3d-stage" style="height: {height}px"><div class="mlab3d-labels"></div></div>\n'
        f'<div class="mlab3d-status" role="status">Loading the 3-D view …</div>\n'
        f'<div class="mlab3d-controls"></div>\n'
        f'<div class="mlab3d-readout"></div>\n'
        f'<div class="mlab3d-notes">{notes}</div>\n'
        f'<div class="mlab3d-plot"></div>\n'
        f'<script type="application/json" class="mlab3d-data">{data}</script>\n'
        f"</div>\n"
        f"<script>{_viewer_js()}</script>\n"
        f"<script>window.mlabView3d(document.getElementById({uid!r}));</script>\n"
    )


def show(scene: "PosedScene", height: int = STAGE_HEIGHT) -> Any:
    """The 3-D view as ``IPython.display.HTML``, to be the last expression of a cell.

    >>> from mobilitylab.viz.threejs import trihedral_view
    >>> type(show(trihedral_view(step_deg=30.0))).__name__
    'HTML'
    """
    from IPython.display import HTML

    return HTML(view_html(scene, height))


def library_html() -> str:
    """The vendored three.js bundle as one inline ``<script>`` (about 560 KB).

    Raises
    ------
    MechanismError
        If the bundle is missing (it is package data in ``mobilitylab/notebook/static/three/``).

    Examples
    --------
    >>> text = library_html()
    >>> text.startswith("<script>") and "MLAB_THREE" in text
    True
    """
    if not LIBRARY.exists():
        raise MechanismError(f"the three.js bundle is missing: {LIBRARY} (see the README.md beside it)")
    code = LIBRARY.read_text(encoding="utf-8")
    if "</script" in code.lower():
        raise MechanismError(f"{LIBRARY} contains '</script' and cannot be inlined")
    return f"<script>{code}</script>"


def load_library() -> Any:
    """Make three.js available to the 3-D views of a Jupyter notebook (run once, in a cell above them).

    On the website the views load the bundle from ``_static/``; the chapters
    tag this cell ``remove-cell`` so the website does not carry the inline
    copy.

    >>> type(load_library()).__name__
    'HTML'
    """
    from IPython.display import HTML

    return HTML(library_html())
