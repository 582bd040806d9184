"""Tests of mobilitylab.notebook.explorer (the slider explorer that works on the static site)."""

from __future__ import annotations

import itertools

import ipywidgets as widgets
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from ipywidgets.widgets.widget_link import Link  # noqa: E402

from mobilitylab.notebook import explorer  # noqa: E402
from mobilitylab.notebook.animation import animation_html  # noqa: E402
from mobilitylab.notebook.explorer import controls, frame_explorer, frames, render_timed  # noqa: E402
from mobilitylab.notebook.guard import running_under_test  # noqa: E402


def _render(calls):
    def render(**values):
        calls.append(values)
        fig, ax = plt.subplots(figsize=(1.5, 1))
        ax.set_title(repr(sorted(values.items())))
        return fig

    return render


def _links(w):
    """The explorer's jslink widgets, as (source widget, trait, target widget, trait)."""
    out = []
    for link in w.explorer_links:
        assert type(link) is Link, "client-side, two-way jslink"
        (s, st), (t, tt) = link.source, link.target
        out.append((s, st, t, tt))
    return out


def _all_stacks(w, depth=0, out=None):
    out = {} if out is None else out
    if isinstance(w, widgets.Stack):
        out.setdefault(depth, []).append(w)
        for c in w.children:
            _all_stacks(c, depth + 1, out)
    elif isinstance(w, widgets.Box):
        for c in w.children:
            _all_stacks(c, depth, out)
    return out


PARAMS = {
    "phi": ("φ1 [deg]", np.arange(-210, 31, 30)),  # 9 values: slider
    "branch": ("branch", [1, 2]),  # toggle buttons
}


def test_one_frame_per_combination_in_product_order():
    calls = []
    w = frame_explorer(_render(calls), PARAMS)
    assert len(frames(w)) == 9 * 2 == len(calls)
    expected = [dict(zip(PARAMS, combo)) for combo in itertools.product(*(v for _, v in PARAMS.values()))]
    assert calls == expected
    assert all(isinstance(f, widgets.Image) and f.format == "png" for f in frames(w))
    assert all(bytes(f.value).startswith(b"\x89PNG") for f in frames(w))
    assert plt.get_fignums() == [], "the explorer closes every figure it renders"


def test_controls_and_nested_stacks_are_linked_client_side():
    w = frame_explorer(_render([]), PARAMS)
    slider, toggle = controls(w)
    assert isinstance(slider, widgets.IntSlider) and not slider.readout
    assert (slider.min, slider.max, slider.value) == (0, 8, 0)
    assert isinstance(toggle, widgets.ToggleButtons) and toggle.index == 0
    stacks = _all_stacks(w.children[-1])  # the frames (readouts are stacks too)
    assert [len(stacks[d]) for d in sorted(stacks)] == [1, 9]
    assert all(len(s.children) == 9 for s in stacks[0])
    assert all(len(s.children) == 2 for s in stacks[1])
    links = _links(w)
    for stack in stacks[0]:
        assert (slider, "value", stack, "selected_index") in links
    for stack in stacks[1]:
        assert (toggle, "index", stack, "selected_index") in links
    # leaves of the nested stacks are exactly the frames, in product order
    leaves = [leaf for s in stacks[1] for leaf in s.children]
    assert leaves == frames(w)


def test_slider_readout_shows_real_values():
    w = frame_explorer(_render([]), PARAMS)
    slider = controls(w)[0]
    readouts = [
        t for (s, st, t, tt) in _links(w) if s is slider and isinstance(t, widgets.Stack) and t.has_trait("children")
        and all(isinstance(c, widgets.Label) for c in t.children)
    ]
    assert len(readouts) == 1
    assert [c.value for c in readouts[0].children] == [str(v) for v in PARAMS["phi"][1]]


def test_float_values_are_formatted_and_many_labels_give_a_dropdown():
    w = frame_explorer(
        _render([]),
        {"t": ("t", np.linspace(0, 1, 4)), "shape": ("shape", list("abcdefg"))},
    )
    slider, dropdown = controls(w)
    assert isinstance(dropdown, widgets.Dropdown)
    assert [label for label, _ in dropdown.options] == list("abcdefg")
    readout = [t for (s, _, t, _) in _links(w) if s is slider and all(isinstance(c, widgets.Label) for c in t.children)]
    assert [c.value for c in readout[0].children] == ["0", "0.333333", "0.666667", "1"]


def test_single_parameter_and_errors():
    w = frame_explorer(_render([]), {"k": ("k", [0, 1, 2, 3])})
    assert len(frames(w)) == 4 and len(controls(w)) == 1
    with pytest.raises(ValueError):
        frame_explorer(_render([]), {})
    with pytest.raises(ValueError):
        frame_explorer(_render([]), {"k": ("k", [])})


def test_render_timed_and_guard(monkeypatch):
    fig, seconds = render_timed(_render([]), a=1)
    assert seconds > 0
    plt.close(fig)
    assert running_under_test()
    monkeypatch.setenv("MOBILITYLAB_NO_LIVE", "1")
    assert running_under_test()


def test_animation_html_has_no_cdn_link():
    from matplotlib.animation import FuncAnimation

    fig, ax = plt.subplots(figsize=(1, 1))
    html = animation_html(FuncAnimation(fig, lambda k: [], frames=3)).data
    plt.close(fig)
    assert "http" not in html.split("<script")[0]
    assert "anim-slider" in html and "fa-play" in html


def test_public_names():
    assert set(explorer.__all__) >= {"frame_explorer", "render_timed", "frames", "controls"}
    assert all(hasattr(explorer, name) for name in explorer.__all__)
