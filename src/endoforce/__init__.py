"""endoforce: mechanics of clathrin-mediated endocytosis in yeast.

Reproduces and extends Tweten, Bayly & Carlsson, Phys. Rev. E 95, 052414 (2017): the actin force
f_A(r) needed to overcome turgor, membrane bending, the coat and the cell wall, and the actin growth
profile g(r) that generates it. The model: ``docs/model.md``; the layout: ``docs/architecture.md``.

``endoforce.run(out_dir="out")`` does what ``endoforce run --out out`` does and returns its
:class:`~endoforce.app.pipeline.RunResult`.
"""

from typing import Any

from endoforce.params import BETA_DEFAULT, KBT_PN_NM, ParameterError, Params

__all__ = ["BETA_DEFAULT", "KBT_PN_NM", "ParameterError", "Params", "run"]
__version__ = "0.1.0"  # the one place the version is written (pyproject reads it)


def __getattr__(name: str) -> Any:
    # The pipeline pulls in NGSolve and matplotlib: load it on first use, not on import.
    if name == "run":
        from endoforce.app.pipeline import run

        return run
    raise AttributeError(f"module 'endoforce' has no attribute {name!r}")
