"""The registries of the model's named choices, and defaults the command line shows, in a module
that imports nothing heavy (standard library only).

Each registry is one table of names with a one-line description: the wall models, the membrane
force forms, the coat variants, the coat models of the shape equation, the directions of the
actin force, the coat's coordinates, the inversion methods and the forward solver's bases. The
command line's choices (:mod:`endoforce.app.cli_options`), the study schema
(:mod:`endoforce.study`), the parameter check of ``cgp_variant`` (:mod:`endoforce.params`) and
the solvers' dispatch tables are all derived from these, so that adding a name is one entry
here and one in its dispatch (tests/test_registries.py fails while the two differ). Importing
:mod:`endoforce.app.cli` stays free of scipy, NGSolve and matplotlib (tests/test_cli.py).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import NamedTuple


class Choice(NamedTuple):
    """One named choice.

    Attributes
    ----------
    name : the name, as the API, the command line and study files spell it.
    description : one line: what it is, with the section of docs/model.md that defines it.
    offered : whether the command line and study files offer it (False: API and tests only).
    graph : whether the paper's graph path (docs/model.md §2–§6) has it too (False: membranes of
        any depth only, §12).
    """

    name: str
    description: str
    offered: bool = True
    graph: bool = True


@dataclass(frozen=True)
class Registry:
    """The names of one kind of choice, in order, each with its description.

    Iterating gives the names; ``name in registry`` tests one.
    """

    label: str  # the argument's name in error messages, e.g. "cgp_variant"
    choices: tuple[Choice, ...]

    @property
    def names(self) -> tuple[str, ...]:
        """Every name, in order."""
        return tuple(c.name for c in self.choices)

    @property
    def offered(self) -> tuple[str, ...]:
        """The names the command line and study files offer."""
        return tuple(c.name for c in self.choices if c.offered)

    @property
    def graph(self) -> tuple[str, ...]:
        """The names the graph path of docs/model.md §2–§6 has."""
        return tuple(c.name for c in self.choices if c.graph)

    def description(self, name: str) -> str:
        """The one-line description of ``name``."""
        return self.choices[self.names.index(self.check(name))].description

    def check(self, value: object, names: tuple[str, ...] | None = None,
              label: str | None = None, error: type[ValueError] = ValueError) -> str:
        """``value`` if it is one of ``names`` (default: all of them), else ``error`` (a
        ValueError) naming the allowed ones: ``"label='x' is not one of a, b"``."""
        allowed = self.names if names is None else names
        if not isinstance(value, str) or value not in allowed:
            raise error(f"{label or self.label}={value!r} is not one of {', '.join(allowed)}")
        return value

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def __len__(self) -> int:
        return len(self.choices)


#: Wall models (docs/model.md §5, §12.6). The balance dispatches the ones with a solver through
#: ``endoforce.forces.envelope.WALL_SOLVERS``; "none" needs none.
WALLS = Registry("wall", (
    Choice("continuum", "two-layer elastic contact by finite elements (docs/model.md §5)"),
    Choice("spring", "spring bed of stiffness E_W / h_W (docs/model.md §5)"),
    Choice("rigid", "a rigid plane: where the membrane lies on it, the wall takes the whole "
                    "normal balance, f_A = 0 there (docs/model.md §12.6)", graph=False),
    Choice("none", "no wall, f_W = 0: wall-free cells (docs/model.md §12.6)", graph=False),
))

#: Forms of the bare membrane's force f_M (docs/model.md §3), dispatched by
#: ``endoforce.forces.membrane.FORMS``.
MEMBRANE_FORMS = Registry("form", (
    Choice("full", "the full shape equation, Gaussian-curvature term included (§3)"),
    Choice("paper", "the paper's eq. 2, without the Gaussian-curvature term (§3)"),
    Choice("small_slope", "sigma Lap w - (kappa_B/2) Lap^2 w on the flat metric, the "
                          "small-slope limit (§3; for tests)", offered=False),
))

#: Coat variants, the parameter ``cgp_variant`` (docs/model.md §4), dispatched by
#: ``endoforce.forces.coat.VARIANTS``.
COAT_VARIANTS = Registry("cgp_variant", (
    Choice("tanh", "kappa_i a tanh step at s0, C_i = H0 (the paper's, §4)"),
    Choice("gaussian", "kappa_i a Gaussian of width Delta_s, C_i = H0 (§4)"),
    Choice("preferred", "constant kappa_CGP, C_i a tanh step at s0 (eq. A6, §4)"),
))

#: The coat in the shape equation of membranes of any depth (docs/model.md §12.3): "auto" is
#: resolved on each meridian to "flat" or "full" (``endoforce.forces.meridian.coat_limit``,
#: docs/model.md §4), the others are dispatched by
#: ``endoforce.forces.meridian.mechanics.COAT_TERMS``.
COAT_MODELS = Registry("coat", (
    Choice("auto", "flat where the flat-coat limit holds (the slope under the coat, §4), "
                   "else full"),
    Choice("none", "no coat term (for tests)", offered=False),
    Choice("flat", "the paper's f_CGP = Lap_s(kappa_i C_i), the small-slope limit (§12.3)"),
    Choice("full", "the coat's own rigidity, kappa (H - C)^2 with kappa = kappa_B + kappa_i "
                   "(§12.2, §12.3)"),
))

#: Direction of the actin force (docs/model.md §12.4).
DIRECTIONS = Registry("direction", (
    Choice("normal", "f_A along the membrane's normal (§12.4)"),
    Choice("axial", "f_A along the axis e_z, the paper's (singular where the membrane is "
                    "vertical, §12.4)"),
))

#: The coordinate the coat is given along (docs/model.md §12.2), dispatched by
#: ``endoforce.forces.coat.COORDINATES``.
COAT_COORDINATES = Registry("along", (
    Choice("arc", "arc length s from the pole, the paper's (§4)"),
    Choice("area", "membrane area A(s) from the pole, Hassinger et al. 2017 (§12.2)"),
))

#: The outer end of the forward shape solver (docs/model.md §12.8), dispatched by
#: ``endoforce.shapes.base.BASE_CONDITIONS``. Membranes of any depth only (graph=False).
BASES = Registry("base", (
    Choice("fixed", "held at the wall plane at R_b, leaving it flat: psi = 0 (§12.8)",
           graph=False),
    Choice("free", "held at the wall plane at R_b on a hinge: M = kappa (H - C) = 0 (§12.8)",
           graph=False),
    Choice("contact", "flat on the wall beyond a contact radius r_c that the solve finds, "
                      "frictionless and non-adhesive (§12.8)", graph=False),
    Choice("far", "a flat, level far field at R_b and no wall: wall-free cells, P0 = 0 "
                  "(§12.8)", graph=False),
))

#: Methods of the growth-profile inversion (docs/model.md §8, docs/inversion.md), dispatched by
#: ``endoforce.inverse.inversion.METHODS``.
INVERSION_METHODS = Registry("method", (
    Choice("gauss-newton", "bounded Levenberg-Marquardt fit with finite-element sensitivities "
                           "(§8)"),
    Choice("paper", "the paper's iterative correction of a tanh or LGT start profile (§8)"),
))

#: Where the growth profile of the actin network lives (docs/model.md §7 "Frames"),
#: ``endoforce.actin.options.GrowthOptions.growth_frame``.
GROWTH_FRAMES = Registry("growth_frame", (
    Choice("material", "the paper's: g of the reference radius R of a body point (§7)"),
    Choice("membrane", "g of the membrane position x = R + u_r(R, 0) below a body point: "
                       "growth where the nucleators are (§7)"),
))

# Derived views under the names other modules import.
#: The wall models of the graph balance, :func:`endoforce.forces.balance.solve_wall` (§5).
WALL_MODELS: tuple[str, ...] = WALLS.graph
#: Wall models of the forces of membranes of any depth (§12.6): §5's and none.
FORCES_WALLS: tuple[str, ...] = WALLS.names
#: The coat models the command line offers (§12.3); the first, "auto", is the default.
COATS: tuple[str, ...] = COAT_MODELS.offered
#: The coat models the shape equation has a term for (§12.3): all but "auto", which is
#: resolved to one of them.
COAT_TERM_MODELS: tuple[str, ...] = tuple(n for n in COAT_MODELS.names if n != "auto")
#: Direction of the actin force (§12.4).
FORCE_DIRECTIONS: tuple[str, ...] = DIRECTIONS.names
#: Coordinate the coat is given along (§12.2).
COAT_ALONG: tuple[str, ...] = COAT_COORDINATES.names

#: Default fit range of the psi(s) polynomial: the end of the traced data (docs/model.md §2).
PSI_FIT_MAX_NM = 46.0

#: How traced halves become the membrane (docs/model.md §2 and §12.1).
PROFILE_FITS: tuple[str, ...] = ("auto", "gaussian", "spline")

#: How the draws of the bands are made (docs/model.md §12.7 "Bands"); the first is the default:
#: "both" draws with each of the other two and reports the envelope of their bands.
BAND_METHODS: tuple[str, ...] = ("both", "resample", "parametric")
#: The methods of one set of draws, those a bootstrap study may take (docs/studies.md).
DRAW_METHODS: tuple[str, ...] = ("resample", "parametric")
