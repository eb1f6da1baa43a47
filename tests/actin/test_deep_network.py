"""The network around a membrane of any depth (docs/model.md §12.9): its face and region, and
the forward model against the flat-face model of docs/model.md §7 on a flat meridian."""

import math

import ngsolve as ngs
import numpy as np
import pytest
from tests.actin.deep_faces import gaussian_pit, spherical_pit

from endoforce.actin.deep_body import DeepOptions
from endoforce.actin.deep_face import DeepFace
from endoforce.actin.deep_forward import DeepGrowthModel
from endoforce.actin.deep_mesh import deep_mesh, region_area_nm2
from endoforce.actin.forward import GrowthModel, GrowthOptions, Stop, tanh_profile
from endoforce.params import Params

P = Params()
R_GRID = np.linspace(0.0, P.R_A, 201)


def test_flat_region_is_the_quarter_disk_and_its_mesh_has_its_area():
    """Flat face: the region is docs/model.md §7's quarter disk, pi R_A^2 / 4, by the boundary
    integral (to 1e-9) and by the curved P3 mesh (to 1e-6)."""
    face = DeepFace.flat(P.R_A)
    exact = math.pi * P.R_A ** 2 / 4
    assert region_area_nm2(face) == pytest.approx(exact, rel=1e-9)
    mesh = deep_mesh(face, 2.0, 15.0)
    assert ngs.Integrate(1.0, mesh) == pytest.approx(exact, rel=1e-6)
    assert set(mesh.GetBoundaries()) == {"membrane", "axis", "free"}


def test_cup_region_has_its_closed_form_area_and_the_mesh_converges_to_it():
    """A hemispherical cup of radius a = 30 nm on a tube wall (the face leaves the R_A = 100 nm
    sphere on the wall, at z_exit = sqrt(R_A^2 - a^2)): the region is the quarter disk below
    the pole plus the strip beside the wall, area pi R_A^2 / 4 + int_0^{z_exit}
    (sqrt(R_A^2 - z^2) - a) dz minus the cup's quarter disk pi a^2 / 4 ... above the pole:
    computed in closed form below. The mesh's area converges to it with h."""
    a, R = 30.0, P.R_A
    face = spherical_pit(a)
    # above the pole plane (z from 0 to z_exit, pole at z = 0): sphere minus the cup/wall
    z_exit = math.sqrt(R * R - a * a)
    sphere_part = 0.5 * (z_exit * math.sqrt(R * R - z_exit ** 2) + R * R * math.asin(z_exit / R))
    inside = math.pi * a * a / 4 + a * (z_exit - a)  # the cup's quarter disk, then the wall
    exact = math.pi * R * R / 4 + sphere_part - inside
    assert face.r_nm[-1] == pytest.approx(a, abs=1e-9)
    assert region_area_nm2(face) == pytest.approx(exact, rel=1e-6)
    errors = [abs(ngs.Integrate(1.0, deep_mesh(face, h, 4 * h)) - exact) / exact
              for h in (8.0, 4.0, 2.0)]
    assert errors[-1] < 1e-5
    assert errors[-1] <= errors[0]


def test_footpoints_of_a_cup_lie_on_its_radii():
    """Points at distance d outside the cup's sphere, along its radius at angle phi from the
    axis, have footpoint s = a phi and distance d (to the dense samples' chord error,
    ~1e-6 nm)."""
    a = 30.0
    face = spherical_pit(a)
    phi = np.array([0.0, 0.3, 0.9, 1.4])
    d = np.array([5.0, 12.0, 1.0, 20.0])
    r = (a + d) * np.sin(phi)
    z = a - (a + d) * np.cos(phi)
    s, dist = face.footpoints(r, z)
    assert np.allclose(s, a * phi, atol=1e-4)
    assert np.allclose(dist, d, atol=1e-5)


def test_face_is_refused_inside_the_sphere_or_when_it_reenters():
    s = np.linspace(0.0, 50.0, 51)
    with pytest.raises(ValueError, match="inside the network's sphere"):
        DeepFace.from_meridian(s, s, np.zeros_like(s), np.zeros_like(s), P.R_A)
    # out to r = 120 along z = 0, a half turn of radius 40 up, then back toward the axis
    # along z = 80 to r = 66: it leaves the 110 nm sphere at r = 110 and re-enters it
    s2 = np.linspace(0.0, 300.0, 3001)
    psi = np.clip((s2 - 120.0) / 40.0, 0.0, np.pi)
    r = np.r_[0.0, np.cumsum(np.cos(psi[:-1]) * np.diff(s2))]
    z = np.r_[0.0, np.cumsum(np.sin(psi[:-1]) * np.diff(s2))]
    with pytest.raises(ValueError, match="re-enters"):
        DeepFace.from_meridian(s2, r, z, psi, 110.0)


