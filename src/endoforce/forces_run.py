"""The result of the forces stage, ``endoforce forces`` (docs/model.md §2-§6 and §12): the one
balance, where its membrane came from, and the files it writes."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from endoforce.background import Job, Worker, background, draw_now, job
from endoforce.membrane import coat_variants
from endoforce.profile import PSI_FIT_MAX_NM, MeanProfile, psi_polynomial_shape
from endoforce.results import Progress, Status, quiet, worst_status, write_with_summary

if TYPE_CHECKING:
    from endoforce.balance import ForceBalance
    from endoforce.meridian.ingest import MeanMeridian
    from endoforce.meridian.stage import Bands


@dataclass(frozen=True)
class ForcesRun:
    """The forces stage of a command: the balance, where its membrane came from, its figures.

    ``balance`` is the one balance of docs/model.md §6 and §12 (a graph's or any meridian's).
    The membrane came from the Gaussian of the parameters, from the Gaussian fit of traced
    halves (``mean_profile``, docs/model.md §2) or from the arc-length spline of traced halves
    of any depth (``meridian_fit``, §12.1). ``bands`` are the bootstrap bands over the halves.
    ``spring`` is the spring-bed balance on the same graph, drawn next to the continuum wall's
    f_A in forces.png (None when the wall is the spring bed or figures are off).
    """

    balance: ForceBalance
    mean_profile: MeanProfile | None = None
    meridian_fit: MeanMeridian | None = None
    bands: Bands | None = None
    profile_files: tuple[str, ...] = ()
    selection: str | None = None
    fm_from: str = "gaussian"
    poly_fit_max_nm: float = PSI_FIT_MAX_NM
    spring: ForceBalance | None = None
    elapsed_s: float = 0.0

    @property
    def is_graph(self) -> bool:
        """True when the membrane is a graph w(r) (the paper's figures apply)."""
        return self.balance.shape is not None

    @property
    def status(self) -> Status:
        """Worst of the balance, the profile fit and (stopped) any failed bootstrap draw."""
        parts = [self.balance.status]
        for fit in (self.mean_profile, self.meridian_fit):
            if fit is not None:
                parts.append(fit.status)
        if self.bands is not None and self.bands.n_failed:
            parts.append(Status.STOPPED)
        return worst_status(*parts)

    def summary(self) -> dict[str, Any]:
        """summary.json of ``endoforce forces`` (docs/model.md §10)."""
        out = self.balance.summary()
        out["forces_status"] = str(self.status)
        out["forces_elapsed_s"] = self.elapsed_s
        out["f_M_from"] = self.fm_from
        if self.profile_files:
            out["profiles"] = list(self.profile_files)
            out["selection"] = self.selection or "all"
        if self.mean_profile is not None:
            mean = self.mean_profile
            out.update(profile_fit="gaussian", halves_used=len(mean.halves),
                       skipped_contours=[str(s) for s in mean.skipped],
                       profile_fit_status=str(mean.status),
                       profile_fit_rms_nm=mean.fit_rms_nm)
        if self.meridian_fit is not None:
            fit = self.meridian_fit.summary()
            out.update(profile_fit="spline", halves_used=fit["n_halves"],
                       skipped_contours=[str(s) for s in self.meridian_fit.skipped],
                       profile_fit_status=fit["status"],
                       profile_fit_rms_nm=fit["rms_residual_nm"],
                       profile_fit_smoothing_nm2=fit["smoothing_nm2"],
                       profile_s_end_nm=fit["s_end_nm"])
        if self.bands is not None:
            out.update(self.bands.summary())
        out["params"] = out.pop("params")  # last, as before
        return out

    def write(self, out_dir: str | Path, *, figures: bool = True, vtk: bool = False,
              progress: Progress = quiet) -> list[Path]:
        """Every file of ``endoforce forces``: :meth:`write_files` and summary.json; the
        figures are drawn by two background processes while the rest is written."""
        with background(figures, processes=2) as worker:
            return write_with_summary(self, out_dir, figures=figures, vtk=vtk,
                                      progress=progress, worker=worker)

    def columns(self) -> dict[str, Any]:
        """forces.csv's columns (docs/model.md §10)."""
        return self.balance.columns()

    def write_files(self, out_dir: str | Path, *, figures: bool = True, vtk: bool = False,
                    progress: Progress = quiet, worker: Worker | None = None) -> list[Path]:
        """forces.csv; with ``figures`` profile.png, coat_force.png, forces.png (graphs) or
        meridian_profile.png and forces_along_s.png (any depth), and membrane_force.png (by
        ``worker``, possibly in the background: see :mod:`endoforce.background`; None: the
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
        plots, deep = "endoforce.plots", "endoforce.meridian.figures"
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
                jobs.append(job(f"{deep}:meridian_fit_figure", self.meridian_fit,
                                path=out / "meridian_profile.png"))
            jobs.append(job(f"{deep}:forces_along_s_figure", b,
                            path=out / "forces_along_s.png"))
        jobs.append(job(f"{deep}:membrane_force_figure", b, path=out / "membrane_force.png"))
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
        any other meridian (the wall there is solved on the membrane's envelope)."""
        if not self.is_graph:
            progress("vtk: the wall's .vtu files are written for graph profiles only")
            return []
        wall = self.balance.wall
        if wall is None or wall.model != "continuum":
            name = "no" if wall is None else f"the {wall.model}"
            progress(f"vtk: {name} wall has no finite-element fields; no wall .vtu")
            return []
        from endoforce.wall.vtk import write_wall_vtk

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
