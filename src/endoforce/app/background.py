"""Work done beside the computation: figures and independent stages (docs/architecture.md).

A figure is a :class:`Job`: the name of a module-level function that builds a matplotlib Figure
from results already computed, its arguments, and the path it is saved to; a *call* is the name
of a module-level function and its arguments (e.g. the paper's linear-strain fit, which no other
stage waits for). A :class:`Worker` either does its work at once (inline) or hands it to a
background process, forked when the worker is made, which imports matplotlib while the parent
computes and then draws each batch of jobs and runs each call as it arrives: the figures of the
forces stage, the linear fit and its figures cost the user nothing on two cores, and a batch
drawn while the parent only waits can be split over two processes (``Worker.processes``;
benchmarks/RESULTS.md, issue 11).

The background process is forked only on Linux; elsewhere, and with ``background=False``,
everything is done inline. Calls go to it only if the parent had not loaded NGSolve when the
worker was made (``endoforce run`` makes it first): fork copies no threads, and NGSolve's
meshing (OpenCASCADE's thread pool) started in the parent would wait for them forever in the
child; a later worker in the same session runs its calls inline and only draws in the
background (matplotlib keeps no threads). Jobs, calls and their results are pickled
where they are made and travel through ``multiprocessing`` queues (the results of a run are
~0.2 MB); work whose arguments do not pickle is done inline, a result that does not pickle is
the call's error. :meth:`Worker.wait` waits
for every batch of figures and raises :class:`DrawingError` naming each figure that failed, with
its traceback; :meth:`Worker.result` returns a call's value or raises its error. The files of the
computation are written by the parent and stay on disk either way.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import importlib
import multiprocessing
import pickle
import queue
import sys
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: The worker of the enclosing :func:`background` block, which :func:`draw_now` uses.
_active: contextvars.ContextVar[Worker | None] = contextvars.ContextVar("endoforce_worker",
                                                                         default=None)


class DrawingError(RuntimeError):
    """One or more figures could not be drawn (the message names them)."""


@dataclass(frozen=True)
class Job:
    """One figure: ``figure`` ("module:function") called with ``args`` returns the Figure,
    saved to ``path`` by :func:`endoforce.app.plots.save` with ``save_kwargs``."""

    figure: str
    args: tuple[Any, ...]
    path: Path
    save_kwargs: dict[str, Any] = field(default_factory=dict)


def job(figure: str, *args: Any, path: str | Path, **save_kwargs: Any) -> Job:
    """A :class:`Job` drawing ``figure(*args)`` into ``path``."""
    return Job(figure, args, Path(path), save_kwargs)


def background_default() -> bool:
    """True where work goes to a forked background process by default: Linux, outside a
    daemonic process (e.g. a worker of a process pool, which may not have children)."""
    return sys.platform.startswith("linux") and not multiprocessing.current_process().daemon


def _build(figure: str) -> Any:
    module, name = figure.split(":")
    return getattr(importlib.import_module(module), name)


def draw_jobs(jobs: Sequence[Job]) -> list[tuple[str, str]]:
    """Draw and save ``jobs`` in this process; the failures as ('file (error)', traceback)."""
    from endoforce.app.plots import save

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


def _get(results: Any, process: Any, lost: Any) -> Any:
    """The next item of ``results``; ``lost`` if ``process`` ended before sending it."""
    while True:
        try:
            return results.get(timeout=0.2)
        except queue.Empty:
            if not process.is_alive() and results.empty():
                return lost


def _ended(what: str, process: Any) -> str:
    return (f"{what} (the background process ended with exit code {process.exitcode} before "
            f"it reported)")


def _draw_batch(ctx: Any, jobs: list[Job], processes: int) -> list[tuple[str, str]]:
    """Draw ``jobs`` here and in ``processes`` - 1 forks of this process, contiguous shares."""
    n = max(1, min(processes, len(jobs)))
    shares = [jobs[k * len(jobs) // n:(k + 1) * len(jobs) // n] for k in range(n)]
    sub_results = ctx.Queue()
    helpers = [ctx.Process(target=_draw_share, args=(share, sub_results))
               for share in shares[1:]]
    for helper in helpers:
        helper.start()
    failures = draw_jobs(shares[0])
    for helper, share in zip(helpers, shares[1:], strict=True):
        names = ", ".join(j.path.name for j in share)
        failures += _get(sub_results, helper, [(_ended(names, helper), "")])
    for helper in helpers:
        helper.join()
    return failures


def _call(target: str, args: tuple[Any, ...]) -> tuple[str, Any, float]:
    """("ok", value, seconds) or ("error", the exception, seconds)."""
    start = time.perf_counter()
    try:
        return "ok", _build(target)(*args), time.perf_counter() - start
    except Exception as exc:  # noqa: BLE001 - raised by Worker.result
        return "error", exc, time.perf_counter() - start


def _call_reply(key: int, target: str, reply: tuple[str, Any, float]) -> bytes:
    """The pickled reply of a call, made here so that nothing that does not pickle reaches
    the queue (its feeder thread would drop it, and the parent would wait forever): an error
    whose exception does not survive pickling travels as its text, a value that does not
    pickle as an error."""
    status, value, elapsed = reply
    try:
        payload = pickle.dumps((key, reply))
        if status == "error":  # an exception must also unpickle in the parent
            pickle.loads(payload)
        return payload
    except Exception as exc:  # noqa: BLE001 - reported to the parent instead
        text = (f"{type(value).__name__}: {value}\n" + "".join(traceback.format_exception(value))
                if status == "error" else f"the result of {target} does not pickle: {exc}")
        return pickle.dumps((key, ("error", text, elapsed)))


def _serve(inbox: Any, outbox: Any) -> None:
    """The background process: import matplotlib at once, then do each message as it comes:
    ("draw", id, jobs, processes) or ("call", id, target, args); None ends it."""
    import matplotlib.backends.backend_agg  # noqa: F401 - imported while the parent computes

    import endoforce.app.plots

    endoforce.app.plots.warm_up()
    _active.set(None)  # the parent's worker is not this process's: its calls draw here
    ctx = multiprocessing.get_context("fork")
    while (message := inbox.get()) is not None:
        kind, key, *rest = pickle.loads(message)
        if kind == "draw":  # failures are strings: they pickle
            outbox.put(pickle.dumps((key, _draw_batch(ctx, *rest))))
        else:
            outbox.put(_call_reply(key, rest[0], _call(*rest)))


@dataclass
class Worker:
    """Draws figure jobs and runs calls inline, or in a background process (module docstring).

    background : use a background process (default: :func:`background_default`).
    processes : processes per batch of figures in the background: 1 while the parent goes on
        computing, 2 when it only waits for them. Change it between batches as needed.
    """

    background: bool = field(default_factory=background_default)
    processes: int = 1
    _server: Any = field(default=None, repr=False)
    _queues: Any = field(default=None, repr=False)
    _next: int = field(default=0, repr=False)
    _batches: set[int] = field(default_factory=set, repr=False)
    _done: dict[int, Any] = field(default_factory=dict, repr=False)
    _failures: list[tuple[str, str]] = field(default_factory=list, repr=False)
    _calls_here: bool = field(default=True, repr=False)

    def __post_init__(self) -> None:
        if self.background:
            self._calls_here = any(m in sys.modules for m in ("netgen", "ngsolve"))
            ctx = multiprocessing.get_context("fork")
            self._queues = (ctx.Queue(), ctx.Queue())
            # not a daemon: it forks helpers; background() always closes it
            self._server = ctx.Process(target=_serve, args=self._queues,
                                       name="endoforce-background")
            self._server.start()

    @property
    def calls_in_background(self) -> bool:
        """True if :meth:`submit` hands calls to the background process."""
        return self._server is not None and not self._calls_here

    def _send(self, *message: Any) -> int | None:
        """Queue ``message`` for the background process; None if it does not pickle (then
        the caller does the work here)."""
        key = self._next
        try:  # pickled here, so that an argument that does not pickle is seen at once
            payload = pickle.dumps((message[0], key, *message[1:]))
        except Exception:  # noqa: BLE001 - done inline instead
            return None
        self._next += 1
        self._queues[0].put(payload)
        return key

    def _receive(self, key: int) -> Any:
        """Results as they come until ``key``'s."""
        while key not in self._done:
            got = _get(self._queues[1], self._server, None)
            if got is None:
                return None
            done_key, reply = pickle.loads(got)
            self._done[done_key] = reply
        return self._done.pop(key)

    def draw(self, jobs: Sequence[Job]) -> list[Path]:
        """Draw ``jobs`` and return the paths they write. In the background the call returns
        at once and the files appear later: call :meth:`wait` before reading them."""
        jobs = list(jobs)
        key = self._send("draw", jobs, self.processes) if jobs and self._server else None
        if key is not None:
            self._batches.add(key)
        elif jobs:
            self._failures += draw_jobs(jobs)
        return [j.path for j in jobs]

    def submit(self, target: str, *args: Any) -> int:
        """Run ``target`` ("module:function") on ``args``; a key for :meth:`result`. Inline
        (also where NGSolve was loaded before the worker: module docstring) it runs now, its
        error raised by :meth:`result`."""
        key = None if self._server is None or self._calls_here else self._send(
            "call", target, args)
        if key is None:
            key = self._next
            self._next += 1
            self._done[key] = _call(target, args)
        return key

    def result(self, key: int) -> tuple[Any, float]:
        """(value, seconds it took) of the call ``key``, waiting for it; raises its error."""
        got = self._done.pop(key) if key in self._done else self._receive(key)
        if got is None:
            raise RuntimeError(_ended("a background call", self._server))
        status, value, elapsed = got
        if status == "error":
            raise value if isinstance(value, BaseException) else RuntimeError(value)
        return value, elapsed

    def wait(self) -> None:
        """Wait for every batch of figures; raise :class:`DrawingError` if any failed."""
        for key in sorted(self._batches):
            got = self._receive(key)
            self._failures += got if got is not None else [(_ended("figures", self._server),
                                                            "")]
        self._batches.clear()
        failures, self._failures = self._failures, []
        if failures:
            raise DrawingError("could not draw " + "; ".join(f for f, _ in failures) + "\n\n"
                               + "\n".join(tb for _, tb in failures if tb))

    def close(self) -> None:
        """Wait for the figures, then end the background process; raises as :meth:`wait`."""
        try:
            self.wait()
        finally:
            if self._server is not None:
                self._queues[0].put(None)
                self._server.join()
                self._server = None


