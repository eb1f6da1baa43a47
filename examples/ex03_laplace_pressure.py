"""Example 3: a spherical membrane cap feels only the Laplace pressure 2 sigma / R.

On a sphere of radius R the bending terms of the full shape equation cancel (W = kappa H^2 with
H = 1/R is stationary), so the membrane force is the tension's 2 sigma / R alone
(docs/model.md §3). The paper's eq. 2 lacks the Gaussian-curvature term and leaves
-2 kappa / R^3 there.

Run: ``python examples/ex03_laplace_pressure.py``.
"""

from dataclasses import dataclass

import numpy as np

from endoforce import Params
from endoforce.forces.membrane import helfrich_force


@dataclass(frozen=True)
class SphericalCap:
    """w(r) = -sqrt(R^2 - r^2): the bottom of a sphere of radius R, mean curvature 1/R."""

    R_nm: float

    def __call__(self, r_nm: np.ndarray) -> np.ndarray:
        return -np.sqrt(self.R_nm**2 - np.asarray(r_nm) ** 2)

    def derivative(self, r_nm: np.ndarray, order: int) -> np.ndarray:
        r = np.asarray(r_nm, dtype=float)
        root = np.sqrt(self.R_nm**2 - r * r)
        if order == 1:
            return r / root
        if order == 2:
            return self.R_nm**2 / root**3
        raise ValueError(f"derivative order {order} is not 1 or 2")


def main(R_nm: float = 50.0) -> dict[str, float]:
    params = Params()
    r = np.linspace(0.0, 0.6 * R_nm, 200)
    cap = SphericalCap(R_nm)
    full = helfrich_force(cap, params, r, form="full")
    paper = helfrich_force(cap, params, r, form="paper")
    return {"R_nm": R_nm,
            "f_M_full_mpa": float(np.mean(full)),
            "f_M_full_spread_mpa": float(np.ptp(full)),
            "laplace_mpa": 2 * params.sigma / R_nm,
            "f_M_paper_mpa": float(np.mean(paper)),
            "paper_exact_mpa": 2 * params.sigma / R_nm - 2 * params.kappa_B / R_nm**3}


if __name__ == "__main__":
    for name, value in main().items():
        print(f"{name:22s} {value:.6g}")
