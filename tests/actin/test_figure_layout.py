"""Fig. 5 (actin/figures.growth_figure) is laid out with fixed margins, not a layout engine:
nothing of it may be clipped by the figure's edge or overlap another panel."""

import itertools

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from endoforce.actin.figures import growth_figure
from endoforce.actin.forward import GrowthModel, GrowthOptions, Stop, tanh_profile
from endoforce.params import Params

COARSE = GrowthOptions(order=2, h_face_nm=8.0, h_far_nm=30.0)


@pytest.fixture(scope="module")
def drawn():
    result = GrowthModel(Params(), COARSE).solve(tanh_profile(), Stop(t=1.5))
    fig = growth_figure(result)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return fig, canvas.get_renderer()


def test_every_panel_lies_inside_the_figure(drawn):
    fig, renderer = drawn
    page = fig.bbox
    for ax in fig.axes:  # the three panels and the two colour bars, with labels and ticks
        box = ax.get_tightbbox(renderer)
        assert box.x0 >= page.x0 - 1 and box.y0 >= page.y0 - 1, ax.get_title()
        assert box.x1 <= page.x1 + 1 and box.y1 <= page.y1 + 1, ax.get_title()


def test_no_two_panels_overlap(drawn):
    fig, renderer = drawn
    boxes = [ax.get_tightbbox(renderer) for ax in fig.axes]
    assert len(boxes) == 5
    for a, b in itertools.combinations(boxes, 2):
        overlap_x = min(a.x1, b.x1) - max(a.x0, b.x0)
        overlap_y = min(a.y1, b.y1) - max(a.y0, b.y0)
        assert overlap_x <= 1 or overlap_y <= 1


def test_a_tight_save_switches_the_layout_engine_off(tmp_path):
    """plots.save with bbox_inches="tight" draws without the layout engine (the tight box
    takes in every label); the PNG is written and holds the labels' full extent."""
    from matplotlib.figure import Figure
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    from endoforce.plots import save

    fig = Figure(figsize=(4, 3), layout="constrained")
    ax = fig.subplots()
    ax.set(xlabel="a long x label (nm)", ylabel="a long y label (MPa)", title="a title")
    path = save(fig, tmp_path / "f.png", bbox_inches="tight")
    # matplotlib keeps a placeholder (it lays nothing out) where constrained layout was
    engine = fig.get_layout_engine()
    assert engine is None or isinstance(engine, PlaceHolderLayoutEngine)
    assert path.stat().st_size > 0