def draw_now(jobs: Sequence[Job], worker: Worker | None = None) -> list[Path]:
    """Draw ``jobs`` with ``worker``, else with the worker of the enclosing :func:`background`
    block, else inline and checked at once."""
    worker = worker or _active.get()
    if worker is not None:
        return worker.draw(jobs)
    inline = Worker(background=False)
    paths = inline.draw(jobs)
    inline.wait()
    return paths


@contextlib.contextmanager
def background(enabled: bool = True, *, processes: int = 1) -> Iterator[Worker | None]:
    """A background :class:`Worker` (None when not ``enabled``), active for :func:`draw_now`
    in the block and closed on leaving: a :class:`DrawingError` is raised then, unless the
    block itself raised (its error is the one that propagates). Inside an enclosing block the
    worker is that block's (made earlier, it is already warm)."""
    outer = _active.get()
    if not enabled or outer is not None:
        yield outer if enabled else None
        return
    worker = Worker(processes=processes)
    token = _active.set(worker)
    try:
        yield worker
    except BaseException:
        with contextlib.suppress(DrawingError):
            worker.close()
        raise
    finally:
        _active.reset(token)
    worker.close()


def figures_beside(processes: int = 1) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorate a stage function that takes ``out_dir`` and ``figures`` keywords: given an
    ``out_dir`` and figures, it runs inside :func:`background`, so the background process is
    made before the stage imports its solver and imports matplotlib while the stage computes;
    its figures are then drawn by ``processes`` processes."""
    def decorate(fn: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(fn)
        def stage(*args: Any, **kwargs: Any) -> Any:
            enabled = kwargs.get("out_dir") is not None and kwargs.get("figures", True)
            with background(enabled, processes=processes):
                return fn(*args, **kwargs)
        return stage
    return decorate
