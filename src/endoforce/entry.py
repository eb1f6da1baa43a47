"""The ``endoforce`` console command: the typer app of :mod:`endoforce.app.cli`, then a quick exit.

Once a command has returned, every file is written and closed and the background processes are
joined; what the interpreter's teardown then does is free memory: 0.15-0.3 s of NGSolve,
matplotlib and numpy objects on the project's 2-core machine (benchmarks/RESULTS.md, "Start-up").
:func:`main` flushes the log handlers and the standard streams and leaves with the command's
exit status without that teardown, except where dask is loaded (its exit handlers close
clusters and their workers).
"""

from __future__ import annotations

import logging
import os
import sys


def exit_status(code: object) -> int:
    """The process exit status of ``SystemExit(code)``: None is 0, an int itself, anything else
    (a message, printed to stderr) 1."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    print(code, file=sys.stderr)
    return 1


def main() -> None:
    """Run the command line; exit without the interpreter's teardown (module docstring)."""
    from endoforce.app.cli import app

    try:
        app()
        code: object = 0
    except SystemExit as exc:
        code = exc.code
    if "dask" in sys.modules or "distributed" in sys.modules:
        sys.exit(code)
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(exit_status(code))


if __name__ == "__main__":  # pragma: no cover
    main()
