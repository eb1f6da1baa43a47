"""Figures drawn in the background while the computation goes on (docs/architecture.md).

A figure is a :class:`Job`: the name of a module-level function that builds a matplotlib Figure
from results already computed, its arguments, and the path it is saved to. A :class:`Drawer`
either draws its jobs at once (inline) or hands them to a drawing process, forked when the
drawer is made, which imports matplotlib while the parent computes and then draws each batch of
jobs as it arrives: the figures of the forces stage and of the linear fit cost the user nothing
on two cores, and the last figures of a run are drawn by two processes side by side
(benchmarks/RESULTS.md, issue 11).

The drawing process is forked from the parent before any solve (no NGSolve TaskManager thread
exists then) and only on Linux; elsewhere, and with ``background=False``, jobs are drawn inline.
Jobs travel pickled through a ``multiprocessing`` queue (the results are small: ~0.2 MB for a
run). :meth:`Drawer.wait` waits for every batch sent and raises :class:`DrawingError` naming
each figure that failed, with its traceback; the files of the computation are written by the
parent and stay on disk either way.
"""

from __future__ import annotations

import contextlib
import importlib
import multiprocessing
import queue
import sys
import traceback
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


class DrawingError(RuntimeError):
    """One or more figures could not be drawn (the message names them)."""


@dataclass(frozen=True)
class Job:
    """One figure: ``figure`` ("module:function") called with ``args`` returns the Figure,
    saved to ``path`` by :func:`endoforce.plots.save` with ``save_kwargs``."""

    figure: str
    args: tuple[Any, ...]
    path: Path
    save_kwargs: dict[str, Any] = field(default_factory=dict)


def job(figure: str, *args: Any, path: str | Path, **save_kwargs: Any) -> Job:
    """A :class:`Job` drawing ``figure(*args)`` into ``path``."""
    return Job(figure, args, Path(path), save_kwargs)


def background_default() -> bool:
    """True where figures are drawn by a forked process by default: Linux."""
    return sys.platform.startswith("linux")


def _build(figure: str) -> Any:
    module, name = figure.split(":")
    return getattr(importlib.import_module(module), name)


def draw_jobs(jobs: Sequence[Job]) -> list[tuple[str, str]]:
    """Draw and save ``jobs`` in this process; the failures as ('file (error)', traceback)."""
    from endoforce.plots import save

    failures = []
    for j in jobs:
        try:
            save(_build(j.figure)(*j.args), j.path, **j.save_kwargs)
        except Exception as exc:  # noqa: BLE001 - reported by name, with its traceback
            failures.append((f"{j.path.name} ({type(exc).__name__}: {exc})",
                             traceback.format_exc()))
    return failures


def _draw_share(jobs: Sequence[Job], results: Any) -> None:
    results.put(draw_jobs(jobs))


def _result(results: Any, process: Any, what: str) -> list[tuple[str, str]]:
    """The next failures list from ``results``; one failure if ``process`` ended first."""
    while True:
        try:
            return results.get(timeout=0.2)
        except queue.Empty:
            if not process.is_alive() and results.empty():
                return [(f"{what} (the drawing process ended with exit code "
                         f"{process.exitcode} before it reported)", "")]


def _serve(batches: Any, results: Any) -> None:
    """The drawing process: import matplotlib at once, then draw each batch of jobs as it
    comes, a batch of ``processes`` > 1 in that many processes (forks of this one, matplotlib
    already imported); None ends it."""
    import matplotlib.backends.backend_agg  # noqa: F401 - imported while the parent computes

    import endoforce.plots  # noqa: F401

    ctx = multiprocessing.get_context("fork")
    while (batch := batches.get()) is not None:
        jobs, processes = batch
        n = max(1, min(processes, len(jobs)))
        shares = [jobs[k * len(jobs) // n:(k + 1) * len(jobs) // n] for k in range(n)]
        sub_results = ctx.Queue()
        helpers = [ctx.Process(target=_draw_share, args=(share, sub_results))
                   for share in shares[1:]]
        for helper in helpers:
            helper.start()
        failures = draw_jobs(shares[0])
        for helper, share in zip(helpers, shares[1:], strict=True):
            failures += _result(sub_results, helper, ", ".join(j.path.name for j in share))
        for helper in helpers:
            helper.join()
        results.put(failures)


@dataclass
class Drawer:
    """Draws figure jobs inline, or in a background drawing process (module docstring).

    background : use a drawing process (default: :func:`background_default`).
    processes : processes per batch in the background: 1 while the parent goes on computing,
        2 when it only waits for the figures. Change it between batches as needed.
    """

    background: bool = field(default_factory=background_default)
    processes: int = 1
    _server: Any = field(default=None, repr=False)
    _queues: Any = field(default=None, repr=False)
    _pending: int = field(default=0, repr=False)
    _failures: list[tuple[str, str]] = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        if self.background:
            ctx = multiprocessing.get_context("fork")
            self._queues = (ctx.Queue(), ctx.Queue())
            # not a daemon: it forks helpers; drawing() always closes it
            self._server = ctx.Process(target=_serve, args=self._queues,
                                       name="endoforce-drawing")
            self._server.start()

    def draw(self, jobs: Sequence[Job]) -> list[Path]:
        """Draw ``jobs`` and return the paths they write. In the background the call returns
        at once and the files appear later: call :meth:`wait` before reading them."""
        jobs = list(jobs)
        if jobs and self._server is None:
            self._failures += draw_jobs(jobs)
        elif jobs:
            self._queues[0].put((jobs, self.processes))
            self._pending += 1
        return [j.path for j in jobs]

    def wait(self) -> None:
        """Wait for every batch sent; raise :class:`DrawingError` if any figure failed."""
        while self._pending:
            self._failures += _result(self._queues[1], self._server, "figures")
            self._pending -= 1
        failures, self._failures = self._failures, []
        if failures:
            raise DrawingError("could not draw " + "; ".join(f for f, _ in failures) + "\n\n"
                               + "\n".join(tb for _, tb in failures if tb))

    def close(self) -> None:
        """Wait for the figures, then end the drawing process; raises as :meth:`wait`."""
        try:
            self.wait()
        finally:
            if self._server is not None:
                self._queues[0].put(None)
                self._server.join()
                self._server = None


def draw_now(jobs: Sequence[Job], drawer: Drawer | None = None) -> list[Path]:
    """Draw ``jobs`` with ``drawer``, or inline and checked at once when it is None."""
    if drawer is not None:
        return drawer.draw(jobs)
    inline = Drawer(background=False)
    paths = inline.draw(jobs)
    inline.wait()
    return paths


@contextlib.contextmanager
def drawing(enabled: bool = True, *, processes: int = 1) -> Iterator[Drawer | None]:
    """A background :class:`Drawer` (None when not ``enabled``), closed on leaving: a
    :class:`DrawingError` is raised then, unless the block itself raised (its error is the one
    that propagates)."""
    if not enabled:
        yield None
        return
    drawer = Drawer(processes=processes)
    try:
        yield drawer
    except BaseException:
        with contextlib.suppress(DrawingError):
            drawer.close()
        raise
    drawer.close()