def test_uniform_growth_on_a_flat_face_is_force_free():
    """q = 2 uniform on the flat face: G = diag(1, 1, 1 + q exp(-Z^2/Z_p^2)) is compatible
    (u_z = int q exp(-Z^2/Z_p^2) dZ), so the face traction vanishes to the discretisation
    error of that profile: below 1e-4 of the baseline peak pull 0.5 MPa (measured 2.2e-6 MPa
    on P3, 2/15 nm)."""
    model = DeepGrowthModel(DeepFace.flat(P.R_A), P, DeepOptions(), r_nm=R_GRID)
    res = model.solve_fixed(lambda rho: np.full_like(rho, 2.0))
    assert np.max(np.abs(res.f_sim_ref_mpa)) < 1e-4 * 0.5


def test_flat_meridian_reproduces_the_flat_face_model_with_slip():
    """On a flat meridian the model is docs/model.md §7's: the tanh profile grown to t = 5
    (peak pull ~0.6 MPa) gives GrowthModel's tractions and state. Spatial and reference
    traction within 1e-3 of the peak (measured 4.5e-4 and 2.1e-4; the meshes differ: netgen
    meshes the mirrored quarter disk), peak pull, max strain, min J_e, the body and the
    added volume within 1e-3."""
    flat = GrowthModel(P, GrowthOptions()).solve(tanh_profile(), Stop(t=5.0), R_GRID)
    deep = DeepGrowthModel(DeepFace.flat(P.R_A), P, DeepOptions(),
                           r_nm=R_GRID).grow(tanh_profile(), Stop(t=5.0))
    peak = float(np.max(np.abs(flat.f_sim_mpa)))
    assert np.max(np.abs(deep.f_sim_mpa - flat.f_sim_mpa)) < 1e-3 * peak
    assert np.max(np.abs(deep.f_sim_ref_mpa - flat.f_sim_ref_mpa)) < 1e-3 * peak
    for name in ("peak_pull_mpa", "max_strain", "min_Je", "added_volume_nm3",
                 "body_volume_nm3"):
        assert getattr(deep, name) == pytest.approx(getattr(flat, name), rel=1e-3), name


def test_flat_meridian_reproduces_the_bonded_flat_face_model_to_its_mesh_error():
    """Bonded, the same growth: the bonded flat model is not mesh-converged at h_face = 2 nm
    (at the tanh step near 50 nm and at the edge, a corner singularity, it changes by up to
    0.11 and 0.6 MPa from 2 to 1 nm). In every band of r the difference of the two models on
    2 nm meshes is at most 1.5 times the flat model's own change to 1 nm (measured: 0.3 to
    1.2 times)."""
    flat = GrowthModel(P, GrowthOptions(face="bonded")).solve(tanh_profile(), Stop(t=5.0),
                                                              R_GRID)
    fine = GrowthModel(P, GrowthOptions(face="bonded", h_face_nm=1.0)).solve(
        tanh_profile(), Stop(t=5.0), R_GRID)
    deep = DeepGrowthModel(DeepFace.flat(P.R_A), P, DeepOptions(face="bonded"),
                           r_nm=R_GRID).grow(tanh_profile(), Stop(t=5.0))
    floor = 1e-3 * float(np.max(np.abs(flat.f_sim_mpa)))
    for lo, hi in [(0, 40), (40, 45), (45, 55), (55, 60), (60, 65), (65, 90), (90, 95),
                   (95, 100)]:
        band = (R_GRID >= lo) & (R_GRID <= hi)
        own = max(float(np.max(np.abs(fine.f_sim_mpa - flat.f_sim_mpa)[band])), floor)
        assert np.max(np.abs(deep.f_sim_mpa - flat.f_sim_mpa)[band]) <= 1.5 * own, (lo, hi)


@pytest.mark.slow
def test_pit_face_is_in_equilibrium_and_its_traction_converges_with_the_mesh():
    """A Gaussian pit 40 nm deep, tanh growth at t = 2: the face tractions carry no net axial
    force (the body's equilibrium, exact on any face: below 1e-9 relative), and the reference
    traction converges with h_face 3 -> 2 -> 1 nm away from the edge: the change to the 1 nm
    solution falls and is below 3 % of the peak at 2 nm (measured 3.4 % and 1.6 %, largest on
    the axis). Within 6 nm of the edge, where the R_A sphere meets the far-field membrane at
    an oblique angle (a corner, docs/model.md §12.9), it does not converge (20 % of the peak)."""
    face = gaussian_pit(40.0)
    out = {}
    for h in (3.0, 2.0, 1.0):
        model = DeepGrowthModel(face, P, DeepOptions(h_face_nm=h))
        out[h] = model.grow(tanh_profile(), Stop(t=2.0))
        assert abs(out[h].net_force_rel) < 1e-9
    ref = out[1.0].f_sim_ref_mpa
    inner = out[1.0].r_nm <= out[1.0].r_nm[-1] - 6.0
    peak = float(np.max(np.abs(ref)))
    err = {h: float(np.max(np.abs(out[h].f_sim_ref_mpa - ref)[inner])) / peak
           for h in (3.0, 2.0)}
    assert err[2.0] < err[3.0]
    assert err[2.0] < 0.03


@pytest.mark.parametrize(("face", "linearised_gap_nm"),
                         [(gaussian_pit(40.0), 1.46), (spherical_pit(30.0), 0.149)],
                         ids=["gaussian-40", "cup-30"])
