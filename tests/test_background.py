"""Work in the background (endoforce.app.background): the same figures as inline, failures named,
calls returning their value or raising their error, a lost process reported, and the parent's
own files kept."""

import os

import matplotlib.image as mpimg
import numpy as np
import pytest
from matplotlib.figure import Figure

from endoforce.app.background import (
    DrawingError,
    Worker,
    background,
    background_default,
    draw_now,
    job,
)

needs_fork = pytest.mark.skipif(not background_default(), reason="background process: Linux")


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
    with background(processes=processes) as worker:
        paths = worker.draw(_jobs(tmp_path, "bg_"))
        assert worker.background
    assert [p.name for p in paths] == ["bg_1.0.png", "bg_2.0.png", "bg_3.0.png"]
    for a, b in zip(inline, paths, strict=True):
        assert np.array_equal(mpimg.imread(a), mpimg.imread(b))


@needs_fork
def test_batches_sent_while_the_parent_works_are_all_drawn(tmp_path):
    with background() as worker:
        first = worker.draw(_jobs(tmp_path, "a_"))
        second = worker.draw(_jobs(tmp_path, "b_"))
        worker.wait()
        assert all(p.exists() for p in first + second)


@pytest.mark.parametrize("background", [False, True] if background_default() else [False])
def test_a_failing_figure_is_named_and_the_others_are_drawn(tmp_path, background):
    jobs = [job(f"{__name__}:broken_figure", path=tmp_path / "broken.png"),
            *_jobs(tmp_path, "ok_")]
    worker = Worker(background=background)
    worker.draw(jobs)
    with pytest.raises(DrawingError, match=r"broken\.png \(ValueError: no data for this figure\)"):
        worker.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ok_1.0.png", "ok_2.0.png",
                                                         "ok_3.0.png"]


@needs_fork
def test_a_background_process_that_dies_is_reported_not_waited_for(tmp_path):
    with pytest.raises(DrawingError, match="background process ended"):
        with background() as worker:
            worker.draw([job(f"{__name__}:dying_figure", path=tmp_path / "x.png")])


@needs_fork
def test_an_error_of_the_computation_is_the_one_raised(tmp_path):
    (tmp_path / "forces.csv").write_text("r_nm\n0\n")
    with pytest.raises(KeyError, match="stage failed"):
        with background() as worker:
            worker.draw([job(f"{__name__}:broken_figure", path=tmp_path / "broken.png")])
            raise KeyError("stage failed")
    assert (tmp_path / "forces.csv").exists()


def scaled_sum(values, factor):
    return float(sum(values)) * factor


def failing_call(message):
    raise ValueError(message)


@pytest.mark.parametrize("in_background", [False, True] if background_default() else [False])
def test_a_call_returns_its_value_or_raises_its_error(in_background):
    worker = Worker(background=in_background)
    try:
        ok = worker.submit(f"{__name__}:scaled_sum", [1.0, 2.0, 3.5], 2.0)
        bad = worker.submit(f"{__name__}:failing_call", "profile has no axis")
        value, seconds = worker.result(ok)
        assert value == 13.0 and seconds >= 0.0
        with pytest.raises(ValueError, match="profile has no axis"):
            worker.result(bad)
    finally:
        worker.close()


@needs_fork
def test_calls_run_here_once_ngsolve_is_loaded():
    # fork copies no threads: NGSolve's meshing pool from the parent would hang a forked call
    import ngsolve  # noqa: F401

    with background() as worker:
        assert worker.background and not worker.calls_in_background
        key = worker.submit(f"{__name__}:scaled_sum", [1.0], 3.0)
        assert worker.result(key)[0] == 3.0


def _default_in_a_daemon(results):
    results.put(background_default())


@needs_fork
def test_a_daemonic_process_draws_inline():
    # a pool worker may not have children: there the worker draws and calls inline
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    results = ctx.Queue()
    proc = ctx.Process(target=_default_in_a_daemon, args=(results,), daemon=True)
    proc.start()
    assert results.get(timeout=30) is False
    proc.join()


def curve_figure(curve) -> Figure:
    return line_figure(curve(1.0))


@needs_fork
def test_arguments_that_do_not_pickle_are_drawn_here(tmp_path):
    with background() as worker:
        worker.draw([job(f"{__name__}:curve_figure", lambda x: 2 * x,
                         path=tmp_path / "local.png")])
        assert (tmp_path / "local.png").exists()  # drawn at once, not queued


FRESH = """
from endoforce.app.background import Worker
class TwoArgError(Exception):  # pickles, but does not unpickle (its __init__ takes two)
    def __init__(self, a, b):
        super().__init__(f"{a}/{b}")
def unpicklable():
    return lambda: None
def raises_two_arg():
    raise TwoArgError("wall", "diverged")
w = Worker()
assert w.calls_in_background
for target in ("__main__:unpicklable", "__main__:raises_two_arg"):
    key = w.submit(target)
    try:
        w.result(key)
    except RuntimeError as exc:
        print("error:", str(exc).splitlines()[0])
w.close()
"""


@needs_fork
def test_a_call_whose_result_or_error_does_not_pickle_is_reported_not_a_hang():
    # a fresh process: no NGSolve loaded yet, so the call goes to the background
    import subprocess
    import sys

    res = subprocess.run([sys.executable, "-c", FRESH], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    assert "error: the result of __main__:unpicklable does not pickle" in res.stdout
    assert "error: TwoArgError: wall/diverged" in res.stdout  # an error that cannot travel
