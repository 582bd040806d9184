"""The book's figures (mobilitylab.viz.book_figures): drawn, readable, within the column."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402

from mobilitylab.viz import book_figures as bf  # noqa: E402


def test_every_book_figure_has_a_function():
    assert list(bf.FIGURES) == [f"4.{k}" for k in range(1, 13)]


@pytest.mark.parametrize("number", list(bf.FIGURES))
def test_figure_is_readable(number):
    fig = bf.FIGURES[number]()
    assert fig.get_figwidth() <= bf.FIGURE_WIDTH
    assert bf.smallest_font(fig) >= bf.MIN_FONT_PT, f"Fig. {number}: a label below {bf.MIN_FONT_PT} pt"
    texts = [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text")) if t.get_text().strip()]
    assert texts, f"Fig. {number} has no labels"
    from mobilitylab.viz.renderer import figure_bytes

    assert b"<svg" in figure_bytes(fig, "svg")


def test_fig_4_12_labels_the_text_symbols():
    fig = bf.fig_4_12()
    texts = {t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text"))}
    for symbol in ["Q", "Q′", "$\\mathbf{t}_1$", "$\\mathbf{t}_2$", "$O_1$", "$O_4$", "$Q_5$"]:
        assert symbol in texts


def test_smallest_font_sees_small_text():
    from matplotlib.figure import Figure

    fig = Figure()
    fig.text(0.1, 0.1, "tiny", fontsize=6)
    assert bf.smallest_font(fig) == 6
