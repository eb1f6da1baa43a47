"""The forces stage, from the membrane to the required actin force (docs/model.md §2-§6, §12):
the one function behind ``endoforce forces``, ``endoforce sites``, studies and the API.

:func:`required_force` takes the Gaussian of the parameters or traced profiles of any depth,
fits the membrane (the paper's Gaussian on a graph, docs/model.md §2, or the arc-length spline
of §12.1), balances it (:func:`endoforce.forces.balance.solve_balance`) and draws bootstrap
bands over the traced halves. It returns a :class:`ForcesResult` of plain data and writes no
files (the application's ``endoforce.app.stages.forces`` writes them).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from endoforce.choices import PSI_FIT_MAX_NM
from endoforce.forces.balance import ForceBalance, check_width, compute_forces, solve_balance
from endoforce.forces.bands import (
    BAND_KEYS,  # noqa: F401 (importers of the stage's names before bands moved out)
    Bands,
    bootstrap_bands,
    check_band_method,
    meridian_bands,
    parametric_draw,
    with_edge,
)
from endoforce.forces.meridian.edge import PullEdge, balance_edge
from endoforce.forces.meridian.force_smoothing import smoothing_spread
from endoforce.forces.meridian.quality import asymmetry_limit_nm
from endoforce.forces.tracings import ProfileError, TracedProfile
from endoforce.params import Params
from endoforce.results import Progress, Status, quiet, worst_status

if TYPE_CHECKING:
    from endoforce.forces.meridian.ingest import MeanMeridian
    from endoforce.forces.profile import MeanProfile

#: The forces given as a range over the sides when one meridian does not describe a site.
SIDE_KEYS = ("F_A_pN", "F_axial_pN", "F_axial_res_pN")
#: ``profile_fit="auto"`` takes the arc-length spline of docs/model.md §12.1 when the mean
#: profile is steeper than this (|dw/dr| > 2, 63 degrees): a Gaussian graph cannot follow such
#: walls (a pit deeper than it is wide), though every contour is still single-valued in r.
AUTO_MAX_SLOPE = 2.0


# ------------------------------------------------------------------------------ the result


@dataclass(frozen=True)
class ForcesResult:
    """The forces stage: the balance, where its membrane came from, the bands.

    ``balance`` is the one balance of docs/model.md §6 and §12 (a graph's or any meridian's).
    The membrane came from the Gaussian of the parameters, from the Gaussian fit of traced
    halves (``mean_profile``, docs/model.md §2) or from the arc-length spline of traced halves
    of any depth (``meridian_fit``, §12.1). ``bands`` are the bootstrap bands over the halves.
    ``spring`` is the spring-bed balance on the same graph, for the forces figure (None unless
    asked for with the continuum wall). ``sides``: when one meridian does not describe the
    site (its fit ``stopped``), the balance of each side alone ("left", "right"), whose forces
    summary.json gives as a range. ``slice_readings``: how each IMOD tracing was read
    (stacked slices or cuts through the axis) and why (docs/model.md §12.1).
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
    sides: dict[str, ForceBalance] = field(default_factory=dict)
    slice_readings: tuple[str, ...] = ()
    edge: PullEdge | None = None

    @property
    def is_graph(self) -> bool:
        """True when the membrane is a graph w(r) (the paper's figures and growth apply)."""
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
        params = out.pop("params")
        out.update(forces_status=str(self.status), forces_elapsed_s=self.elapsed_s,
                   f_M_from=self.fm_from)
        if self.profile_files:
            out.update(profiles=list(self.profile_files), selection=self.selection or "all")
        if self.slice_readings:
            out["slices_read_as"] = list(self.slice_readings)
        if self.mean_profile is not None:
            mean = self.mean_profile
            out.update(profile_fit="gaussian", halves_used=len(mean.halves),
                       skipped_contours=[str(s) for s in mean.skipped],
                       profile_fit_status=str(mean.status), profile_fit_rms_nm=mean.fit_rms_nm)
        if self.meridian_fit is not None:
            fit = self.meridian_fit.summary()
            out.update(profile_fit="spline", halves_used=fit["n_halves"],
                       skipped_contours=[str(s) for s in self.meridian_fit.skipped],
                       profile_fit_status=fit["status"],
                       profile_fit_rms_nm=fit["rms_residual_nm"],
                       profile_fit_smoothing_nm2=fit["smoothing_nm2"],
                       profile_s_end_nm=fit["s_end_nm"], asymmetry_nm=fit["asymmetry_nm"],
                       scatter_nm=fit["scatter_nm"], tip_dip_nm=fit["tip_dip_nm"],
                       asymmetry_limit_nm=asymmetry_limit_nm(fit["scatter_nm"]),
                       profile_fit_message=fit["message"])
        if self.sides:
            for key in SIDE_KEYS:
                values = [v for b in self.sides.values() if np.isfinite(v := getattr(b, key))]
                out[f"{key.removesuffix('_pN')}_sides_pN"] = (
                    [float(min(values)), float(max(values))] if values else [None, None])
            out["sides_depth_nm"] = {k: b.depth_nm for k, b in self.sides.items()}
        if self.bands is not None:
            out.update(self.bands.summary())
        if self.edge is not None:
            out.update(self.edge.summary())
        out["params"] = params
        return out

    def columns(self) -> dict[str, Any]:
        """forces.csv's columns (docs/model.md §10)."""
        return self.balance.columns()


