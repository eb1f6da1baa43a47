"""Growth on the membrane: the growth frame ``GrowthOptions.growth_frame = "membrane"``
(docs/model.md §7 "Frames").

In the paper's (material) frame the growth amount is a function of the reference radius R of
a body point. In the membrane frame it is a function of where the membrane point below the
body point sits now: the nucleators stay on the membrane while the face slides along it,

    q(R, Z) = Q(x(R)),   x(R) = R + u_r(R, 0),

so G_zz = 1 + Q(x(R)) exp(-Z^2/Z_p^2) depends on the displacement. The residual then depends on
u through q too, and the Newton tangent gains the term

    dr/du += (dr/dq) diag(dQ/dx(x_p)) S,   S = d u_r(R_p, 0) / du   (n_ip x ndof),

S the exact sampling of u_r on the face below every integration point p (NGSolve's own
evaluation, ``fe.FEBody.membrane_sampling``; cached on disk like the discretisation). S has
only the face's u_r dofs as columns (about 150 on the default mesh), so the tangent is the
symmetric K plus a low-rank term, solved with the Woodbury identity on K's factorisation:
K's storage, ordering and factorisation are the material frame's, unchanged.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from threadpoolctl import threadpool_limits

from endoforce import cache
from endoforce.actin.discretisation import discretisation_key
from endoforce.actin.options import GrowthOptions
from endoforce.params import Params

Profile = Callable[[np.ndarray], np.ndarray]

#: Name of the sampling matrices in :mod:`endoforce.cache`.
CACHE_NAME = "growth-frame"
#: Central-difference step for dQ/dx of a profile that does not give its derivative
#: (``derivative_nm``), nm: truncation ~h^2 Q'''/6 and rounding ~1e-16 Q / h are both
#: ~1e-12 of Q' for profiles that vary over nanometres (the tanh start: eta = 0.16 / nm).
FD_STEP_NM = 1e-4
_KEPT = 8
#: Entries of S below this are the rounding of a basis function evaluated where it is exactly
#: zero (a point on an element's vertex): dropped, so S reads the face's u_r dofs only.
_ROUNDING = 1e-12
#: Right-hand sides per SuperLU back-solve for K^-1 C: SuperLU's multi-column solve slows down
#: sharply beyond a few columns (151 columns of the default mesh: ~20 ms in blocks of 8,
#: ~0.2-0.7 s at once, measured on the 2-core machine).
_BLOCK = 8
#: A pivot of I + Z[cols] below this, relative to its largest entry (at least 1), is zero:
#: the full tangent is singular to rounding.
_SINGULAR = 1e-13
_SAMPLINGS: dict[tuple[Any, ...], sp.csr_matrix] = {}


def profile_derivative(fn: Profile) -> Profile:
    """dQ/dx of a growth profile: its ``derivative_nm`` attribute where it has one (the
    inversion's splines), else central differences with :data:`FD_STEP_NM`."""
    exact = getattr(fn, "derivative_nm", None)
    if exact is not None:
        return exact

    def central(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        up = np.broadcast_to(np.asarray(fn(x + FD_STEP_NM), dtype=float), x.shape)
        down = np.broadcast_to(np.asarray(fn(x - FD_STEP_NM), dtype=float), x.shape)
        return (up - down) / (2 * FD_STEP_NM)
    return central


@dataclasses.dataclass(frozen=True, eq=False)
class MembraneFrame:
    """The sampling S of u_r(R_p, 0) (n_ip x ndof) and the free face dofs it reads.

    ``positions(u)`` is x_p = R_p + (S u)_p; ``cols`` are the free dofs with a column in S (the
    face's u_r dofs off the axis); ``S_cols`` the matrix on them.
    """

    R_ip: np.ndarray
    S: sp.csr_matrix
    cols: np.ndarray
    S_cols: sp.csr_matrix

    @classmethod
    def build(cls, R_ip: np.ndarray, S: sp.csr_matrix, free: np.ndarray) -> MembraneFrame:
        S = S.copy()
        S.data[np.abs(S.data) <= _ROUNDING] = 0.0
        S.eliminate_zeros()
        used = np.unique(S.indices)
        cols = used[np.asarray(free, dtype=bool)[used]]
        return cls(R_ip=R_ip, S=S, cols=cols, S_cols=S[:, cols].tocsr())

    def positions(self, u: np.ndarray) -> np.ndarray:
        """x_p = R_p + u_r(R_p, 0) of every integration point, nm."""
        return self.R_ip + self.S @ u

    def coupling(self, dr_dq: Any, slope: np.ndarray) -> np.ndarray:
        """C = (dr/dq) diag(dQ/dx) S on the columns ``cols``: dense (ndof, len(cols))."""
        return np.asarray((dr_dq @ sp.diags(slope) @ self.S_cols).toarray())


class LowRankTangent:
    """Solves with K + C E^T (E^T v = v[cols]) from solves with K (Woodbury):
    (K + C E^T)^-1 b = y - Z (I + Z[cols])^-1 y[cols], y = K^-1 b, Z = K^-1 C.
    ``ok`` is False when I + Z[cols] is singular or not finite (the full tangent is then
    singular: a failed Newton step, as a singular K)."""

    def __init__(self, solve_k: Callable[[np.ndarray], np.ndarray], C: np.ndarray,
                 cols: np.ndarray) -> None:
        self._solve_k = solve_k
        self.cols = cols
        self.Z = np.zeros_like(C)
        # one BLAS thread: on small dense blocks threads only contend (3-4x slower measured)
        with threadpool_limits(1, user_api="blas"):
            for j in range(0, C.shape[1], _BLOCK):
                self.Z[:, j:j + _BLOCK] = solve_k(np.asfortranarray(C[:, j:j + _BLOCK]))
            small = np.eye(len(cols)) + self.Z[cols]
            self.ok = bool(np.all(np.isfinite(small)))
            self._lu = None
            if self.ok and len(cols):
                with warnings.catch_warnings():  # a singular matrix is a failed factorisation
                    warnings.simplefilter("ignore", sla.LinAlgWarning)
                    self._lu = sla.lu_factor(small, check_finite=False)
                # singular to rounding (I + Z[cols] has entries of order 1 or more)
                pivots = np.abs(np.diag(self._lu[0]))
                self.ok = bool(pivots.min() > _SINGULAR * max(1.0, float(np.abs(small).max())))

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        y = self._solve_k(rhs)
        if self._lu is None:
            return y
        with threadpool_limits(1, user_api="blas"):
            return y - self.Z @ sla.lu_solve(self._lu, y[self.cols], check_finite=False)


def _stamp() -> str:
    here = Path(__file__).resolve().parent
    return cache.code_stamp(*(str(here / name) for name in
                              ("fe.py", "mesh.py", "discretisation.py", "frame.py")))


def _to_arrays(S: sp.csr_matrix) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    return ({"data": S.data, "indices": S.indices, "indptr": S.indptr},
            {"shape": list(S.shape)})


def _from_arrays(arrays: dict[str, np.ndarray], header: dict[str, Any]) -> sp.csr_matrix | None:
    try:
        S = sp.csr_matrix((arrays["data"], arrays["indices"], arrays["indptr"]),
                          shape=tuple(int(n) for n in header["shape"]))
    except (KeyError, TypeError, ValueError):
        return None
    return S if np.all(np.isfinite(S.data)) else None


def cached_membrane_sampling(params: Params, options: GrowthOptions,
                             build: Callable[[], sp.csr_matrix]) -> sp.csr_matrix:
    """S of the discretisation of (params, options), from memory, the disk cache or
    ``build()`` (NGSolve's, ``fe.FEBody.membrane_sampling``, given by the caller)."""
    return cache.fetch(CACHE_NAME, discretisation_key(params, options), _stamp(), _SAMPLINGS,
                       build, _to_arrays, _from_arrays, _KEPT)[0]
