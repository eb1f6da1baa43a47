"""The plain-data outcome of a growth solve (docs/model.md §7; docs/growth.md "Results").

No finite elements here: a :class:`GrowthResult` holds numpy arrays and numbers only, pickles,
travels to Dask workers and is drawn (``endoforce.app.actin_figures``) without the model that made
it. The inversion (``endoforce.inverse``) uses the same class for every forward evaluation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from endoforce.results import Status


@dataclass(frozen=True)
class GrowthState:
    """What a model needs to warm-start from a solved state: u dofs and q at integration points.

    ``model_key`` names the discretisation (params, options, dof counts) that made it; a model
    accepts only states with its own key (docs/growth.md). ``q_slope``: in the membrane frame,
    dq/dx at the points (q depends on u through x = R + u_r(R, 0)); None in the material frame.
    """

    u: np.ndarray = field(repr=False)
    q: np.ndarray = field(repr=False)
    model_key: str = ""
    q_slope: np.ndarray | None = field(repr=False, default=None)


@dataclass(frozen=True)
class GrowthField:
    """The deformed network as plain data, enough to draw the paper's Fig. 5.

    vertex_R_nm, vertex_Z_nm : reference vertex coordinates (Z = depth into the cell), nm.
    u_r_nm, u_z_nm : displacement at the vertices, nm.
    triangles : vertex indices of each element, shape (n, 3), in element order.
    G_zz, sigma_zz_mpa, J_e : per element, the means over its integration points of the growth
    stretch, the Cauchy zz stress (MPa) and the elastic volume ratio.
    volume_nm3, added_volume_nm3 : per element, its reference volume int dV and the network
    the growth adds in it, int (det G - 1) dV (dV = 2 pi R dR dZ, the integration points'
    weights: exact sums of the body's, ``endoforce.actin.budget``); None in older snapshots.
    """

    vertex_R_nm: np.ndarray
    vertex_Z_nm: np.ndarray
    u_r_nm: np.ndarray
    u_z_nm: np.ndarray
    triangles: np.ndarray
    G_zz: np.ndarray
    sigma_zz_mpa: np.ndarray
    J_e: np.ndarray
    volume_nm3: np.ndarray | None = None
    added_volume_nm3: np.ndarray | None = None

    @property
    def x_nm(self) -> np.ndarray:
        """Deformed (spatial) radius of the vertices, nm."""
        return self.vertex_R_nm + self.u_r_nm

    @property
    def depth_nm(self) -> np.ndarray:
        """Deformed depth into the cell of the vertices, nm."""
        return self.vertex_Z_nm + self.u_z_nm

    @property
    def added_per_volume(self) -> np.ndarray | None:
        """det G - 1 per element, its volume-weighted mean: added network per reference
        volume (None without the per-element volumes)."""
        if self.volume_nm3 is None or self.added_volume_nm3 is None:
            return None
        return self.added_volume_nm3 / self.volume_nm3


@dataclass(frozen=True)
class GrowthResult:
    """One solved growth state (docs/model.md §7), sampled on the output grid r_nm.

    r_nm : output grid, nm: spatial x for f_sim_mpa, reference R for f_sim_ref_mpa and q_on_r.
    f_sim_mpa : f_A^sim(x) = -sigma_zz at spatial x = r_nm on the membrane (0 beyond the edge).
    f_sim_ref_mpa : traction per reference area at reference radius R = r_nm.
    face_R_nm, face_x_nm : dense face samples: material point R and where it sits, x = R + u_r.
    face_f_mpa, face_f_ref_mpa : the spatial and reference tractions at those samples.
    t : load factor reached (growth runs) or path fraction tau (fixed-q solves).
    q_on_r : growth amount q(R) at R = r_nm (G_zz = 1 + q exp(-Z^2/Z_p^2)); in the membrane
    frame (``growth_frame``) q of the membrane position x = r_nm (docs/model.md §7 "Frames").
    coeffs : the growth-basis coefficients of q when a fit set them, else None.
    status, elapsed_s : how the solve ended (``endoforce.results``) and its clock time.
    steps, newton_iterations, failed_steps : accepted load steps (incl. target refinements),
    Newton iterations, load steps cut after a failed Newton solve.
    max_strain : max principal elastic strain (Green-Lagrange; small strain if linear).
    min_Je : minimum elastic volume ratio at the integration points.
    peak_pull_mpa : max(-f_sim). net_force_rel : int 2 pi R f_ref dR / int 2 pi R |f_ref| dR
    (exact FE integral); net_force_spatial_rel : the same in the spatial frame over the whole
    deformed face (trapezoid on the face samples).
    body_volume_nm3, added_volume_nm3 : int dV and int (det G - 1) dV over the reference body
    (dV = 2 pi R dR dZ; the network the growth adds at reference density, docs/model.md §7
    "Mass budget"); deformed_added_volume_nm3 : int (det F - 1) dV (NaN: not computed).
    newton_history : per step, the free-residual norms of its Newton iterations.
    state : warm-start data for the model that made it (None for models without one).
    network : the deformed network for figures (None when the solve was asked not to keep it).
    """

    r_nm: np.ndarray
    f_sim_mpa: np.ndarray
    f_sim_ref_mpa: np.ndarray
    face_R_nm: np.ndarray
    face_x_nm: np.ndarray
    t: float
    face_f_mpa: np.ndarray | None = None
    face_f_ref_mpa: np.ndarray | None = None
    q_on_r: np.ndarray | None = None
    coeffs: np.ndarray | None = None
    status: Status = Status.CONVERGED
    elapsed_s: float = 0.0
    steps: int = 0
    newton_iterations: int = 0
    failed_steps: int = 0
    max_strain: float = 0.0
    min_Je: float = 1.0
    peak_pull_mpa: float = float("nan")
    net_force_rel: float = 0.0
    net_force_spatial_rel: float = 0.0
    linear: bool = False
    ndof: int = 0
    body_volume_nm3: float = float("nan")
    added_volume_nm3: float = float("nan")
    deformed_added_volume_nm3: float = float("nan")
    growth_frame: str = "material"
    newton_history: tuple = field(repr=False, compare=False, default=())
    state: GrowthState | None = field(repr=False, compare=False, default=None)
    network: GrowthField | None = field(repr=False, compare=False, default=None)

    @property
    def converged(self) -> bool:
        """True when the solve reached its stop rule (status converged)."""
        return self.status is Status.CONVERGED

    def spatial_position(self, R_nm: np.ndarray | float) -> np.ndarray:
        """x = R + u_r(R, 0): where the material point R of the face sits on the membrane, nm.

        E.g. summary.json's hole_radius_spatial_nm from the reference hole radius
        (docs/model.md §10).
        """
        return np.interp(R_nm, self.face_R_nm, self.face_x_nm)

    def material_position(self, x_nm: np.ndarray | float) -> np.ndarray:
        """R: the material point of the face that sits at x on the membrane (the inverse of
        :meth:`spatial_position`; x(R) is monotonic, a folded face fails the solve), nm."""
        return np.interp(x_nm, self.face_x_nm, self.face_R_nm)

    def summary(self) -> dict[str, Any]:
        """The scalar fields, units in the names, JSON-ready (docs/model.md §10)."""
        return {"status": str(self.status), "elapsed_s": float(self.elapsed_s),
                "t": float(self.t), "steps": int(self.steps),
                "newton_iterations": int(self.newton_iterations),
                "failed_steps": int(self.failed_steps), "max_strain": float(self.max_strain),
                "min_Je": float(self.min_Je), "peak_pull_sim_mpa": float(self.peak_pull_mpa),
                "net_force_residual_sim": float(self.net_force_rel),
                "net_force_spatial_residual_sim": float(self.net_force_spatial_rel),
                "edge_x_nm": float(self.face_x_nm[-1]), "linear": bool(self.linear),
                "growth_frame": self.growth_frame,
                "ndof_growth": int(self.ndof)}


class GrowthConvergenceError(RuntimeError):
    """A growth solve failed; ``last_result`` is the last converged state (or None)."""

    def __init__(self, message: str, last_result: GrowthResult | None):
        super().__init__(message)
        self.last_result = last_result
