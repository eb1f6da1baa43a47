"""Figures drawn in the background (endoforce.drawing): the same files as inline, failures named,
a lost drawing process reported, and the parent's own files kept."""

import os

import matplotlib.image as mpimg
import numpy as np
import pytest
from matplotlib.figure import Figure

from endoforce.drawing import Drawer, DrawingError, background_default, draw_now, drawing, job

needs_fork = pytest.mark.skipif(not background_default(), reason="background drawing: Linux")


def line_figure(slope: float) -> Figure:
    fig = Figure(figsize=(2, 2))
    ax = fig.subplots()
    x = np.linspace(0, 1, 20)
    ax.plot(x, slope * x)
    ax.set_title(f"slope {slope}")
    return fig


def broken_figure() -> Figure:
    raise ValueError("no data for this figure")


def dying_figure() -> Figure:
    os._exit(3)


def _jobs(folder, prefix):
    return [job(f"{__name__}:line_figure", s, path=folder / f"{prefix}{s}.png")
            for s in (1.0, 2.0, 3.0)]


@needs_fork
@pytest.mark.parametrize("processes", [1, 2])
def test_background_figures_are_the_inline_ones(tmp_path, processes):
    inline = draw_now(_jobs(tmp_path, "inline_"))
    with drawing(processes=processes) as drawer:
        paths = drawer.draw(_jobs(tmp_path, "bg_"))
        assert drawer.background
    assert [p.name for p in paths] == ["bg_1.0.png", "bg_2.0.png", "bg_3.0.png"]
    for a, b in zip(inline, paths, strict=True):
        assert np.array_equal(mpimg.imread(a), mpimg.imread(b))


@needs_fork
def test_batches_sent_while_the_parent_works_are_all_drawn(tmp_path):
    with drawing() as drawer:
        first = drawer.draw(_jobs(tmp_path, "a_"))
        second = drawer.draw(_jobs(tmp_path, "b_"))
        drawer.wait()
        assert all(p.exists() for p in first + second)


@pytest.mark.parametrize("background", [False, True] if background_default() else [False])
def test_a_failing_figure_is_named_and_the_others_are_drawn(tmp_path, background):
    jobs = [job(f"{__name__}:broken_figure", path=tmp_path / "broken.png"),
            *_jobs(tmp_path, "ok_")]
    drawer = Drawer(background=background)
    drawer.draw(jobs)
    with pytest.raises(DrawingError, match=r"broken\.png \(ValueError: no data for this figure\)"):
        drawer.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ok_1.0.png", "ok_2.0.png",
                                                         "ok_3.0.png"]


@needs_fork
def test_a_drawing_process_that_dies_is_reported_not_waited_for(tmp_path):
    with pytest.raises(DrawingError, match="drawing process ended"):
        with drawing() as drawer:
            drawer.draw([job(f"{__name__}:dying_figure", path=tmp_path / "x.png")])


@needs_fork
def test_an_error_of_the_computation_is_the_one_raised(tmp_path):
    (tmp_path / "forces.csv").write_text("r_nm\n0\n")
    with pytest.raises(KeyError, match="stage failed"):
        with drawing() as drawer:
            drawer.draw([job(f"{__name__}:broken_figure", path=tmp_path / "broken.png")])
            raise KeyError("stage failed")
    assert (tmp_path / "forces.csv").exists()
