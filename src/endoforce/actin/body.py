"""The discretised growing network (docs/model.md §7): mesh, spaces, the Fung energy with
multiplicative growth, its closed-form residual and tangent, and the pointwise diagnostics.

A :class:`GrowthBody` is the finite-element half of the forward model: it owns the NGSolve
objects (the current displacement ``u`` and growth amount ``q`` are its working state) and offers
the few operations the free functions of ``newton``, ``continuation``, ``traction`` and
``sensitivity`` need. Nothing about load stepping or outputs lives here.

Numerics (docs/growth.md): q(R) lives in an ``IntegrationRuleSpace``, so its values at the
integration points are set from a callable directly (no interpolation error) and changing q never
rebuilds a form; residual and tangent are compiled linear/bilinear forms with the closed-form Fung
stress and tangent of ``material.py``; the tangent is factorised by SuperLU in a fixed RCM order
(``factor.TangentFactor``).
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable
from typing import Any

import ngsolve as ngs
import numpy as np
from ngsolve.comp import IntegrationRuleSpace

from endoforce.actin.assembly import PointAssembly
from endoforce.actin.factor import TangentFactor
from endoforce.actin.material import (
    IDENTITY,
    FungMaterial,
    displacement_gradient,
    fung_arrays,
    fung_energy_density,
    fung_stress_and_tangent,
    linear_arrays,
    linear_stress_and_tangent,
)
from endoforce.actin.mesh import block_mesh, hemisphere_mesh
from endoforce.actin.options import GrowthOptions
from endoforce.actin.result import GrowthField
from endoforce.params import Params

Profile = Callable[[np.ndarray], np.ndarray]


def _mesh(params: Params, o: GrowthOptions) -> tuple[ngs.Mesh, float]:
    """The reference mesh and the length of its membrane face, nm."""
    if o.mesh_geometry == "hemisphere":
        mesh = hemisphere_mesh(params.R_A, o.h_face_nm, o.h_far_nm, o.grading,
                               o.curve_order or o.order)
        return mesh, params.R_A
    if o.mesh_geometry.startswith("block:"):
        width, height, h = (float(v) for v in o.mesh_geometry.split(":", 1)[1].split(","))
        return block_mesh(width, height, h), width
    raise ValueError(f"mesh_geometry={o.mesh_geometry!r}: hemisphere or block:W,H,h")


def _compiler(mode: str) -> Callable[[ngs.CoefficientFunction], ngs.CoefficientFunction]:
    if mode == "none":
        return lambda cf: cf
    if mode == "compile":
        return lambda cf: cf.Compile()

    def real(cf: ngs.CoefficientFunction) -> ngs.CoefficientFunction:
        try:
            return cf.Compile(realcompile=True, wait=True)
        except Exception:  # no compiler: compiled interpretation is the fallback
            return cf.Compile()
    return real


def _strain_measures(h, Fe, growth, sqrt, select):
    """(J_e, max principal elastic strain) at a point, from h (linear mode: small strain of
    u minus the growth eigenstrain) or from F_e (Green-Lagrange strain of F_e). Generic in its
    algebra: NGSolve CFs or numpy arrays of the integration points, with ``sqrt`` and
    ``select(x, above, below)`` (``above`` where x > 0) of that algebra."""
    if Fe is None:
        err, erz, ezz, ett = h[0], (h[1] + h[2]) / 2, h[3] - growth, h[4]
        Je = 1 + err + ezz + ett
    else:
        a, b, c, d, t = (Fe[i] for i in range(5))
        Je = (a * d - b * c) * t
        err = (a * a + c * c - 1) / 2
        ezz = (b * b + d * d - 1) / 2
        erz = (a * b + c * d) / 2
        ett = (t * t - 1) / 2
    mean = (err + ezz) / 2
    rad = sqrt(((err - ezz) / 2) ** 2 + erz * erz)
    return Je, select(sqrt(ett * ett) - sqrt(mean * mean) - rad, sqrt(ett * ett),
                      sqrt(mean * mean) + rad)


def _diagnostic_cfs(h, Fe, growth, cmp):
    """CFs for J_e and the max principal elastic strain at a point."""
    def select(x, above, below):
        return ngs.IfPos(ngs.IfPos(x, 1, 0) - 0.5, above, below)
    Je, strain = _strain_measures(h, Fe, growth, ngs.sqrt, select)
    return cmp(Je), cmp(strain)


class GrowthBody:
    """Fung network with growth G_zz = 1 + q(R) exp(-Z^2/Z_p^2) on a fixed mesh (docs/model.md §7).

    Attributes used by the solver functions: ``mesh``, ``V`` (VectorH1, u_r = 0 on the axis
    and, with ``options.face = "bonded"``, on the membrane; u_z = 0 on ``options.dirichlet_z``),
    ``u`` (displacement GridFunction), ``q`` and ``dq`` (growth amount and a growth direction
    at the integration points), ``residual`` and ``tangent`` (the assembled forms),
    ``dresidual`` (d residual / d q applied to ``dq``), ``free`` (bool mask of free dofs),
    ``residual_scale`` (Newton's tolerance unit), ``face_length_nm`` and ``R_ip``
    (reference radius of each integration point).
    """

    def __init__(self, params: Params, options: GrowthOptions) -> None:
        self.params = params
        self.options = o = options
        self.mesh, self.face_length_nm = _mesh(params, o)
        mesh = self.mesh
        self.material = FungMaterial(params.K_A_eff, params.mu_A, params.alpha)
        # u_r = 0 on the axis; a bonded face also holds u_r = 0 on the membrane (no slip)
        dirichlet_r = "axis|membrane" if o.face == "bonded" else "axis"
        self.V = ngs.VectorH1(mesh, order=o.order, dirichletx=dirichlet_r,
                              dirichlety=o.dirichlet_z)
        self.ndof = self.V.ndof
        self.free_bitarray = self.V.FreeDofs()
        self.free = np.array(self.free_bitarray, dtype=bool)

        # IntegrationRuleSpace(order=k) integrates to order 2k: exact for the P_k mass terms
        self.irs = irs = IntegrationRuleSpace(mesh, order=o.quadrature or o.order)
        self.dx = ngs.dx(intrules=irs.GetIntegrationRules())
        coord = ngs.GridFunction(irs)
        coord.Set(ngs.x)
        self.R_ip = coord.vec.FV().NumPy().copy()
        coord.Set(ngs.y)
        self.Z_ip = coord.vec.FV().NumPy().copy()
        self.q = ngs.GridFunction(irs)
        self.dq = ngs.GridFunction(irs)
        self._scratch_ip = ngs.GridFunction(irs)

        R, Z = ngs.x, ngs.y
        weight = 2 * math.pi * R
        depth = ngs.exp(-Z * Z / params.Z_p ** 2)
        self.u = ngs.GridFunction(self.V)
        du, v = self.V.TnT()
        h = displacement_gradient(self.u, R)
        hv = displacement_gradient(v, R)
        hdu = displacement_gradient(du, R)
        growth = self.q * depth
        if o.linear:
            energy, P, A, dP_dg = linear_stress_and_tangent(h, growth, self.material)
            dP_dq = dP_dg * depth
            Fe = None
            self._G_cf = 1 + growth
            self._szz_cf = P[3]
            # small strain: P is the Cauchy stress (s_rr, s_rz, s_rz, s_zz, s_tt)
            self._sigma_cfs = (P[0], P[3], P[1], P[4])
        else:
            G = 1 + growth
            f = h + ngs.CF(IDENTITY)
            energy = fung_energy_density(f, G, self.material)
            P, A, dP_dG = fung_stress_and_tangent(f, G, self.material)
            dP_dq = dP_dG * depth
            Fe = ngs.CF((f[0], f[1] / G, f[2], f[3] / G, f[4]))
            self._G_cf = G
            # Cauchy sigma = P F^T / det F: (rr, zz, rz, tt)
            J = (f[0] * f[3] - f[1] * f[2]) * f[4]
            self._szz_cf = (P[2] * f[2] + P[3] * f[3]) / J
            self._sigma_cfs = ((P[0] * f[0] + P[1] * f[1]) / J, self._szz_cf,
                               (P[0] * f[2] + P[1] * f[3]) / J, P[4] * f[4] / J)
        cmp = _compiler(o.compile)
        self._energy_cf = cmp(energy * weight)
        self.residual = ngs.LinearForm(self.V)
        # CacheCF: P, A are evaluated once per integration point, not once per proxy component
        self.residual += ngs.InnerProduct(ngs.CacheCF(cmp(P * weight)), hv) * self.dx
        self.tangent = ngs.BilinearForm(self.V, symmetric=True)
        self.tangent += ngs.InnerProduct(ngs.CacheCF(cmp(A * weight)) * hdu, hv) * self.dx
        self.dresidual = ngs.LinearForm(self.V)
        self.dresidual += ngs.InnerProduct(ngs.CacheCF(cmp(dP_dq * self.dq * weight)),
                                           hv) * self.dx
        # the same d residual / d q against every growth direction at once: a mixed form
        # (trial: q at the integration points), one assembly per Jacobian (sensitivity.py)
        self._dP_dq_w = cmp(dP_dq * weight)
        self._dresidual_matrix: ngs.BilinearForm | None = None
        self._Je_cf, self._strain_cf = _diagnostic_cfs(h, Fe, growth, cmp)
        # compiled: the snapshot evaluates them at every integration point (uncompiled, the
        # Fung stress tree costs ~0.15 s per field)
        self._G_cf, self._szz_cf = cmp(self._G_cf), cmp(self._szz_cf)
        self._sigma_cfs = tuple(cmp(cf) for cf in self._sigma_cfs)
        self._inv = None
        self._factored_at: tuple[np.ndarray, np.ndarray] | None = None
        self._newton_end: tuple[np.ndarray, np.ndarray] | None = None
        self.residual_scale = params.mu_A * 2 * math.pi * self.face_length_nm * o.h_face_nm
        # fixed mesh tables for the plain-data snapshot (GrowthField)
        self._ip_element = np.empty(irs.ndof, dtype=int)
        triangles = []
        for el in mesh.Elements(ngs.VOL):
            self._ip_element[list(irs.GetDofNrs(el))] = el.nr
            triangles.append([vert.nr for vert in el.vertices])
        self._triangles = np.array(triangles, dtype=int)
        self._vertices = np.array([vert.point for vert in mesh.vertices])
        self._vertex_pts = mesh(self._vertices[:, 0], self._vertices[:, 1])
        self.key = (f"{params!r}|{o!r}|ndof={self.ndof}|nip={irs.ndof}|"
                    f"nel={len(triangles)}")
        self._points: PointAssembly | None = None
        if o.assembly == "numpy":
            self.tangent.Assemble()  # the sparsity pattern that the point sums fill
            self._points = PointAssembly(self.V, irs, self.dx, lambda w: displacement_gradient(
                w, ngs.x), weight, self.tangent.mat, self._ip_element)
            self._depth_ip = np.exp(-self.Z_ip ** 2 / params.Z_p ** 2)

    # ------------------------------------------------------------------ state
    def threads(self) -> Any:
        """Context for assembly: NGSolve's TaskManager unless ``options.threads == 1``."""
        return ngs.TaskManager() if self.options.threads is None else contextlib.nullcontext()

    def eval_profile(self, fn: Profile, name: str) -> np.ndarray:
        """fn(R) at the integration points, checked finite."""
        vals = np.asarray(fn(self.R_ip), dtype=float)
        if vals.shape != self.R_ip.shape:
            vals = np.broadcast_to(vals, self.R_ip.shape).astype(float)
        if not np.all(np.isfinite(vals)):
            raise ValueError(f"{name}(R) is not finite on 0 <= R <= {self.face_length_nm} nm")
        return vals

    @property
    def u_np(self) -> np.ndarray:
        """The displacement dofs (a live numpy view)."""
        return self.u.vec.FV().NumPy()

    @property
    def q_np(self) -> np.ndarray:
        """The growth amount at the integration points (a live numpy view)."""
        return self.q.vec.FV().NumPy()

    def load(self, u: np.ndarray, q: np.ndarray) -> None:
        """Set the working state (u dofs, q at the integration points)."""
        self.u_np[:] = u
        self.q_np[:] = q

    # ------------------------------------------------------------------ assembly
    def _point_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(h (n_ip, 5), the growth q * depth (n_ip,)) at the integration points of the current
        state (numpy assembly)."""
        return self._points.gradient(self.u_np), self.q_np * self._depth_ip

    def _response(self, derivatives: int, *, tangent: bool = True, growth: bool = True
                  ) -> tuple[np.ndarray | None, ...]:
        """(Psi, P, A, dP/dq) at the integration points of the current state (numpy assembly),
        up to the given derivative order (0: Psi only, 1: Psi and P, 2: all; ``tangent`` /
        ``growth`` False leave A / dP/dq out, None, in the Fung law)."""
        h, growth_ip = self._point_state()
        if self.options.linear:
            psi, P, A, dP_dg = linear_arrays(h, growth_ip, self.material)
            return psi, P, A, dP_dg * self._depth_ip[:, None]
        f = h + np.asarray(IDENTITY)
        # a trial state with J_e <= 0 gives NaN or inf here, which Newton's line search reads as
        # a failed trial (as NGSolve's forms do, silently): no warning for the user
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            out = fung_arrays(f, 1.0 + growth_ip, self.material, derivatives=derivatives,
                              tangent=tangent, growth=growth)
        if derivatives < 2 or out[3] is None:
            return out
        psi, P, A, dP_dG = out
        return psi, P, A, dP_dG * self._depth_ip[:, None]

    def energy(self) -> float:
        """Total stored energy of the current state (2 pi R weighted)."""
        if self._points is not None:
            return self._points.integrate(self._response(0)[0])
        return float(ngs.Integrate(self._energy_cf * self.dx, self.mesh))

    def assemble_residual(self) -> np.ndarray:
        """Assemble the residual at the current state; returns a live view of its vector."""
        if self._points is None:
            self.residual.Assemble()
            return self.residual.vec.FV().NumPy()
        out = self.residual.vec.FV().NumPy()
        self._points.vector(self._response(1)[1], out)
        return out

    def _assemble_tangent(self) -> None:
        if self._points is not None:
            self._points.matrix(self._response(2, growth=False)[2])
        else:
            self.tangent.Assemble()

    def factorise(self) -> bool:
        """Assemble and factorise the tangent; False if it is singular."""
        self._factored_at = self._newton_end = None
        self._assemble_tangent()
        if self._inv is None:
            self._inv = TangentFactor(self.tangent.mat, self.free)
        if not self._inv.factorise(self.tangent.mat):
            return False
        self._factored_at = self._state()
        return True

    def _state(self) -> tuple[np.ndarray, np.ndarray]:
        """A copy of the current (u, q), to recognise this state later (:meth:`_is_current`)."""
        return self.u_np.copy(), self.q_np.copy()

    def _is_current(self, state: tuple[np.ndarray, np.ndarray] | None) -> bool:
        return (state is not None and np.array_equal(state[0], self.u_np)
                and np.array_equal(state[1], self.q_np))

    def factorised_here(self) -> bool:
        """True if the last factorisation is of the tangent at exactly the current (u, q)."""
        return self._inv is not None and self._is_current(self._factored_at)

    def mark_newton_end(self) -> None:
        """Newton converged here after factorising (at its previous iterate): that tangent is
        close to this state's, see :meth:`factorised_near_here`."""
        if self._factored_at is not None:
            self._newton_end = self._state()

    def factorised_near_here(self) -> bool:
        """True if the last factorisation is of the current state, or of the last Newton
        iterate before it (:meth:`mark_newton_end`): the iterate is within Newton's last,
        quadratically small correction of the state."""
        return self.factorised_here() or self._is_current(self._newton_end)

    def ensure_factorised(self) -> bool:
        """Factorise the tangent at the current state unless that is already done."""
        return self.factorised_here() or self.factorise()

    def solve_tangent(self, rhs: ngs.BaseVector, out: ngs.BaseVector) -> None:
        """out = K^-1 rhs on the free dofs with the last factorisation."""
        out.FV().NumPy()[:] = self._inv.solve(rhs.FV().NumPy())

    def solve_tangent_many(self, rhs: np.ndarray) -> np.ndarray:
        """K^-1 rhs for the columns of rhs (ndof, k) with the last factorisation."""
        return self._inv.solve(rhs)

    def tangent_rate(self, dq: np.ndarray, refactor: bool = True) -> np.ndarray | None:
        """du/dtau = -K^-1 dr/dq dq, or None. ``refactor=False`` reuses the last factorisation
        (Newton's, one iterate before convergence: accurate enough for a predictor); so does
        ``refactor=True`` where Newton has just converged here (:meth:`factorised_near_here`)."""
        if (refactor or self._inv is None) and not (self.factorised_near_here()
                                                     or self.ensure_factorised()):
            return None
        if self._points is not None:
            rhs = self.dresidual.vec.FV().NumPy()
            self._points.vector(self._response(2, tangent=False)[3] * dq[:, None], rhs)
        else:
            self.dq.vec.FV().NumPy()[:] = dq
            self.dresidual.Assemble()
            rhs = self.dresidual.vec.FV().NumPy()
        out = -self._inv.solve(rhs)
        return out if np.all(np.isfinite(out)) else None

    def dresidual_matrix(self) -> Any:
        """d residual / d q at the current state as a sparse (ndof x n_ip) scipy matrix:
        column k is the residual's derivative by q at integration point k."""
        import scipy.sparse as sp

        if self._points is not None:
            return self._points.columns(self._response(2, tangent=False)[3])
        if self._dresidual_matrix is None:
            dqt = self.irs.TrialFunction()
            hv = displacement_gradient(self.V.TestFunction(), ngs.x)
            form = ngs.BilinearForm(trialspace=self.irs, testspace=self.V)
            form += ngs.InnerProduct(ngs.CacheCF(self._dP_dq_w) * dqt, hv) * self.dx
            self._dresidual_matrix = form
        form = self._dresidual_matrix
        form.Assemble()
        vals, cols, rows = form.mat.CSR()
        return sp.csr_matrix((np.array(vals), np.array(cols), np.array(rows)),
                             shape=(self.ndof, self.irs.ndof))

    # ------------------------------------------------------------------ diagnostics
    def _at_ip(self, cf: ngs.CoefficientFunction) -> np.ndarray:
        gf = self._scratch_ip
        gf.Set(cf)
        return gf.vec.FV().NumPy().copy()

    def _strain_at_ip(self) -> tuple[np.ndarray, np.ndarray]:
        """(J_e, max principal elastic strain) at every integration point."""
        if self._points is None:
            return self._at_ip(self._Je_cf), self._at_ip(self._strain_cf)
        h, growth = self._point_state()
        Fe = None
        if not self.options.linear:
            Fe = (h + np.asarray(IDENTITY)).T
            Fe[1] /= 1.0 + growth
            Fe[3] /= 1.0 + growth
        return _strain_measures(h.T, Fe, growth, np.sqrt,
                                lambda x, above, below: np.where(x > 0, above, below))

    def diagnostics(self) -> tuple[float, float]:
        """(min J_e, max principal elastic strain) over the integration points."""
        Je, strain = self._strain_at_ip()
        return float(np.min(Je)), float(np.max(strain))

    def peak_strain_location(self) -> tuple[float, float, float]:
        """(max principal elastic strain, its reference R, Z in nm) over the integration
        points: where the network is strained most (docs/referee.md)."""
        strain = self._strain_at_ip()[1]
        k = int(np.argmax(strain))
        return float(strain[k]), float(self.R_ip[k]), float(self.Z_ip[k])

    def field_cfs(self) -> dict[str, ngs.CoefficientFunction]:
        """G_zz, the Cauchy stress (MPa) and J_e of the current state, by name; valid at the
        integration points only (q lives there), e.g. under ``self.dx``."""
        names = ("sigma_rr_mpa", "sigma_zz_mpa", "sigma_rz_mpa", "sigma_tt_mpa")
        return {"G_zz": self._G_cf, **dict(zip(names, self._sigma_cfs, strict=True)),
                "J_e": self._Je_cf}

    def snapshot(self) -> GrowthField:
        """The current state as plain data: vertices, displacement, element means."""
        el = self._ip_element
        n = len(self._triangles)
        count = np.bincount(el, minlength=n)

        def mean(cf: ngs.CoefficientFunction) -> np.ndarray:
            return np.bincount(el, weights=self._at_ip(cf), minlength=n) / count
        disp = np.asarray(self.u(self._vertex_pts))
        return GrowthField(vertex_R_nm=self._vertices[:, 0].copy(),
                           vertex_Z_nm=self._vertices[:, 1].copy(), u_r_nm=disp[:, 0].copy(),
                           u_z_nm=disp[:, 1].copy(), triangles=self._triangles.copy(),
                           G_zz=mean(self._G_cf), sigma_zz_mpa=mean(self._szz_cf),
                           J_e=mean(self._Je_cf))
