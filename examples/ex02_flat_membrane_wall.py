"""Example 2: a flat membrane pressed on the cell wall feels exactly -P0.

Without a dimple, turgor pushes the membrane uniformly onto the wall and the wall pushes back
uniformly: f_W = -P0 at every radius, for the spring bed and for the continuum contact model
alike (docs/model.md §5). The push delta that balances turgor is known too: P0 / k with
k = E_W / h_W for the spring bed; for the continuum model, whose layers are held at u_r = 0 on
the outer radius, a uniform load is a state of uniaxial strain, so each layer shortens by
P0 h / M with its constrained (P-wave) modulus M = K + 4 mu / 3.

Run: ``python examples/ex02_flat_membrane_wall.py``.
"""

import numpy as np

from endoforce import Params
from endoforce.forces.balance import forces_grid, solve_wall
from endoforce.forces.shape import GaussianShape


def main() -> dict[str, float]:
    params = Params(A=0.0)
    flat = GaussianShape(0.0, params.beta)
    r_nm = forces_grid(params.R_A)
    out = {}
    for wall in ("spring", "continuum"):
        reaction = solve_wall(wall, flat, params, r_nm)
        out[f"{wall}_max_error_mpa"] = float(np.max(np.abs(reaction.f_W_mpa + params.P0)))
        out[f"{wall}_delta_nm"] = reaction.delta_nm
    out["spring_delta_exact_nm"] = params.P0 / params.k_spring_mpa_per_nm
    M_membrane = params.K_M_eff + 4.0 * params.mu_M / 3.0
    M_wall = params.E_W * (1 - params.nu_W) / ((1 + params.nu_W) * (1 - 2 * params.nu_W))
    out["continuum_delta_exact_nm"] = params.P0 * (params.h_M / M_membrane
                                                   + params.h_W / M_wall)
    return out


if __name__ == "__main__":
    for name, value in main().items():
        print(f"{name:26s} {value:.6g}")
