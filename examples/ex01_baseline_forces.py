"""Example 1: the required actin force at the baseline (the paper's Fig. 6).

The mean early-endocytic profile, turgor P0 = 0.5 MPa, the Helfrich membrane, the coat and the
continuum cell wall give the force the actin network must supply (docs/model.md §6). The paper
reports F_A = 2800 pN and R_W = 48 nm; R_W is the one calibrated number (docs/model.md §9),
F_A then follows from the physics, and the net force over the disk vanishes.

Run: ``python examples/ex01_baseline_forces.py``.
"""

from endoforce import Params
from endoforce.forces.balance import compute_forces


def main() -> dict[str, float]:
    forces = compute_forces(Params(), wall="continuum")
    return {"F_A_pN": forces.F_A_pN, "R_W_nm": forces.R_W_nm,
            "net_force_residual": forces.net_force_residual,
            "peak_pull_mpa": forces.peak_pull_mpa}


if __name__ == "__main__":
    for name, value in main().items():
        print(f"{name:20s} {value:.6g}")
