"""The stages of a job, one function per command (docs/architecture.md, "Pipeline").

:func:`forces` (``endoforce forces``), :func:`growth` (``endoforce growth``) and
:func:`inversion` (``endoforce invert``); :func:`endoforce.pipeline.run` chains them into
``endoforce run``. Each returns a frozen result with the common vocabulary of
:mod:`endoforce.results` (``status``, ``elapsed_s``, ``summary()``) and ``write(out_dir)``, which
writes the files of its command. The ``summary()`` of a result is the only definition of that
command's ``summary.json`` (docs/model.md §10). With ``out_dir`` the files are written as soon
as a stage finishes, so a later failure loses nothing computed.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from endoforce.background import figures_beside
from endoforce.balance import compute_forces, forces_grid
from endoforce.forces_run import ForcesRun, write_forces_csv
from endoforce.params import Params
from endoforce.profile import PSI_FIT_MAX_NM
from endoforce.results import Progress, Status, quiet, worst_status, write_with_summary

if TYPE_CHECKING:
    from endoforce.actin.options import GrowthOptions, Stop
    from endoforce.actin.result import GrowthResult
    from endoforce.inverse import InversionOptions, InversionResult

def inversion_summary(fit: InversionResult) -> dict[str, Any]:
    """The fit's summary() keys as they appear in a command's summary.json: its elapsed time
    as ``inversion_elapsed_s`` (``status`` is the command's)."""
    out = fit.summary()
    out["inversion_elapsed_s"] = out.pop("elapsed_s")
    out["inversion_status"] = out.pop("status")
    return out


@contextmanager
def _naming(files: Sequence[str | Path] | None) -> Iterator[None]:
    """An input error about traced profile ``files`` that does not name them (the mean profile
    is too short, its forces have no R_W, ...) gets their names in front, so the user knows
    which input it is about."""
    try:
        yield
    except ValueError as exc:
        from endoforce.tracings import ProfileError

        names = [str(f) for f in files or ()]
        if not names or any(n in str(exc) for n in names):
            raise
        what = "" if isinstance(exc, ProfileError) else "mean profile: "
        raise ProfileError(f"{', '.join(names)}: {what}{exc}") from exc


# --------------------------------------------------------------------------- forces stage


@figures_beside(processes=2)
def forces(params: Params | None = None, *, profiles: Sequence[str | Path] | None = None,
           selection: str | None = None, voxel_nm: float | None = None,
           wall: str = "continuum", membrane_form: str = "full", fm_from: str = "gaussian",
           poly_fit_max_nm: float = PSI_FIT_MAX_NM, spring_comparison: bool = True,
           coat: str = "flat", force_direction: str = "normal", coat_along: str = "arc",
           profile_fit: str = "auto", bands: int = 0, seed: int = 0,
           wall_options: dict[str, Any] | None = None, out_dir: str | Path | None = None,
           figures: bool = True, vtk: bool = False, progress: Progress = quiet,
           halves: Sequence[int] | None = None, include_membrane: bool = True,
           include_coat: bool = True) -> ForcesRun:
    """Required actin force from a profile: ``endoforce forces`` (docs/model.md §2–6, §12).

    The paper's stage (a graph, flat coat, normal direction, a wall) runs §2-§6 and adds the
    §12 columns and numbers on the same grid; anything else runs §12 alone.

    Parameters
    ----------
    params : model parameters (default the baseline).
    profiles, selection, voxel_nm : traced profile files, the named selection of halves and the
        voxel size of IMOD coordinates, nm. Default: the Gaussian of ``params``.
    wall : "continuum" (FE contact), "spring" (spring bed) or "none" (wall-free cells).
    membrane_form : "full" shape equation or the paper's eq. 2 ("paper").
    fm_from, poly_fit_max_nm : shape for f_M and f_CGP: "gaussian" or the odd psi(s)
        "polynomial" fitted up to ``poly_fit_max_nm``.
    spring_comparison : also solve the spring bed for forces.png (continuum wall only).
    coat, force_direction, coat_along : the any-depth model (docs/model.md §12): "flat" (the
        paper's) or "full" coat; "normal" or "axial" (the paper's) actin force; the coat along
        arc length ("arc") or membrane area ("area").
    profile_fit : how traced halves become the membrane: "gaussian" (the paper's fit of
        docs/model.md §2; graphs only), "spline" (the arc-length smoothing spline of §12.1,
        any depth) or "auto" (spline when a contour folds back or the mean profile is steeper
        than :data:`AUTO_MAX_SLOPE`, else gaussian).
    bands : bootstrap draws over the halves for 5-95 % bands of F_A and F_axial (0: none).
    seed : seed of the bootstrap draws.
    out_dir : write summary.json, forces.csv and the figures there.
    vtk : also write the continuum wall's fields as .vtu files (:meth:`ForcesRun.write_vtk`).
    halves : indices into the loaded halves (a bootstrap draw, repeats allowed; default all).
    include_membrane, include_coat : f_M, f_CGP in the §6 balance (graphs; §12 has no switch).

    Raises
    ------
    ProfileError
        A bad profile file, or an input error of the stage on traced profiles (the message
        then names the files).
    """
    t0 = time.perf_counter()
    params = Params() if params is None else params
    if (bands or halves is not None) and not profiles:
        raise ValueError(f"{'bands' if bands else 'halves'} need traced profiles (--profiles): "
                         "the bootstrap resamples their halves")
    model = dict(wall=wall, coat=coat, direction=force_direction, coat_along=coat_along,
                 membrane_form=membrane_form, wall_options=wall_options,
                 include_membrane=include_membrane, include_coat=include_coat)
    paper_stage = (coat, force_direction, coat_along) == ("flat", "normal", "arc") \
        and wall != "none"
    with _naming(profiles):  # errors about traced files name them
        graph = None
        if profiles:
            progress(f"reading {len(profiles)} profile file(s), selection {selection or 'all'}")
            graph = _graph_profiles(profiles, voxel_nm, selection, profile_fit)
        if profiles and graph is None:
            from endoforce.meridian.stage import meridian_forces

            run = meridian_forces(params, profiles, selection=selection, voxel_nm=voxel_nm,
                                  bands=bands, seed=seed, halves=halves, progress=progress,
                                  **model)
            result = ForcesRun(balance=run.balance, meridian_fit=run.mean, bands=run.bands,
                               profile_files=tuple(str(p) for p in profiles),
                               selection=selection, fm_from="spline",
                               elapsed_s=time.perf_counter() - t0)
            if out_dir is not None:
                result.write(out_dir, figures=figures, vtk=vtk, progress=progress)
            return result
        pset, mean = graph or (None, None)
        mean = mean if halves is None else pset.mean(halves)
        if mean is not None:
            for skipped in mean.skipped:
                progress(f"skipped {skipped}")
            params = params.replace(A=mean.A_nm, beta=mean.beta_per_nm2)
            progress(f"mean profile: A = {mean.A_nm:.3f} nm, beta = {mean.beta_per_nm2:.4e} nm^-2 "
                     f"({len(mean.halves)} halves, fit rms {mean.fit_rms_nm:.3f} nm, "
                     f"fit {mean.status})")
        shape, membrane_shape = _graph_shapes(params, mean, fm_from, poly_fit_max_nm)
        progress(f"forces: {wall} wall, {coat} coat, {force_direction} force, f_M form "
                 f"{membrane_form}, f_M from {fm_from}")
        balance = compute_forces(params, shape=shape, membrane_shape=membrane_shape,
                                 require_width=paper_stage, **_graph_options(model))
        progress(f"F_A = {balance.F_A_pN:.0f} pN, R_W = {balance.R_W_nm:.2f} nm, net "
                 f"residual {balance.net_force_residual:.2e}, delta {balance.delta_nm:.3f} nm, "
                 f"F_axial = {balance.F_axial_pN:.1f} pN")
        spring = None
        if figures and spring_comparison and wall == "continuum":
            spring = compute_forces(params, shape=shape, membrane_shape=membrane_shape,
                                    require_width=False,
                                    **_graph_options({**model, "wall": "spring",
                                                      "wall_options": None}))
        band = _graph_bands(params, pset, bands, seed, model, progress) if bands else None
    result = ForcesRun(balance=balance, mean_profile=mean, bands=band,
                       profile_files=tuple(str(p) for p in profiles or ()),
                       selection=selection, fm_from=fm_from, poly_fit_max_nm=poly_fit_max_nm,
                       spring=spring, elapsed_s=time.perf_counter() - t0)
    if out_dir is not None:
        result.write(out_dir, figures=figures, vtk=vtk, progress=progress)
    return result


def _graph_options(model: dict[str, Any]) -> dict[str, Any]:
    """The model options as :func:`endoforce.balance.compute_forces` names them."""
    return {"wall": model["wall"], "coat": model["coat"], "direction": model["direction"],
            "coat_along": model["coat_along"], "membrane_form": model["membrane_form"],
            "wall_options": model["wall_options"], "include_membrane": model["include_membrane"],
            "include_coat": model["include_coat"]}


def _graph_bands(params: Params, pset: Any, bands: int, seed: int, model: dict[str, Any],
                 progress: Progress) -> Any:
    """Bootstrap bands over the halves of ``pset``: each draw's Gaussian fit, balanced with
    the same options (its wall solved again)."""
    from endoforce.meridian.stage import bootstrap_bands
    from endoforce.shape import GaussianShape

    progress(f"bands: {bands} bootstrap draws over {len(pset.halves)} halves")

    def draw(idx):
        fit = pset.mean(idx)
        d = compute_forces(params, shape=GaussianShape(fit.A_nm, fit.beta_per_nm2),
                           require_width=False, **_graph_options(model))
        return {"F_A_pN": d.F_A_pN, "F_axial_pN": d.F_axial_pN,
                "F_axial_res_pN": d.F_axial_res_pN}

    return bootstrap_bands(len(pset.halves), draw, bands, seed)


def _graph_profiles(profiles: Sequence[str | Path], voxel_nm: float | None,
                    selection: str | None, profile_fit: str) -> tuple[Any, Any] | None:
    """The halves and their mean profile for the Gaussian fit of docs/model.md §2, or None
    when the spline of §12.1 is to be used ("spline"; or "auto" and a contour folds back, none
    is a graph, or the mean profile is too steep for a graph)."""
    from endoforce.profile import OVERHANG, load_profiles
    from endoforce.tracings import ProfileError

    if profile_fit not in ("auto", "gaussian", "spline"):
        raise ValueError(f"profile_fit={profile_fit!r} is not one of auto, gaussian, spline")
    if profile_fit == "spline":
        return None
    try:
        pset = load_profiles(profiles, voxel_nm=voxel_nm, selection=selection)
    except ProfileError as exc:  # a file error, or no graph among the profiles
        if profile_fit == "auto" and OVERHANG in str(exc):
            return None
        raise
    if profile_fit == "auto" and any(OVERHANG in s.reason for s in pset.skipped):
        return None
    mean = pset.mean()
    if profile_fit == "auto" and _steepest_slope(mean) > AUTO_MAX_SLOPE:
        return None
    return pset, mean


#: ``profile_fit="auto"`` takes the arc-length spline of docs/model.md §12.1 when the mean
#: profile is steeper than this (|dw/dr| > 2, 63 degrees): a Gaussian graph cannot follow such
#: walls (a pit deeper than it is wide), though every contour is still single-valued in r.
AUTO_MAX_SLOPE = 2.0


def _steepest_slope(mean: Any) -> float:
    """Largest |dw/dr| of a mean profile (docs/model.md §2 step 3)."""
    import numpy as np

    return float(np.max(np.abs(np.gradient(mean.w_nm, mean.r_nm))))


def _graph_shapes(params: Params, mean: Any, fm_from: str, poly_fit_max_nm: float) -> tuple:
    """The Gaussian of ``params`` and the shape for f_M (the psi(s) polynomial or None)."""
    from endoforce.profile import psi_polynomial_shape
    from endoforce.shape import GaussianShape

    shape = GaussianShape.from_params(params)
    membrane_shape = (psi_polynomial_shape(shape, mean, poly_fit_max_nm)
                      if fm_from == "polynomial" else None)
    return shape, membrane_shape


# --------------------------------------------------------------------------- growth stage


@dataclass(frozen=True)
class GrowthRun:
    """One forward growth simulation (``endoforce growth``), with the target force if asked."""

    growth: GrowthResult
    g: Callable[[Any], Any]  # the grown profile g(R), R in nm
    profile: str
    params: Params
    target: ForcesRun | None = None
    elapsed_s: float = 0.0
    options: GrowthOptions | None = None  # of the model that solved it (None: the defaults)

    @property
    def status(self) -> Status:
        """The growth solve's status, and the target's when it was computed."""
        if self.target is None:
            return self.growth.status
        return worst_status(self.growth.status, self.target.status)

    def summary(self) -> dict[str, Any]:
        """summary.json of ``endoforce growth`` (docs/model.md §10)."""
        from endoforce.inverse.metrics import fit_error

        out = self.target.summary() if self.target is not None else {}
        grown = self.growth.summary()
        out["growth_status"] = grown.pop("status")
        out["growth_elapsed_s"] = grown.pop("elapsed_s")
        out.update(grown)
        out.update(growth_profile=self.profile, mu_A_mpa=self.params.mu_A,
                   params=self.params.to_dict(), status=str(self.status),
                   wall_time_s=self.elapsed_s)
        if self.target is not None:
            b = self.target.balance
            out["E_A"] = fit_error(b.r_nm, self.growth.f_sim_mpa, b.f_A_mpa, self.growth.linear)
        return out

    def write(self, out_dir: str | Path, *, figures: bool = True, vtk: bool = False
              ) -> list[Path]:
        """Every file of ``endoforce growth``: :meth:`write_files` and summary.json."""
        return write_with_summary(self, out_dir, figures=figures, vtk=vtk)

    def write_files(self, out_dir: str | Path, *, figures: bool = True, vtk: bool = False
                    ) -> list[Path]:
        """growth_profile.csv, forces.csv when the target was computed, with ``figures``
        growth_fig5.png and with ``vtk`` actin.vtu (:meth:`write_vtk`)."""
        from endoforce.actin.io import write_growth_outputs

        f_target = None if self.target is None else self.target.balance.f_A_mpa
        paths = list(write_growth_outputs(self.growth, self.g, f_target, out_dir,
                                          figure=figures).values())
        if self.target is not None:
            paths.append(write_forces_csv(self.target.balance, Path(out_dir) / "forces.csv"))
        if vtk:
            paths.append(self.write_vtk(out_dir))
        return paths

    def write_vtk(self, out_dir: str | Path) -> Path:
        """actin.vtu: the grown network's fields on its reference mesh (docs/model.md §10,
        "ParaView export"; ``endoforce.actin.vtk``)."""
        from endoforce.actin.options import GrowthOptions
        from endoforce.actin.vtk import write_actin_vtk

        return write_actin_vtk(self.growth, self.params, self.options or GrowthOptions(),
                               Path(out_dir) / "actin.vtu")


def stop_rule(linear: bool, target: bool) -> str:
    """The default stop rule of ``endoforce growth`` in words (docs/model.md §10): the one of
    ``endoforce.actin.options.default_stop`` given the required force when there is one."""
    if linear:
        return "linear model: peak elastic strain 0.1"
    if target:
        return "peak pull = the required peak max(-f_A), as the inversion"
    return "peak pull = P0 (no target force)"


@figures_beside(processes=2)
def growth(params: Params | None = None, *, profile: str | Path = "tanh",
           stop: Stop | None = None, options: GrowthOptions | None = None, target: bool = True,
           out_dir: str | Path | None = None, figures: bool = True, vtk: bool = False,
           progress: Progress = quiet) -> GrowthRun:
    """One forward simulation of the growing network: ``endoforce growth`` (docs/model.md §7).

    Parameters
    ----------
    profile : "tanh" (the paper's start profile) or a CSV file with columns r_nm, g.
    stop : when to stop growing. Default (:func:`stop_rule`, docs/model.md §10): the linear
        model stops at peak strain 0.1; the nonlinear one at the required peak pull max(-f_A)
        when ``target`` computes f_A (the inversion's rule), else at peak pull P0.
    options : FE and solver options of the growth model.
    target : also compute the required force (continuum wall) for ``f_target_mpa`` and E_A.
    out_dir : write summary.json, growth_profile.csv and growth_fig5.png there.
    vtk : also write actin.vtu, the network's fields (:meth:`GrowthRun.write_vtk`).
    """
    from endoforce.actin.forward import GrowthModel
    from endoforce.actin.io import read_growth_profile
    from endoforce.actin.options import GrowthOptions, default_stop
    from endoforce.actin.profiles import tanh_profile

    t0 = time.perf_counter()
    params = Params() if params is None else params
    options = options or GrowthOptions()
    if str(profile) != "tanh" and not Path(profile).exists():
        raise FileNotFoundError(f"growth profile {profile}: no such file (give 'tanh' or a CSV "
                                "with columns r_nm, g)")
    g = tanh_profile() if str(profile) == "tanh" else read_growth_profile(profile)
    forces_run = forces(params, figures=False, progress=progress) if target else None
    f_target = forces_run.balance.f_A_mpa if forces_run is not None else None
    if stop is None:
        stop = default_stop(params, f_target, linear=options.linear)
        rule = stop_rule(options.linear, f_target is not None)
    else:
        rule = "as given"
    targets = ", ".join(f"{name} = {value:.4g}" for name in ("t", "peak_pull_mpa", "peak_strain")
                        if (value := getattr(stop, name)) is not None)
    progress(f"growth: profile {profile}, {'linear' if options.linear else 'Fung'} model, "
             f"stop at {targets} ({rule})")
    r_nm = forces_run.balance.r_nm if forces_run is not None else forces_grid(params.R_A)
    state = GrowthModel(params, options).solve(g, stop, r_nm, network=figures)
    progress(f"t = {state.t:.3f} in {state.steps} steps, {state.newton_iterations} Newton "
             f"iterations; peak pull {state.peak_pull_mpa:.3f} MPa, min J_e {state.min_Je:.3f}")
    result = GrowthRun(growth=state, g=g, profile=str(profile), params=params,
                       target=forces_run, elapsed_s=time.perf_counter() - t0, options=options)
    if out_dir is not None:
        result.write(out_dir, figures=figures, vtk=vtk)
        if vtk:
            progress("vtk: actin.vtu (Warp By Vector with displacement_nm shows the deformed "
                     "network)")
    return result


# --------------------------------------------------------------------------- inversion stage


@dataclass(frozen=True)
class InversionRun:
    """The growth profile from the required force (``endoforce invert``)."""

    forces: ForcesRun
    inversion: InversionResult
    elapsed_s: float = 0.0

    @property
    def status(self) -> Status:
        """The worst status of the forces stage and the fit."""
        return worst_status(self.forces.status, self.inversion.status)

    def summary(self) -> dict[str, Any]:
        """summary.json of ``endoforce invert`` (docs/model.md §10): the keys of the forces
        stage and of the fit, as ``endoforce run`` writes them."""
        return {**self.forces.summary(), **inversion_summary(self.inversion),
                "status": str(self.status), "wall_time_s": self.elapsed_s}

    def write(self, out_dir: str | Path, *, figures: bool = True) -> list[Path]:
        """Every file of ``endoforce invert``: :meth:`write_files` and summary.json."""
        return write_with_summary(self, out_dir, figures=figures)

    def write_files(self, out_dir: str | Path, *, figures: bool = True) -> list[Path]:
        """forces.csv, growth_profile.csv and, with ``figures``, growth_profile.png,
        growth_force_fit.png and growth_fig5.png of the regrown fit."""
        from endoforce.inverse import write_inversion_outputs

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        return [write_forces_csv(self.forces.balance, out / "forces.csv"),
                *write_inversion_outputs(self.inversion, out, figures=figures)]


@figures_beside(processes=2)
def inversion(params: Params | None = None, *, method: str = "gauss-newton",
              linear: bool = False, options: InversionOptions | None = None,
              wall: str = "continuum", forces_run: ForcesRun | None = None,
              out_dir: str | Path | None = None, figures: bool = True,
              progress: Progress = quiet) -> InversionRun:
    """Growth profile g(R) whose simulated force matches f_A: ``endoforce invert``
    (docs/model.md §8). Runs the forces stage first unless ``forces_run`` is given."""
    from endoforce.inverse import InversionOptions, invert

    t0 = time.perf_counter()
    params = Params() if params is None else params
    if forces_run is None:
        forces_run = forces(params, wall=wall, figures=False, progress=progress)
    progress(f"inversion: method {method}, {'linear-strain' if linear else 'nonlinear'}, "
             f"mu_A = {params.mu_A:g} MPa")
    fit = invert(forces_run.balance.r_nm, forces_run.balance.f_A_mpa, params, method=method,
                 linear=linear, options=options or InversionOptions(), progress=progress)
    result = InversionRun(forces=forces_run, inversion=fit, elapsed_s=time.perf_counter() - t0)
    if out_dir is not None:
        result.write(out_dir, figures=figures)
    return result