# ------------------------------------------------------------------------------ the stage


def required_force(params: Params | None = None, *,
                   profiles: Sequence[str | Path | TracedProfile] | None = None,
                   selection: str | None = None, voxel_nm: float | None = None,
                   halves: Sequence[int] | None = None, wall: str = "continuum",
                   membrane_form: str = "full", fm_from: str = "gaussian",
                   poly_fit_max_nm: float = PSI_FIT_MAX_NM, spring_comparison: bool = False,
                   coat: str = "auto", force_direction: str = "normal",
                   coat_along: str = "arc", profile_fit: str = "auto", slices: str = "auto",
                   include_membrane: bool = True, include_coat: bool = True, bands: int = 0,
                   band_method: str = "both", seed: int = 0,
                   wall_options: dict[str, Any] | None = None,
                   progress: Progress = quiet, slice_nm: float | None = None,
                   parametric_index: int | None = None) -> ForcesResult:
    """Required actin force on a membrane (docs/model.md §2–6, §12): what ``endoforce
    forces`` computes, and studies and sites with it.

    Parameters
    ----------
    params : model parameters (default the baseline).
    profiles, selection, voxel_nm : traced profile files (or profiles), the named selection of
        halves and the voxel size of IMOD coordinates, nm. Default: the Gaussian of ``params``.
    halves : indices into the loaded halves (a bootstrap draw, repeats allowed; default all).
    wall : "continuum" (FE contact), "spring", "rigid" (§12.6) or "none" (wall-free cells).
    membrane_form : "full" shape equation or the paper's eq. 2 ("paper").
    fm_from, poly_fit_max_nm : the graph for f_M and f_CGP: "gaussian" or the odd psi(s)
        "polynomial" fitted up to ``poly_fit_max_nm``.
    spring_comparison : also balance the spring bed on the same graph (continuum wall only).
    coat, force_direction, coat_along : "auto" (the paper's flat coat where its limit holds,
        else the full coat: docs/model.md §4), "flat" (the paper's; warns where its limit does
        not hold) or "full" coat; "normal" (the paper's) or "axial" actin force; the coat along
        arc length ("arc") or area ("area"). Bootstrap draws and the sides of a site use the
        coat model the full set's balance resolved.
    profile_fit : how traced halves become the membrane: "gaussian" (the paper's fit of
        docs/model.md §2; graphs only), "spline" (the arc-length smoothing spline of §12.1,
        any depth) or "auto" (spline when a contour folds back, the mean profile is steeper
        than :data:`AUTO_MAX_SLOPE` or the Gaussian does not describe the points, else
        gaussian).
    slices, slice_nm : IMOD contours as "stacked" slices (3-D points of one surface), each a cut
        "through-axis", or "auto"; one slice's thickness, nm (forces.meridian.stacked).
    include_membrane, include_coat : f_M and f_CGP in the balance (the paper's spring-bed
        figures leave both out).
    bands : bootstrap draws for 5-95 % bands of F_A, F_axial and F_axial_res (0: none).
    band_method : how a draw is made (§12.7 "Bands"): "resample" the traced halves with
        replacement, "parametric": the fitted spline meridian re-traced with the tracing's own
        noise (the spline path only), or "both" (the default): ``bands`` draws of each and the
        envelope of their bands (the Gaussian fit of §2 has resampled halves only).
    seed : seed of the bootstrap draws.
    parametric_index : instead of the full set's fit, its parametric draw of this index (of
        ``seed``; :func:`endoforce.forces.bands.parametric_draw`): a sample of a parametric
        bootstrap study (the spline path only).
    wall_options : options of the wall solver (mesh size, order, spring factor).

    Raises
    ------
    ProfileError
        A bad profile file, or an input error of the stage on traced profiles (the message
        then names the files).
    """
    t0 = time.perf_counter()
    params = Params() if params is None else params
    if check_band_method(band_method) == "parametric" and bands and profile_fit == "gaussian":
        raise ValueError("band_method 'parametric' re-traces the spline meridian: it needs "
                         "profile_fit 'spline' or 'auto', not 'gaussian'")
    drawn = "bands" if bands else "halves" if halves is not None else "parametric_index"
    if (bands or halves is not None or parametric_index is not None) and not profiles:
        raise ValueError(f"{drawn} need traced profiles (--profiles): the bootstrap draws "
                         "from them")
    if parametric_index is not None and (halves is not None or bands):
        raise ValueError("parametric_index is one draw of the full set's fit: give no halves "
                         "and no bands")
    model = dict(wall=wall, coat=coat if include_coat else "none", direction=force_direction,
                 coat_along=coat_along, membrane_form=membrane_form,
                 include_membrane=include_membrane, wall_options=wall_options)
    files = tuple(str(p) for p in profiles or ())
    readings: list[str] = []  # how each IMOD tracing is read (resolve_slices)
    with naming(files):  # errors about traced files name them
        graph = None
        if profiles:
            progress(f"reading {len(profiles)} profile file(s), selection {selection or 'all'}")
            from endoforce.forces.meridian.stacked import resolve_slices

            profiles = resolve_slices(profiles, voxel_nm, "through-axis" if profile_fit ==
                                      "gaussian" else slices, slice_nm, progress, readings)
            graph = graph_profiles(profiles, voxel_nm, selection, profile_fit)
        if profiles and graph is None:
            balance, fit, band, sides, edge = _meridian_forces(
                params, profiles, selection, voxel_nm, halves, bands, seed, model, progress,
                band_method, parametric_index)
            return ForcesResult(balance=balance, meridian_fit=fit, bands=band,
                                profile_files=files, selection=selection, fm_from="spline",
                                elapsed_s=time.perf_counter() - t0, sides=sides,
                                slice_readings=tuple(readings), edge=edge)
        pset, mean = graph or (None, None)
        if (bands and band_method == "parametric") or parametric_index is not None:
            raise ValueError("band_method 'parametric' re-traces the spline meridian: these "
                             "halves took the Gaussian fit (profile_fit 'spline' forces it)")
        if mean is not None:
            mean = mean if halves is None else pset.gaussian(halves)
            for skipped in mean.skipped:
                progress(f"skipped {skipped}")
            params = params.replace(A=mean.A_nm, beta=mean.beta_per_nm2)
            progress(f"mean profile: A = {mean.A_nm:.3f} nm, beta = {mean.beta_per_nm2:.4e} nm^-2 "
                     f"({len(mean.halves)} halves, fit rms {mean.fit_rms_nm:.3f} nm, "
                     f"fit {mean.status})")
        shape, membrane_shape = _graph_shapes(params, mean, fm_from, poly_fit_max_nm)
        progress(f"forces: {wall} wall, {model['coat']} coat, {force_direction} force, f_M "
                 f"form {membrane_form}, f_M from {fm_from}")
        balance = _graph_balance(params, shape, membrane_shape, model, False)
        _coat_progress(balance, progress)
        paper_coat = coat == "flat" or (coat == "auto" and balance.coat != "full")
        if paper_coat and (force_direction, coat_along) == ("normal", "arc") and wall != "none":
            check_width(balance)  # the paper's stage needs its R_W
        model["coat"] = balance.coat_model  # the draws and the spring bed keep this model
        progress(f"F_A = {balance.F_A_pN:.0f} pN, R_W = {balance.R_W_nm:.2f} nm, net "
                 f"residual {balance.net_force_residual:.2e}, delta {balance.delta_nm:.3f} nm, "
                 f"F_axial = {balance.F_axial_pN:.1f} pN")
        spring = None
        if spring_comparison and wall == "continuum":
            spring = _graph_balance(params, shape, membrane_shape,
                                    {**model, "wall": "spring", "wall_options": None}, False)
        band = None
        if bands:
            from endoforce.forces.shape import GaussianShape

            only = " (the Gaussian fit has no parametric draws)" if band_method == "both" else ""
            progress(f"bands: {bands} bootstrap draws over {len(pset.halves)} halves{only}")

            def draw(idx: np.ndarray) -> ForceBalance:
                fit = pset.gaussian(idx)
                return _graph_balance(params, GaussianShape(fit.A_nm, fit.beta_per_nm2), None,
                                      model, False)

            band = bootstrap_bands(len(pset.halves), draw, bands, seed)
    return ForcesResult(balance=balance, mean_profile=mean, bands=band, profile_files=files,
                        selection=selection, fm_from=fm_from, poly_fit_max_nm=poly_fit_max_nm,
                        spring=spring, elapsed_s=time.perf_counter() - t0,
                        slice_readings=tuple(readings))


