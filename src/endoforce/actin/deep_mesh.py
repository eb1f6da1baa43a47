"""Reference mesh of the network around a membrane of any depth (docs/model.md §12.9), netgen/OCC.

The region is the part of the ball of radius R_A about the pole on the cytoplasm side of the
face (``deep_face.DeepFace``): bounded by the axis from the pole down to z_pole - R_A, the
sphere from there to where the face leaves it, and the face back to the pole. On a flat
membrane it is docs/model.md §7's quarter disk, mirrored to z <= 0 (NGSolve's x is r, y is z,
nm; the face is a spline through its points). Boundary names as ``mesh.py``'s:
``membrane`` (the face), ``axis`` (r = 0) and ``free`` (the sphere, traction free).
"""

from __future__ import annotations

import math

import ngsolve as ngs
import numpy as np
from netgen.occ import WorkPlane, gp_Pnt2d, gp_Vec2d

from endoforce.actin.deep_face import DeepFace
from endoforce.actin.mesh import region_mesh


def deep_mesh(face: DeepFace, h_face_nm: float, h_far_nm: float, grading: float = 0.3,
              curve_order: int = 3, spline_spacing_nm: float | None = None) -> ngs.Mesh:
    """The network's region (module docstring): ``h_face_nm`` on the face, graded to
    ``h_far_nm``; the face interpolated through points ``spline_spacing_nm`` apart (default
    h_face / 2) with its tangents at both ends, the boundary curved to ``curve_order``."""
    if not 0 < h_face_nm <= h_far_nm:
        raise ValueError(f"need 0 < h_face_nm={h_face_nm} <= h_far_nm={h_far_nm}")
    R_A, z0 = face.R_A_nm, face.pole_z_nm
    spacing = spline_spacing_nm or h_face_nm / 2
    n = max(int(math.ceil(face.length_nm / spacing)), 4) + 1
    s = np.linspace(face.length_nm, 0.0, n)  # from the exit point back to the pole
    r, z = face.position(s)
    r[-1] = 0.0
    r_exit, z_exit = float(r[0]), float(z[0])
    wp = WorkPlane()
    wp.MoveTo(0.0, z0).LineTo(0.0, z0 - R_A, name="axis")
    # the sphere leaves the axis bottom heading +r and runs counterclockwise to the exit point
    wp.ArcTo(r_exit, z_exit, gp_Vec2d(1.0, 0.0), name="free")
    end_tr, end_tz = np.cos(face.psi[-1]), np.sin(face.psi[-1])
    points = [gp_Pnt2d(float(a), float(b)) for a, b in zip(r[1:], z[1:], strict=True)]
    tangents = {0: gp_Vec2d(-end_tr, -end_tz), len(points): gp_Vec2d(-1.0, 0.0)}
    wp.Spline(points, tangents=tangents, name="membrane")
    return region_mesh(wp, h_face_nm, h_far_nm, grading, curve_order)


def region_area_nm2(face: DeepFace) -> float:
    """Area of the region in the (r, z) half plane, nm^2, by Green's theorem on its boundary
    (counterclockwise: the axis contributes nothing, the arc in closed form, the face's
    Hermite curve by Simpson's rule): the tests' reference for the mesh."""
    from scipy.integrate import simpson

    R_A, z0 = face.R_A_nm, face.pole_z_nm
    s = np.linspace(0.0, face.length_nm, 20001)
    r, z = face.position(s)
    n_r, n_z = face.normal(s)  # the tangent is (n_z, -n_r)
    a0, a1 = -math.pi / 2, math.atan2(z[-1] - z0, r[-1])
    # 1/2 int (r dz - z dr) on r = R cos a, z = z0 + R sin a
    arc = 0.5 * (R_A * R_A * (a1 - a0) - z0 * R_A * math.cos(a1))
    curve = -0.5 * simpson(r * (-n_r) - z * n_z, x=s)  # traversed from the exit to the pole
    return float(arc + curve)


__all__ = ["deep_mesh", "region_area_nm2"]
