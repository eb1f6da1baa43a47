"""The result of the forces stage, ``endoforce forces`` (docs/model.md §2-§6 and §12): the one
balance, where its membrane came from, and the files it writes."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from endoforce.app.background import Job, Worker, background, draw_now, job
from endoforce.forces.membrane import coat_variants
from endoforce.forces.profile import psi_polynomial_shape
from endoforce.forces.stage import ForcesResult
from endoforce.results import Progress, quiet, write_with_summary

if TYPE_CHECKING:
    from endoforce.forces.balance import ForceBalance


@dataclass(frozen=True)
class ForcesRun(ForcesResult):
    """The forces stage of a command (:class:`endoforce.forces.stage.ForcesResult`) and the
    files it writes: forces.csv, summary.json and the figures."""

    @classmethod
    def of(cls, result: ForcesResult) -> ForcesRun:
        """The stage of ``result`` (the same data)."""
        return cls(**{f.name: getattr(result, f.name) for f in fields(ForcesResult)})

    def write(self, out_dir: str | Path, *, figures: bool = True, vtk: bool = False,
              progress: Progress = quiet) -> list[Path]:
        """Every file of ``endoforce forces``: :meth:`write_files` and summary.json; the
        figures are drawn by two background processes while the rest is written."""
        with background(figures, processes=2) as worker:
            return write_with_summary(self, out_dir, figures=figures, vtk=vtk,
                                      progress=progress, worker=worker)

    def write_files(self, out_dir: str | Path, *, figures: bool = True, vtk: bool = False,
                    progress: Progress = quiet, worker: Worker | None = None) -> list[Path]:
        """forces.csv; with ``figures`` profile.png, coat_force.png, forces.png (graphs) or
        meridian_profile.png and forces_along_s.png (any depth), and membrane_force.png (by
        ``worker``, possibly in the background: see :mod:`endoforce.app.background`; None: the
        enclosing background block's, else here); with ``vtk`` the wall's ParaView files
        (:meth:`write_vtk`)."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = [write_forces_csv(self.balance, out / "forces.csv")]
        if figures:
            paths += draw_now(self.figure_jobs(out), worker)
        if vtk:
            paths += self.write_vtk(out, progress=progress)
        return paths

    def figure_jobs(self, out: Path) -> list[Job]:
        """The stage's figures as drawing jobs (matplotlib is imported only to draw them, and
        the drawing process needs no scipy: the curves that take it are computed here)."""
        plots, deep = "endoforce.app.plots", "endoforce.app.meridian_figures"
        b = self.balance
        jobs = []
        if self.is_graph:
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
            if self.meridian_fit is not None:
                fit = self.meridian_fit
                jobs.append(job(f"{deep}:meridian_fit_figure", fit.meridian, fit.halves,
                                str(fit.status), fit.rms_residual_nm,
                                path=out / "meridian_profile.png"))
            jobs.append(job(f"{deep}:forces_along_s_figure", b,
                            path=out / "forces_along_s.png"))
        jobs.append(job(f"{deep}:membrane_force_figure", b, None, str(self.status),
                        path=out / "membrane_force.png"))
        # the figures of a graph and membrane_force.png have fixed margins (one draw each,
        # endoforce.app.plots.fixed_margins); the other any-depth ones are saved to a tight box,
        # which takes in every label without a layout engine
        fixed = {"forces.png", "coat_force.png", "profile.png", "membrane_force.png"}
        return [j if j.path.name in fixed else replace(j, save_kwargs={"bbox_inches": "tight"})
                for j in jobs]

    def write_vtk(self, out_dir: str | Path, *, progress: Progress = quiet) -> list[Path]:
        """wall_membrane.vtu and wall_cell_wall.vtu: displacement and stress of both bodies of
        the continuum wall at the balanced state (docs/model.md §10, "ParaView export"); the
        spring bed has no finite-element fields, so nothing is written for it, and neither on
        any other meridian (the wall there is solved on the membrane's envelope)."""
        if not self.is_graph:
            progress("vtk: the wall's .vtu files are written for graph profiles only")
            return []
        wall = self.balance.wall
        if wall is None or wall.model != "continuum":
            name = "no" if wall is None else f"the {wall.model}"
            progress(f"vtk: {name} wall has no finite-element fields; no wall .vtu")
            return []
        from endoforce.app.wall_vtk import write_wall_vtk

        paths, check = write_wall_vtk(self.balance.shape, self.balance.params, wall, out_dir)
        progress(f"vtk: {', '.join(p.name for p in paths)}; recovered wall sigma_zz on the "
                 f"contact face carries the turgor force to {check.face_force_rel:.1e}")
        return paths


def write_columns_csv(columns: dict[str, Any], path: str | Path) -> Path:
    """A CSV of equal-length numeric columns, header = their names (NaN written as nan)."""
    import numpy as np

    path = Path(path)
    np.savetxt(path, np.column_stack(list(columns.values())), delimiter=",", fmt="%.10g",
               comments="", header=",".join(columns))
    return path


def write_forces_csv(balance: ForceBalance, path: str | Path) -> Path:
    """forces.csv of a balance, with the docs/model.md §10 columns."""
    return write_columns_csv(balance.columns(), path)