def _coat_progress(balance: ForceBalance, progress: Progress) -> None:
    """The coat model the balance used, and why (docs/model.md §4), as a progress line; a
    warning line when the flat coat was asked for where its limit does not hold."""
    coat = balance.coat_model
    if coat is None:
        return
    if coat.model == "flat" and not coat.flat_holds:
        progress(f"warning: {coat.reason}")
    else:
        progress(f"coat: {coat.reason}")


def _graph_balance(params: Params, shape: Any, membrane_shape: Any, model: dict[str, Any],
                   require_width: bool) -> ForceBalance:
    """:func:`endoforce.forces.balance.compute_forces` with the stage's model options (named
    as :func:`~endoforce.forces.balance.solve_balance` names them, as compute_forces does)."""
    return compute_forces(params, shape=shape, membrane_shape=membrane_shape,
                          require_width=require_width, **model)


def _meridian_forces(params: Params, profiles: Sequence[Any], selection: str | None,
                     voxel_nm: float | None, halves: Sequence[int] | None, bands: int,
                     seed: int, model: dict[str, Any], progress: Progress,
                     band_method: str = "both", parametric_index: int | None = None
                     ) -> tuple[ForceBalance, MeanMeridian, Bands | None,
                                dict[str, ForceBalance], PullEdge | None]:
    """Traced halves of any depth -> the mean meridian (docs/model.md §12.1; a draw ``halves``
    chooses its own smoothing weight, §12.7 "Bands"; or the full fit's parametric draw
    ``parametric_index``) -> its balance, with its bands (:func:`endoforce.forces.bands.
    meridian_bands`), and when one meridian does not describe the site each side's balance."""
    from endoforce.forces.meridian.ingest import load_meridians

    loaded = load_meridians(profiles, voxel_nm=voxel_nm, selection=selection)
    for skipped in loaded.skipped:
        progress(f"skipped {skipped}")
    mean = loaded.mean(halves)
    if parametric_index is not None:
        progress(f"parametric draw {parametric_index} of seed {seed} of the fit")
        mean = parametric_draw(loaded, parametric_index, seed, mean)
    m = mean.meridian
    neck = "" if m.neck_radius_nm is None else f", neck radius {m.neck_radius_nm:.1f} nm"
    progress(f"mean meridian: {len(mean.halves)} halves, depth {m.depth_nm:.1f} nm{neck}, "
             f"arc length {m.s_nm[-1]:.1f} nm, fit rms {mean.rms_residual_nm:.3f} nm "
             f"({mean.smoothing_criterion} smoothing {mean.smoothing:.3g} nm^2, {mean.status})")
    if mean.message:
        progress(f"mean meridian stopped: {mean.message}")
    balance = solve_balance(m, params, **model)
    _coat_progress(balance, progress)
    model = {**model, "coat": balance.coat_model}  # the draws and the sides keep this model
    if mean.smoothing_criterion == "forces" and not mean.message:  # 3-D points, §12.1
        why = smoothing_spread(balance, mean.smoothing, lambda lam: solve_balance(
            loaded.mean(smoothing=lam).meridian, params, **model))
        if why:
            progress(f"mean meridian stopped: {why}")
            mean = dataclasses.replace(mean, status=Status.STOPPED, message=why)
    res = (f"resultant {balance.F_axial_res_pN:.1f} pN" if balance.F_axial_res_reason is None
           else "the resultant's estimate not defined here")
    progress(f"F_A = {balance.F_A_pN:.1f} pN, R_W = {balance.R_W_nm:.2f} nm, F_axial = "
             f"{balance.F_axial_pN:.1f} pN ({res})")
    sides = _side_balances(loaded, mean, params, model, progress) if mean.message else {}
    band = None
    if bands:
        band = meridian_bands(loaded, mean, lambda m: solve_balance(m, params, **model), bands,
                              band_method, seed, progress)
    if band is not None and band.n_failed:
        progress(f"bands: {band.n_failed} of {band.n_draws} draws failed ({band.errors[0]})")
    edge = balance_edge(balance, mean.psi_fit)  # docs/model.md §12.7 "The pull's edge"
    return balance, mean, with_edge(band, edge), sides, edge


