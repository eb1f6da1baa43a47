"""ParaView file of a solved growth state: actin.vtu (docs/model.md §7, §10 "ParaView export").

A :class:`~endoforce.actin.result.GrowthResult` is plain data; its ``state`` (the displacement
dofs and q at the integration points) is loaded into a :class:`GrowthModel` rebuilt for the same
params and options, and the fields are evaluated there. Why not the ``GrowthField`` snapshot: it
keeps element means only (one value per triangle, P0), while the model gives the P``order``
displacement and the stress at every integration point.

The stress, G_zz and J_e depend on q, which lives at the integration points only, so they are
projected per element onto discontinuous P``k`` polynomials (k the element order), with the
model's own integration rule, exact for that projection: the value at each integration point is
the one the solve used, up to the projection's fitting of the P``k`` polynomial through them.
The displacement is the P``order`` solution itself.
"""

from __future__ import annotations

from pathlib import Path

import ngsolve as ngs

from endoforce.actin.forward import GrowthModel
from endoforce.actin.options import GrowthOptions
from endoforce.actin.result import GrowthResult
from endoforce.app.vtu import write_vtu
from endoforce.params import Params

#: The point fields of actin.vtu.
ACTIN_VTK_FIELDS = ("displacement_nm", "G_zz", "sigma_rr_mpa", "sigma_zz_mpa", "sigma_rz_mpa",
                    "sigma_tt_mpa", "J_e")


def write_actin_vtk(result: GrowthResult, params: Params, options: GrowthOptions,
                    path: str | Path) -> Path:
    """Write the growth state ``result`` as a .vtu file on the reference mesh.

    Parameters
    ----------
    result : a solved state with its ``state`` (warm-start arrays).
    params, options : those of the model that solved it (the discretisation must be identical;
        the model refuses a state of another one).
    path : the file (``actin.vtu``).

    Returns
    -------
    The path written.

    The mesh is the reference quarter disk in the (R, Z) plane, Z the depth into the cell and
    the membrane face Z = 0 (docs/model.md §7); ``displacement_nm`` = (u_r, u_z, 0), so
    ParaView's Warp By Vector with it shows the deformed network. Stresses are Cauchy, MPa.
    """
    if result.state is None:
        raise ValueError("this GrowthResult has no state to write (a model without one)")
    model = GrowthModel(params, options)
    model.load_state(result)
    body = model.fe_body()
    k = min(options.order, options.quadrature or options.order)
    Q = ngs.L2(body.mesh, order=k)
    trial, test = Q.TnT()
    mass = ngs.BilinearForm(trial * test * body.dx).Assemble()
    inverse = mass.mat.Inverse(inverse="sparsecholesky")
    u = body.u
    fields: dict[str, ngs.CoefficientFunction] = {"displacement_nm": ngs.CF((u[0], u[1], 0.0))}
    with body.threads():
        for name, cf in body.field_cfs().items():
            load = ngs.LinearForm(cf * test * body.dx).Assemble()
            gf = ngs.GridFunction(Q)
            gf.vec.data = inverse * load.vec
            fields[name] = gf
    return write_vtu(body.mesh, fields, path, subdivision=max(options.order - 1, 0))