def test_slipping_face_stays_on_a_curved_membrane(face, linearised_gap_nm):
    """The slip condition is exact (docs/model.md §12.9): tanh growth at t = 2 slides the face
    by 13-14 nm along a curved membrane, and every face sample stays on it to below 1e-3 nm
    (measured 1e-4 and 2e-4 nm, the weak condition's quadrature error), where the condition
    linearised at the reference face (u·n = 0) left it by ``linearised_gap_nm``. The face's
    tractions, along the membrane normal where each point now is, carry no net axial force
    (below 1e-9)."""
    model = DeepGrowthModel(face, P, DeepOptions(face="slip"))
    res = model.grow(tanh_profile(), Stop(t=2.0))
    fs = model.spatial(res.state.u)
    assert np.max(np.abs(fs["s_x_nm"] - fs["s_nm"])) > 10.0  # it does slide
    assert np.max(np.abs(fs["gap_nm"])) < 1e-3 < 1e-2 * linearised_gap_nm
    assert abs(res.net_force_rel) < 1e-9


def test_slip_tangent_is_the_derivative_of_its_residual():
    """At a slid state on the 40 nm pit (f_n up to ~1 MPa), the tangent with the curvature
    term f_n grad^2 g applied to a random direction equals central differences of the residual
    to 1e-6 of its size (measured 2e-10; 1.5e-4 without the curvature term): Newton on the
    exact slip condition is quadratic."""
    model = DeepGrowthModel(gaussian_pit(40.0), P, DeepOptions(face="slip"))
    res = model.grow(tanh_profile(), Stop(t=2.0))
    body, w, a = model.body, res.state.u, res.state.q
    dw = np.random.default_rng(3).standard_normal(body.ndof) * body.free
    h = 1e-4 / np.max(np.abs(dw))
    fd = (body.residual(w + h * dw, a) - body.residual(w - h * dw, a)) / (2 * h)
    exact = body.tangent(w, a) @ dw
    free = body.free
    assert np.linalg.norm((exact - fd)[free]) < 1e-6 * np.linalg.norm(exact[free])


@pytest.mark.parametrize("face", ["bonded", "slip"])
def test_deep_factorisation_solves_the_saddle_system_as_superlu_does(face):
    """The body's factorisation (one fill-reducing order for the body, threshold pivoting,
    ``factor.OrderedFactor``) solves the tangent's saddle system (its multiplier block is zero)
    at two grown states as SuperLU's own ordering does, to 1e-10 of the solution (rounding:
    measured ~1e-13), and the kept factorisation is the one of the state asked for."""
    import scipy.sparse.linalg as spla

    model = DeepGrowthModel(gaussian_pit(10.0), P, DeepOptions(face=face, h_face_nm=4.0))
    body, free = model.body, model.body.free
    rhs = np.random.default_rng(5).standard_normal(int(free.sum()))
    for t in (0.5, 1.0):
        res = model.grow(tanh_profile(), Stop(t=t))
        w, a = res.state.u, res.state.q
        exact = spla.splu(body.tangent(w, a)[free][:, free].tocsc()).solve(rhs)
        x = body.factorise(w, a).solve(rhs)
        assert np.max(np.abs(x - exact)) < 1e-10 * np.max(np.abs(exact))
        assert body.factorise(w, a) is body.factorise(w, a)


def test_a_warm_path_cut_more_than_allowed_fails_and_one_within_it_is_unchanged():
    """A warm-started solve whose growth path cuts its step more often than ``warm_max_cuts``
    fails early, saying so (the deep fit then regrows from no growth, docs/model.md §12.9);
    a cap the path stays within changes nothing (the same state, bitwise), and a solve from no
    growth is never capped. On a coarse P2 mesh of the 40 nm pit, q = 8 / (1 + exp((rho -
    35)/6)) from no growth in one warm jump: its path cuts the step once (measured)."""
    from endoforce.actin.result import GrowthConvergenceError

    model = DeepGrowthModel(gaussian_pit(40.0), P, DeepOptions(h_face_nm=4.0, h_far_nm=30.0,
                                                               order=2),
                            r_nm=np.linspace(0.0, 60.0, 81))

    def q(rho):
        return 8.0 / (1.0 + np.exp((rho - 35.0) / 6.0))
    zero = model.solve_fixed(lambda rho: 0.0 * rho)
    free = model.solve_fixed(q, zero)
    assert free.failed_steps >= 1
    within = model.solve_fixed(q, zero, warm_max_cuts=free.failed_steps)
    assert np.array_equal(within.state.u, free.state.u)
    assert within.failed_steps == free.failed_steps
    with pytest.raises(GrowthConvergenceError, match=f"more than the {free.failed_steps - 1} "
                                                     "allowed"):
        model.solve_fixed(q, zero, warm_max_cuts=free.failed_steps - 1)
    cold = model.solve_fixed(q, None, warm_max_cuts=0)
    assert cold.min_Je == pytest.approx(free.min_Je, rel=1e-6)
