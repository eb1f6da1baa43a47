"""Reference meshes of the actin network (docs/model.md §7), built with netgen/OCC.

Coordinates: NGSolve's x is the reference radius R, y the reference depth Z (distance from the
membrane into the cell), both in nm. Boundary names used by the forward model:

- ``membrane``: the face Z = 0 (u_z = 0; u_r free, or 0 with ``GrowthOptions.face =
  "bonded"``; the traction is recovered there),
- ``axis``: R = 0 (u_r = 0),
- ``free``: the curved cytosolic surface R^2 + Z^2 = R_A^2 (traction free),
- ``top`` (block meshes only): a second plate Z = H with u_z = 0.
"""

from __future__ import annotations

import ngsolve as ngs
from netgen.occ import OCCGeometry, WorkPlane


def hemisphere_mesh(R_A_nm: float, h_face_nm: float, h_far_nm: float, grading: float = 0.3,
                    curve_order: int = 2) -> ngs.Mesh:
    """Quarter disk R^2 + Z^2 <= R_A^2, R, Z >= 0: fine (h_face) on the membrane, graded out.

    ``grading`` is netgen's size-growth rate (0..1, smaller = slower growth toward h_far);
    ``curve_order`` the polynomial order of the curved geometry (>= the FE order is sensible).
    """
    if not 0 < h_face_nm <= h_far_nm:
        raise ValueError(f"need 0 < h_face_nm={h_face_nm} <= h_far_nm={h_far_nm}")
    wp = WorkPlane()
    wp.MoveTo(0, 0).LineTo(R_A_nm, 0, name="membrane")
    # the quarter circle leaves (R_A, 0) heading up (+Z) and ends at (0, R_A)
    wp.ArcTo(0, R_A_nm, (0, 1), name="free").LineTo(0, 0, name="axis")
    return region_mesh(wp, h_face_nm, h_far_nm, grading, curve_order)


def region_mesh(wp: WorkPlane, h_face_nm: float, h_far_nm: float, grading: float,
                curve_order: int) -> ngs.Mesh:
    """The mesh of the closed region drawn by ``wp``: ``h_face_nm`` on its ``membrane`` edges,
    graded to ``h_far_nm``, the boundary curved to ``curve_order``."""
    face = wp.Face()
    for edge in face.edges:
        if edge.name == "membrane":
            edge.maxh = h_face_nm
    mesh = ngs.Mesh(OCCGeometry(face, dim=2).GenerateMesh(maxh=h_far_nm, grading=grading))
    if curve_order > 1:
        mesh.Curve(curve_order)
    return mesh


def block_mesh(width_nm: float, height_nm: float, h_nm: float) -> ngs.Mesh:
    """Rectangle 0 <= R <= width, 0 <= Z <= height with boundaries axis/membrane/free/top."""
    wp = WorkPlane()
    wp.MoveTo(0, 0).LineTo(width_nm, 0, name="membrane").LineTo(width_nm, height_nm, name="free")
    wp.LineTo(0, height_nm, name="top").LineTo(0, 0, name="axis")
    return ngs.Mesh(OCCGeometry(wp.Face(), dim=2).GenerateMesh(maxh=h_nm))