def _side_balances(loaded: Any, mean: MeanMeridian, params: Params, model: dict[str, Any],
                   progress: Progress) -> dict[str, ForceBalance]:
    """The balance of each side of a site alone (its left halves, its right halves; the two
    azimuthal halves of 3-D sectors), for a site one meridian does not describe. A side that
    cannot be fitted or balanced is left out, with its reason in the progress."""
    from endoforce.forces.meridian.ingest import fit_mean_meridian

    out = {}
    for side, members in loaded.sides().items():
        try:
            fit = fit_mean_meridian(members, min_halves=1, asymmetry_nm=mean.asymmetry_nm,
                                    scatter_nm=mean.scatter_nm, criterion="forces" if
                                    mean.smoothing_criterion == "forces" else None)
            out[side] = solve_balance(fit.meridian, params, **model)
        except (ValueError, ArithmeticError) as exc:
            progress(f"the {side} side alone: {exc}")
            continue
        progress(f"the {side} side alone: {len(members)} halves, depth "
                 f"{fit.meridian.depth_nm:.1f} nm, F_A = {out[side].F_A_pN:.1f} pN, F_axial = "
                 f"{out[side].F_axial_pN:.1f} pN")
    return out


# ------------------------------------------------------------------------------ inputs


@contextmanager
def naming(files: Sequence[str]) -> Iterator[None]:
    """An input error about traced profile ``files`` that does not name them (the mean profile
    is too short, its forces have no R_W, ...) gets their names in front, so the user knows
    which input it is about."""
    try:
        yield
    except ValueError as exc:
        names = [str(f) for f in files]
        if not names or any(n in str(exc) for n in names):
            raise
        what = "" if isinstance(exc, ProfileError) else "mean profile: "
        raise ProfileError(f"{', '.join(names)}: {what}{exc}") from exc


