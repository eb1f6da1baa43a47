"""Integrals over the axisymmetric disk 0 <= r <= R of a force density on a radial grid."""

from __future__ import annotations

import numpy as np


def disk_force_pn(r_nm: np.ndarray, f_mpa: np.ndarray) -> float:
    """integral 2 pi r f dr (trapezoid), pN."""
    return float(np.trapezoid(2.0 * np.pi * np.asarray(r_nm) * np.asarray(f_mpa), r_nm))


def relative_net_force(r_nm: np.ndarray, f_mpa: np.ndarray) -> float:
    """int 2 pi r f dr / int 2 pi r |f| dr, signed; 0 for a zero force (docs/model.md §6)."""
    gross = disk_force_pn(r_nm, np.abs(f_mpa))
    return disk_force_pn(r_nm, f_mpa) / gross if gross > 0 else 0.0
