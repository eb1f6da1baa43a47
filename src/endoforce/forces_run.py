"""The result of the forces stage, ``endoforce forces`` (docs/model.md §2-§6 and §12):
the §6 balance of a graph, or the any-depth balance of §12, and the files they write."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from endoforce.background import Job, Worker, background, draw_now, job
from endoforce.balance import ForceBalance, forces_columns, write_columns_csv
from endoforce.membrane import coat_variants
from endoforce.profile import PSI_FIT_MAX_NM, MeanProfile, psi_polynomial_shape
from endoforce.results import Progress, Status, quiet, worst_status, write_with_summary

if TYPE_CHECKING:
    from endoforce.meridian.stage import MeridianRun

#: Keys of the any-depth balance that a graph's summary.json gains (docs/model.md §10, §12.7).
ANY_DEPTH_KEYS = ("depth_nm", "neck_radius_nm", "F_axial_pN", "F_axial_res_pN",
                  "force_direction", "coat", "coat_along")
#: forces.csv columns that a graph's file gains from the any-depth balance on the same grid.
ANY_DEPTH_COLUMNS = ("s_nm", "z_nm", "psi_rad", "f_A_n_mpa", "f_A_z_mpa", "f_A_t_mpa",
                     "lambda_pn_per_nm", "F_mem_pN")


@dataclass(frozen=True)
class ForcesRun:
    """The forces stage of a command: the balance, where its profile came from, its figures.

    A graph profile with the paper's options (flat coat, normal force, a wall) has the §6
    ``balance`` and, on the same grid, the any-depth balance of §12 in ``any_depth`` (its extra
    columns and numbers). Any other membrane (one that folds back, ``--wall none``, the full
    coat, the axial direction) has ``balance = None`` and only ``any_depth``.
    ``spring`` is the spring-bed balance on the same profile, drawn next to the continuum
    wall's f_A in forces.png (None when the wall is the spring bed or figures are off).
    """

    balance: ForceBalance | None
    mean_profile: MeanProfile | None = None
    profile_files: tuple[str, ...] = ()
    selection: str | None = None
    fm_from: str = "gaussian"
    poly_fit_max_nm: float = PSI_FIT_MAX_NM
    spring: ForceBalance | None = None
    elapsed_s: float = 0.0
    any_depth: MeridianRun | None = None

    @property
    def status(self) -> Status:
        """The balance's status, or stopped when the profile fit hit a bound."""
        parts = [] if self.balance is None else [self.balance.status]
        if self.any_depth is not None:
            parts.append(self.any_depth.status)
        if self.mean_profile is not None:
            parts.append(self.mean_profile.status)
        return worst_status(*parts)

    def summary(self) -> dict[str, Any]:
        """summary.json of ``endoforce forces`` (docs/model.md §10)."""
        if self.balance is None:
            out = self.any_depth.summary()
        else:
            out = self.balance.summary()
            if self.any_depth is not None:
                extra = self.any_depth.summary()
                out.update({k: extra[k] for k in ANY_DEPTH_KEYS})
                out.update({k: v for k, v in extra.items() if k.startswith("bands_")
                            or k.endswith("_band_pN")})
        out["forces_status"] = str(self.status)
        out["forces_elapsed_s"] = self.elapsed_s
        out["f_M_from"] = self.fm_from
        if self.mean_profile is not None:
            out["profiles"] = list(self.profile_files)
            out["selection"] = self.selection or "all"
            out["halves_used"] = len(self.mean_profile.halves)
            out["skipped_contours"] = [str(s) for s in self.mean_profile.skipped]
            out["profile_fit_status"] = str(self.mean_profile.status)
        elif self.profile_files:
            out["selection"] = self.selection or "all"
        return out

    def write(self, out_dir: str | Path, *, figures: bool = True, vtk: bool = False,
              progress: Progress = quiet) -> list[Path]:
        """Every file of ``endoforce forces``: :meth:`write_files` and summary.json; the
        figures are drawn by two background processes while the rest is written."""
        with background(figures, processes=2) as worker:
            return write_with_summary(self, out_dir, figures=figures, vtk=vtk,
                                      progress=progress, worker=worker)

    def columns(self) -> dict[str, Any]:
        """forces.csv's columns (docs/model.md §10): the §6 ones on a graph's r grid with the
        any-depth ones added, or the any-depth ones along s."""
        if self.balance is None:
            return self.any_depth.balance.columns()
        cols = forces_columns(self.balance)
        if self.any_depth is not None:
            deep = self.any_depth.balance.columns()
            cols.update({k: deep[k] for k in ANY_DEPTH_COLUMNS})
        return cols

    def write_files(self, out_dir: str | Path, *, figures: bool = True, vtk: bool = False,
                    progress: Progress = quiet, worker: Worker | None = None) -> list[Path]:
        """forces.csv; with ``figures`` profile.png, coat_force.png, forces.png (graphs) or
        meridian_profile.png and forces_along_s.png (any depth), and membrane_force.png (by
        ``worker``, possibly in the background: see :mod:`endoforce.background`; None: the
        enclosing background block's, else here); with ``vtk`` the wall's ParaView files
        (:meth:`write_vtk`)."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = [write_columns_csv(self.columns(), out / "forces.csv")]
        if figures:
            paths += draw_now(self.figure_jobs(out), worker)
        if vtk:
            paths += self.write_vtk(out, progress=progress)
        return paths

    def figure_jobs(self, out: Path) -> list[Job]:
        """The stage's figures as drawing jobs (matplotlib is imported only to draw them, and
        the drawing process needs no scipy: the curves that take it are computed here)."""
        plots, deep = "endoforce.plots", "endoforce.meridian.figures"
        jobs = []
        if self.balance is not None:
            b = self.balance
            others = [("$f_A$ spring bed", self.spring)] if self.spring is not None else []
            # The curves that take scipy are computed here, so the drawing process need not
            # import it (docs/architecture.md, "Drawing without scipy"). In this order two
            # processes split the figures evenly: forces.png (the dearest) and coat_force.png
            # in one, profile.png and membrane_force.png in the other.
            psi = psi_polynomial_shape(b.shape, self.mean_profile, self.poly_fit_max_nm).curve_nm
            jobs += [job(f"{plots}:forces_figure", b, others, path=out / "forces.png"),
                     job(f"{plots}:coat_figure", b, coat_variants(b.shape, b.params, b.r_nm[1:]),
                         path=out / "coat_force.png"),
                     job(f"{plots}:profile_figure", b.shape, self.mean_profile,
                         self.poly_fit_max_nm, psi, path=out / "profile.png")]
        else:
            if self.any_depth.mean is not None:
                jobs.append(job(f"{deep}:meridian_fit_figure", self.any_depth.mean,
                                path=out / "meridian_profile.png"))
            jobs.append(job(f"{deep}:forces_along_s_figure", self.any_depth.balance,
                            path=out / "forces_along_s.png"))
        if self.any_depth is not None:
            jobs.append(job(f"{deep}:membrane_force_figure", self.any_depth.balance,
                            path=out / "membrane_force.png"))
        # the figures of a graph and membrane_force.png have fixed margins (one draw each,
        # endoforce.plots.fixed_margins); the other any-depth ones are saved to a tight box,
        # which takes in every label without a layout engine
        fixed = {"forces.png", "coat_force.png", "profile.png", "membrane_force.png"}
        return [j if j.path.name in fixed else replace(j, save_kwargs={"bbox_inches": "tight"})
                for j in jobs]

    def write_vtk(self, out_dir: str | Path, *, progress: Progress = quiet) -> list[Path]:
        """wall_membrane.vtu and wall_cell_wall.vtu: displacement and stress of both bodies of
        the continuum wall at the balanced state (docs/model.md §10, "ParaView export"); the
        spring bed has no finite-element fields, so nothing is written for it, and neither on
        the any-depth path (the wall there is solved on the membrane's envelope)."""
        if self.balance is None:
            progress("vtk: the wall's .vtu files are written for graph profiles only")
            return []
        wall = self.balance.wall
        if wall.model != "continuum":
            progress(f"vtk: the {wall.model} wall has no finite-element fields; no wall .vtu")
            return []
        from endoforce.wall.vtk import write_wall_vtk

        paths, check = write_wall_vtk(self.balance.shape, self.balance.params, wall, out_dir)
        progress(f"vtk: {', '.join(p.name for p in paths)}; recovered wall sigma_zz on the "
                 f"contact face carries the turgor force to {check.face_force_rel:.1e}")
        return paths