def graph_profiles(profiles: Sequence[Any], voxel_nm: float | None, selection: str | None,
                   profile_fit: str) -> tuple[Any, Any] | None:
    """The halves and their mean profile for the Gaussian fit of docs/model.md §2, or None
    when the spline of §12.1 is to be used ("spline"; or "auto" and a contour folds back, none
    is a graph, or the mean profile is too steep for a graph)."""
    from endoforce.choices import PROFILE_FITS
    from endoforce.forces.graph_rule import gaussian_describes, steepest_slope
    from endoforce.forces.meridian.halves import OVERHANG
    from endoforce.forces.meridian.ingest import load_profiles, surface_sources

    if profile_fit not in PROFILE_FITS:
        raise ValueError(f"profile_fit={profile_fit!r} is not one of {', '.join(PROFILE_FITS)}")
    if profile_fit == "spline" or surface_sources(list(profiles)):
        return None  # a mask or mesh is 3-D points: the meridian of §12.1
    try:
        pset = load_profiles(profiles, voxel_nm=voxel_nm, selection=selection)
    except ProfileError as exc:  # a file error, or no graph among the profiles
        if profile_fit == "auto" and OVERHANG in str(exc):
            return None
        raise
    if profile_fit == "auto" and any(OVERHANG in s.reason for s in pset.skipped):
        return None
    mean = pset.gaussian()
    # the Gaussian only where it describes the data (forces.graph_rule, docs/model.md §12.1)
    if profile_fit == "auto" and (steepest_slope(mean) > AUTO_MAX_SLOPE
                                  or not gaussian_describes(mean, pset)[0]):
        return None
    return pset, mean


def _graph_shapes(params: Params, mean: Any, fm_from: str, poly_fit_max_nm: float) -> tuple:
    """The Gaussian of ``params`` and the shape for f_M (the psi(s) polynomial or None)."""
    from endoforce.forces.profile import psi_polynomial_shape
    from endoforce.forces.shape import GaussianShape

    shape = GaussianShape.from_params(params)
    membrane_shape = (psi_polynomial_shape(shape, mean, poly_fit_max_nm)
                      if fm_from == "polynomial" else None)
    return shape, membrane_shape


def site_profiles(path: str | Path, object_id: str | None,
                  voxel_nm: float | None) -> list[TracedProfile] | list[str]:
    """The traced profiles of one site: the whole file, or the profiles of one IMOD object."""
    if object_id is None:
        return [str(path)]
    from endoforce.forces.tracings import read_tracing

    tracing = read_tracing(path, voxel_nm=voxel_nm)
    chosen = [p for p in tracing.profiles if p.profile_id.split(":")[1:2] == [object_id]]
    if not chosen:
        raise ProfileError(f"{path}: no profiles of object {object_id}")
    return chosen
