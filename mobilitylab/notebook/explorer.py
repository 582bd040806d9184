"""Slider explorers that keep working on the static website.

A plot drawn by a Python callback (``ipywidgets.interact``) freezes on a static
web page: there is no kernel to run the callback.  :func:`frame_explorer`
therefore renders *every* combination of parameter values in advance into PNG
frames, stacks them in nested :class:`ipywidgets.Stack` widgets (one nesting
level per parameter) and links one control per parameter to the
``selected_index`` of the stacks of its level with :func:`ipywidgets.jslink`.
The links run in the browser, so the explorer moves with no kernel on the
website and, through the very same links, live in Jupyter.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import matplotlib.pyplot as plt
>>> def render(a, b):
...     fig, ax = plt.subplots(figsize=(2, 1.5))
...     ax.plot([0, 1], [0, a * b])
...     return fig
>>> w = frame_explorer(render, {"a": ("a", [1, 2, 3, 4]), "b": ("sign", [-1, 1])})
>>> len(frames(w))
8
>>> [type(c).__name__ for c in controls(w)]
['IntSlider', 'ToggleButtons']
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import ipywidgets as widgets

from mobilitylab.viz.renderer import close_figure, figure_bytes

__all__ = ["frame_explorer", "render_timed", "frames", "controls"]

#: Parameters with at most this many values get toggle buttons instead of a
#: slider, unless the values are numbers and there are more than three of them.
_MAX_TOGGLES = 6


def render_timed(
    render: Callable[..., Any],
    frame_format: str = "png",
    dpi: int = 80,
    **values: Any,
) -> tuple[Any, float]:
    """Render one frame and measure what a live (kernel) update would cost.

    Parameters
    ----------
    render : callable
        ``render(**values)`` returns a :class:`matplotlib.figure.Figure`.
    frame_format : str, optional
        Image format, as in :func:`frame_explorer`.
    dpi : int, optional
        Resolution, as in :func:`frame_explorer`.
    **values
        One value per parameter of ``render``.

    Returns
    -------
    figure : matplotlib.figure.Figure
        The rendered figure, still open (the caller closes it).
    seconds : float
        Wall-clock time of rendering plus encoding the frame.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> fig, seconds = render_timed(lambda x: plt.figure(figsize=(1, 1)), x=1)
    >>> seconds > 0
    True
    >>> plt.close(fig)
    """
    start = time.perf_counter()
    figure = render(**values)
    figure_bytes(figure, frame_format, dpi)
    return figure, time.perf_counter() - start


def _format_value(value: Any) -> str:
    """Readout text of one parameter value (floats without trailing noise)."""
    if isinstance(value, float) or type(value).__name__.startswith("float"):
        return f"{float(value):.6g}"
    return str(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) or type(value).__module__ == "numpy"


def _make_control(label: str, values: Sequence[Any]) -> tuple[widgets.Widget, widgets.Widget, str]:
    """Control for one parameter: (widget linked to the stacks, box to display, trait name)."""
    texts = [_format_value(v) for v in values]
    numeric = all(_is_number(v) and not isinstance(v, bool) for v in values)
    if numeric and len(values) > 3:
        slider = widgets.IntSlider(
            value=0,
            min=0,
            max=len(values) - 1,
            step=1,
            description=label,
            readout=False,
            continuous_update=True,
            style={"description_width": "initial"},
            layout=widgets.Layout(width="22em"),
        )
        # One label per value, shown by a Stack driven by the slider: the readout
        # shows the real parameter value, not the frame index, with no kernel.
        readout = widgets.Stack(
            [widgets.Label(value=t) for t in texts],
            selected_index=0,
            layout=widgets.Layout(min_width="5em"),
        )
        readout.add_class("mobilitylab-readout")
        box = widgets.HBox([slider, readout])
        box.explorer_links = [widgets.jslink((slider, "value"), (readout, "selected_index"))]
        return slider, box, "value"
    if len(values) <= _MAX_TOGGLES:
        control = widgets.ToggleButtons(
            options=[(t, i) for i, t in enumerate(texts)],
            index=0,
            description=label,
            style={"description_width": "initial", "button_width": "auto"},
        )
    else:
        control = widgets.Dropdown(
            options=[(t, i) for i, t in enumerate(texts)],
            index=0,
            description=label,
            style={"description_width": "initial"},
        )
    return control, control, "index"


def frame_explorer(
    render: Callable[..., Any],
    parameters: Mapping[str, tuple[str, Sequence[Any]]],
    *,
    frame_format: str = "png",
    dpi: int = 80,
) -> widgets.Widget:
    """Precompute frames for all parameter combinations and link controls to them.

    Parameters
    ----------
    render : callable
        ``render(**values)`` returns a :class:`matplotlib.figure.Figure` for one
        combination of parameter values.  The explorer encodes and then closes
        every figure it gets.
    parameters : mapping
        Ordered ``name -> (label, values)``: ``name`` is the keyword passed to
        ``render``, ``label`` the text shown next to the control and ``values``
        a non-empty sequence, e.g.
        ``{"phi1": ("φ1 [deg]", np.arange(-210, 31, 10)), "branch": ("branch", [1, 2])}``.
        Numbers with more than three values get an :class:`ipywidgets.IntSlider`
        (its readout shows the real value), other parameters with at most six
        values get :class:`ipywidgets.ToggleButtons`, the rest a
        :class:`ipywidgets.Dropdown`.
    frame_format : str, optional
        Image format of the frames, ``"png"`` by default.
    dpi : int, optional
        Resolution of the frames, 80 by default.

    Returns
    -------
    ipywidgets.Widget
        A :class:`ipywidgets.VBox` holding the controls (one per parameter, in
        the order of ``parameters``) above the nested stacks of frames.  All
        links are client-side (:func:`ipywidgets.jslink`), so the explorer also
        works on the static website.  The attributes ``explorer_controls``,
        ``explorer_frames`` and ``explorer_links`` give the controls, the
        :class:`ipywidgets.Image` frames (in :func:`itertools.product` order)
        and the :class:`ipywidgets.Link` widgets.

    Raises
    ------
    ValueError
        If ``parameters`` is empty or a parameter has no values.

    Notes
    -----
    The number of frames is the product of the numbers of values, and every
    frame is rendered once, when this function is called.  Keep it in the low
    hundreds: every frame is embedded in the web page.
    """
    names = list(parameters)
    value_lists = _value_lists(parameters)
    frame_widgets = _render_frames(render, names, value_lists, frame_format, dpi)
    top, level_stacks = _nest_stacks(frame_widgets, [len(values) for values in value_lists])
    control_widgets, boxes, links = [], [], []
    for level, name in enumerate(names):
        control, box, level_links = _link_control(parameters[name][0], value_lists[level], level_stacks[level])
        control_widgets.append(control)
        boxes.append(box)
        links.extend(level_links)
    explorer = widgets.VBox([*boxes, top])
    explorer.add_class("mobilitylab-explorer")
    explorer.explorer_controls = control_widgets
    explorer.explorer_frames = frame_widgets
    explorer.explorer_links = links
    return explorer


def _value_lists(parameters: Mapping[str, tuple[str, Sequence[Any]]]) -> list[list[Any]]:
    """The values of every parameter, in order; a one-line error for no parameter or no values."""
    if not parameters:
        raise ValueError("frame_explorer needs at least one parameter")
    value_lists = []
    for name, (_, values) in parameters.items():
        values = list(values)
        if not values:
            raise ValueError(f"parameter {name!r} has no values")
        value_lists.append(values)
    return value_lists


def _render_frames(render: Callable[..., Any], names: list[str], value_lists: list[list[Any]],
                   frame_format: str, dpi: int) -> list[widgets.Image]:
    """Render, encode and close one figure per combination of values (in :func:`itertools.product` order)."""
    frame_widgets = []
    for combination in itertools.product(*value_lists):
        figure = render(**dict(zip(names, combination)))
        try:
            data = figure_bytes(figure, frame_format, dpi)
        finally:
            close_figure(figure)
        frame_widgets.append(widgets.Image(value=data, format=frame_format))
    return frame_widgets


def _nest_stacks(frame_widgets: list[widgets.Image],
                 sizes: list[int]) -> tuple[widgets.Stack, list[list[widgets.Stack]]]:
    """Nest the frames bottom-up in stacks, one level per parameter: the top stack and every level's stacks.

    ``level_stacks[level]`` is in creation order, which is product order.
    """
    level_stacks: list[list[widgets.Stack]] = [[] for _ in sizes]
    children: list[widgets.Widget] = list(frame_widgets)
    for level in reversed(range(len(sizes))):
        grouped = []
        for start in range(0, len(children), sizes[level]):
            stack = widgets.Stack(children[start : start + sizes[level]], selected_index=0)
            level_stacks[level].append(stack)
            grouped.append(stack)
        children = grouped
    (top,) = children
    return top, level_stacks


def _link_control(label: str, values: list[Any],
                  stacks: list[widgets.Stack]) -> tuple[widgets.Widget, widgets.Widget, list[Any]]:
    """One parameter's control, the box showing it, and its client-side links to its level's stacks."""
    control, box, trait = _make_control(label, values)
    links = list(getattr(box, "explorer_links", []))
    links += [widgets.jslink((control, trait), (stack, "selected_index")) for stack in stacks]
    return control, box, links


def frames(explorer: widgets.Widget) -> list[widgets.Image]:
    """Frames of an explorer made by :func:`frame_explorer`, in product order."""
    return list(explorer.explorer_frames)


def controls(explorer: widgets.Widget) -> list[widgets.Widget]:
    """Controls of an explorer made by :func:`frame_explorer`, one per parameter."""
    return list(explorer.explorer_controls)
