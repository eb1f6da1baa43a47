"""The fields a forward shape solve is given: the coat kappa(s), C(s) and the actin force profile
(docs/model.md §12.2, §12.4).

Both are evaluated along the solution while it is being found, so they are functions of the
arc length s and of the membrane area from the pole, A(s) = int 2 pi r ds. The coat is that of
:mod:`endoforce.forces.coat` (re-exported here: :class:`Coat`, :class:`CoatFields`,
:func:`bare_fields`); the actin force's profile is defined here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from endoforce.choices import DIRECTIONS, FORCE_DIRECTIONS
from endoforce.forces.coat import Coat, CoatFields, bare_fields

__all__ = ["ActinLoad", "Coat", "CoatFields", "FORCE_DIRECTIONS", "FORCE_PROFILES",
           "ForceDirection", "ForceProfile", "bare_fields"]

ForceDirection = Literal["axial", "normal"]
ForceProfile = Literal["gaussian", "tanh"]

FORCE_PROFILES = ("gaussian", "tanh")


@dataclass(frozen=True)
class ActinLoad:
    """The actin force: a total F_pN spread over the tip with a smooth profile in membrane area.

    The density is f = F_pN g(A) along ``direction`` (e_z for ``axial``, n for ``normal``,
    docs/model.md §12.4), with int_0^inf g dA = 1:

    - ``gaussian``: g = exp(-A/A_f)/A_f, on a flat disk a Gaussian exp(-r^2/r_f^2) with
      r_f^2 = A_f/pi;
    - ``tanh``: g proportional to (1/2)(1 - tanh((A - A_f)/w_A)), w_A = ``width_nm2``.

    F_pN < 0 pulls into the cell (toward -z: on the tip n = e_z). For ``axial`` F_pN is the
    axial resultant int f . e_z dA exactly; for ``normal`` it is int f_n dA, and the axial
    resultant depends on the shape (the solution reports both).
    """

    area_nm2: float = 4 * np.pi
    direction: ForceDirection = "axial"
    profile: ForceProfile = "gaussian"
    width_nm2: float | None = None

    def __post_init__(self) -> None:
        if not self.area_nm2 > 0:
            raise ValueError(f"ActinLoad: area_nm2={self.area_nm2} must be > 0")
        DIRECTIONS.check(self.direction, label="ActinLoad: direction")
        if self.profile not in FORCE_PROFILES:
            raise ValueError(f"ActinLoad: profile={self.profile!r} is not one of "
                             f"{FORCE_PROFILES}")

    @property
    def _w(self) -> float:
        return self.width_nm2 if self.width_nm2 is not None else 0.1 * self.area_nm2

    def weight(self, A: np.ndarray) -> np.ndarray:
        """g(A), 1/nm^2, normalised to a unit integral over the membrane area."""
        a = self.area_nm2
        if self.profile == "gaussian":
            return np.exp(-A / a) / a
        w = self._w
        # int_0^inf (1 - tanh((A - a)/w))/2 dA = (a + w ln(2 cosh(a/w)))/2
        norm = 0.5 * (a + w * np.logaddexp(a / w, -a / w))
        return 0.5 * (1.0 - np.tanh((A - a) / w)) / norm
