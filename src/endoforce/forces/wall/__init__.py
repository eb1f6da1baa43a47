"""Cell-wall reaction f_W (docs/model.md §5): continuum contact FE model and spring bed."""

from endoforce.forces.wall.base import WallResult, turgor_balance_residual
from endoforce.forces.wall.spring import solve_spring_wall

__all__ = ["WallResult", "solve_spring_wall", "turgor_balance_residual"]
