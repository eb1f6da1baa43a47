"""What a study point can run: each stage declares, in one place, its options (the keys of its
TOML table and how they are checked) and its scalar outputs with their units (docs/studies.md).

The table of every output a study can tabulate, :data:`OUTPUTS`, is derived from these
declarations. Running the stages is :mod:`endoforce.study.evaluate`'s job.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from endoforce.choices import COAT_ALONG, COATS, FORCE_DIRECTIONS, MEMBRANE_FORMS, PROFILE_FITS
from endoforce.study.schema import StudyError

#: Options of the [forces] table passed to the forces stage
#: (``endoforce.forces.stage.required_force``, the function of ``endoforce forces``), with their
#: allowed values; the any-depth options (docs/model.md §12) are the command's choices.
FORCES_OPTIONS: dict[str, tuple[Any, ...]] = {
    "include_membrane": (True, False),
    "include_coat": (True, False),
    "membrane_form": MEMBRANE_FORMS.offered,
    "coat": COATS,
    "force_direction": FORCE_DIRECTIONS,
    "coat_along": COAT_ALONG,
    "profile_fit": PROFILE_FITS,
}
#: The [forces] values of the paper's graph stage (docs/model.md §2-§6; the coat "auto" is the
#: paper's flat coat on its dimple, §4); any other value asks for the any-depth balance of §12,
#: which has no radial f_A(r) for growth, invert, regrow.
PAPER_FORCES = {"coat": ("auto", "flat"), "force_direction": ("normal",),
                "coat_along": ("arc",)}
#: Stages that need the radial required force f_A(r) of a graph profile (docs/model.md §6);
#: "invert" runs on any membrane: the deep fit along s where it is not a graph (§12.9).
GRAPH_STAGES = ("growth", "regrow")
#: Numeric [forces] keys passed to the continuum wall model (wall_options of compute_forces):
#: contact-face element size and element order (docs/model.md §5: converge the mesh yourself).
WALL_OPTIONS = {"h_contact_nm": float, "order": int}
#: [forces] keys passed to the spring bed: the factor on k = E_W / h_W, a positive number or
#: "calibrated" (docs/model.md §5, docs/calibration.md).
SPRING_OPTIONS = ("k_factor",)
#: Keys of the [growth] table that are not GrowthOptions fields: the paper's tanh start profile
#: g = (1/2)(tanh(eta (R - r0)) + 1) and the stop target (default: the required peak pull).
GROWTH_KEYS = ("r0_nm", "eta_per_nm", "stop_t", "stop_peak_strain")
#: Keys of the [invert] table passed to invert() itself; the others go to InversionOptions.
INVERT_KWARGS = ("method", "linear")


@dataclass(frozen=True)
class Stage:
    """One stage of a study point.

    Attributes
    ----------
    name : its name in ``[study] run`` and the name of its options table (``[name]``).
    outputs : (output name, unit) of the scalars it reports, unit "1" for dimensionless.
    check_options : validates its table: ``check_options(table, where)`` raises StudyError.
    """

    name: str
    outputs: tuple[tuple[str, str], ...]
    check_options: Callable[[dict[str, Any], str], None]


def did_you_mean(name: str, choices: Sequence[str] | Mapping[str, Any]) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices``, or an empty string."""
    close = difflib.get_close_matches(name, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def no_unknown(table: Mapping[str, Any], allowed: Sequence[str], where: str, what: str) -> None:
    """Raise StudyError for the first key of ``table`` not in ``allowed``."""
    for k in table:
        if k not in allowed:
            raise StudyError(f"{where}: unknown {what} {k!r}{did_you_mean(k, allowed)}; "
                             f"allowed: {', '.join(allowed)}")


def _check_forces(table: dict[str, Any], where: str) -> None:
    for key, value in table.items():
        if key in SPRING_OPTIONS:
            ok = value == "calibrated" or (not isinstance(value, bool)
                                           and isinstance(value, (int, float)) and value > 0)
            if not ok:
                raise StudyError(f"{where}: [forces] {key}={value!r} must be a positive number "
                                 "or 'calibrated'")
            continue
        if key in WALL_OPTIONS:
            kind = WALL_OPTIONS[key]
            ok = (not isinstance(value, bool) and isinstance(value, (int, float))
                  and (kind is float or isinstance(value, int)) and value > 0
                  and (key != "order" or value >= 2))
            if not ok:
                need = "a positive number" if kind is float else "an integer >= 2"
                raise StudyError(f"{where}: [forces] {key}={value!r} must be {need}")
            continue
        if key not in FORCES_OPTIONS:
            known = [*FORCES_OPTIONS, *WALL_OPTIONS, *SPRING_OPTIONS]
            raise StudyError(f"{where}: unknown key in [forces] {key!r}"
                             f"{did_you_mean(key, known)}; allowed: {', '.join(known)}")
        allowed = FORCES_OPTIONS[key]
        if value not in allowed or type(value) is not type(allowed[0]):
            names = [v for v in allowed if isinstance(v, str)]
            hint = did_you_mean(value, names) if isinstance(value, str) and names else ""
            raise StudyError(f"{where}: [forces] {key}={value!r} is not one of "
                             f"{', '.join(repr(v) for v in allowed)}{hint}")


def check_graph_stages(run: Sequence[str], forces_options: Mapping[str, Any],
                       walls: Sequence[str], where: str) -> None:
    """Raise StudyError when ``run`` has a stage of :data:`GRAPH_STAGES` but the [forces]
    options or a wall ask for the any-depth balance (docs/model.md §12), which has no radial
    f_A(r) to grow or invert. A traced membrane that folds back is found only when its point
    runs (``endoforce.study.evaluate``)."""
    graph_stages = [s for s in run if s in GRAPH_STAGES]
    if not graph_stages:
        return
    deep = [f"{k}={v!r}" for k, v in forces_options.items()
            if k in PAPER_FORCES and v not in PAPER_FORCES[k]]
    if forces_options.get("profile_fit") == "spline":
        deep.append("profile_fit='spline'")
    if "none" in walls:
        deep.append("wall='none'")
    if deep:
        raise StudyError(f"{where}: [study] run: {', '.join(graph_stages)} need the radial "
                         f"required force f_A(r) of a graph profile (docs/model.md §6), but "
                         f"{', '.join(deep)} asks for the any-depth balance (§12)")


def growth_option_names() -> list[str]:
    """The fields of GrowthOptions: the keys a study may set for the growth model's FE."""
    from endoforce.actin.options import GrowthOptions

    return [f.name for f in dataclasses.fields(GrowthOptions)]


def _check_growth(table: dict[str, Any], where: str) -> None:
    """Names in [growth] must be GROWTH_KEYS or GrowthOptions fields."""
    if table:
        no_unknown(table, [*GROWTH_KEYS, *growth_option_names()], where, "key in [growth]")
        _check_choices(table, where, "growth")


def _check_invert(table: dict[str, Any], where: str) -> None:
    """Names in [invert] must be invert() keywords, InversionOptions or GrowthOptions fields."""
    if not table:
        return
    from endoforce.inverse import METHODS, InversionOptions

    # GrowthOptions fields (h_face_nm, order, ...) set the FE mesh of the fit; linear is
    # invert()'s own flag
    allowed = [*INVERT_KWARGS,
               *(f.name for f in dataclasses.fields(InversionOptions)
                 if f.name not in ("gauss_newton", "growth", "admissibility")),
               *(n for n in growth_option_names() if n != "linear")]
    no_unknown(table, allowed, where, "key in [invert]")
    _check_choices(table, where, "invert", method=METHODS)


#: The forces stage (docs/model.md §2-6, §12): every numeric scalar of the forces summary.json
#: (``ForcesResult.summary()``) but the timings and the bands. An output a point's membrane
#: does not define (A_nm and beta_per_nm2 on the spline meridian, the spline's fit numbers on
#: a Gaussian graph, the wall's without a wall, neck_radius_nm without a neck, the pull's edge
#: where it is resolved or the fit is a graph's) is missing:
#: empty in results.csv. ``forces_converged`` is 1 when the stage's status (``forces_status``
#: of summary.json: the balance and the meridian's fit) is converged, else 0.
FORCES = Stage("forces", (
    ("F_A_pN", "pN"), ("R_W_nm", "nm"), ("net_force_residual", "1"), ("delta_nm", "nm"),
    ("peak_pull_mpa", "MPa"), ("beta_per_nm2", "1/nm^2"), ("A_nm", "nm"),
    ("wall_contact_start_nm", "nm"), ("wall_iterations", "1"), ("wall_balance_residual", "1"),
    ("depth_nm", "nm"), ("neck_radius_nm", "nm"), ("F_axial_pN", "pN"),
    ("F_axial_res_pN", "pN"), ("halves_used", "1"), ("profile_fit_rms_nm", "nm"),
    ("asymmetry_nm", "nm"), ("scatter_nm", "nm"), ("asymmetry_limit_nm", "nm"),
    ("tip_dip_nm", "nm"),
    ("profile_fit_smoothing_nm2", "nm^2"), ("profile_s_end_nm", "nm"), ("coat_slope", "1"),
    ("flat_coat_axial_pN", "pN"), ("wall_contact_radius_nm", "nm"), ("wall_force_pN", "pN"),
    ("wall_max_pull_mpa", "MPa"), ("forces_converged", "1"), ("F_A_edge_pN", "pN"),
    ("F_A_edge_lobe_nm", "nm"), ("F_A_edge_response_lobe_nm", "nm"),
), _check_forces)
#: One forward growth simulation from the paper's tanh profile (docs/model.md §7).
GROWTH = Stage("growth", (
    ("growth_E_A", "1"), ("growth_E_A_reference", "1"), ("growth_t", "1"),
    ("growth_peak_pull_mpa", "MPa"), ("growth_max_strain", "1"), ("growth_min_Je", "1"),
    ("growth_converged", "1"), ("growth_newton_iterations", "1"),
    ("growth_forward_added_volume_nm3", "nm^3"), ("growth_forward_added_volume_ratio", "1"),
    ("growth_forward_added_subunits", "1"),
), _check_growth)
#: The growth-profile inversion (docs/model.md §8; on a membrane that is not a graph the deep
#: fit along s of §12.9, without the flat fit's hole radius and widths): attributes of its
#: result, ``invert_converged`` (1 when its status is converged, else 0), the fitted state's
#: mass budget (docs/model.md §7, "Mass budget") and its admissibility as an actin network
#: (docs/model.md §8, "Admissibility"; ``admissible`` 1 or 0) under their summary.json names.
INVERT = Stage("invert", (
    ("E_A", "1"), ("E_A_reference", "1"), ("hole_radius_nm", "nm"),
    ("hole_radius_spatial_nm", "nm"), ("width_20_80_nm", "nm"), ("width_20_80_relative", "1"),
    ("min_Je", "1"), ("max_strain", "1"), ("reachable", "1"), ("iterations", "1"),
    ("forward_solves", "1"), ("growth_added_volume_nm3", "nm^3"),
    ("growth_added_volume_ratio", "1"), ("growth_added_subunits", "1"),
    ("growth_total_subunits", "1"), ("admissible", "1"), ("max_stretch", "1"),
    ("max_strain_shear_equivalent", "1"), ("invert_converged", "1"),
), _check_invert)



def _check_regrow(table: dict[str, Any], where: str) -> None:
    """Names in [regrow]: the baseline fits' method or GrowthOptions fields (not linear: the
    stage runs both columns)."""
    if not table:
        return
    from endoforce.inverse import METHODS

    allowed = ["method", *(n for n in growth_option_names() if n != "linear")]
    no_unknown(table, allowed, where, "key in [regrow]")
    _check_choices(table, where, "regrow", method=METHODS)


def _check_choices(table: dict[str, Any], where: str, section: str,
                   **choices: Sequence[str]) -> None:
    """The [section] keys that name one of a few choices (``choices``: key -> the choices,
    and the face condition of every growth table) hold one of them."""
    from endoforce.actin.options import FACE_CONDITIONS

    for key, allowed in {"face": FACE_CONDITIONS, **choices}.items():
        if key in table and table[key] not in allowed:
            raise StudyError(f"{where}: [{section}] {key}={table[key]!r} is not one of "
                             f"{', '.join(allowed)}")


def _regrow_outputs() -> tuple[tuple[str, str], ...]:
    names = (("regrow_E_A", "1"), ("regrow_E_A_reference", "1"), ("regrow_t", "1"),
             ("regrow_min_Je", "1"), ("regrow_max_strain", "1"), ("regrow_converged", "1"))
    fixed = (("regrow_E_A_fixed_q", "1"), ("regrow_fixed_q_converged", "1"),
             ("regrow_fixed_q_min_Je", "1"))
    return (*((n + s, u) for s in ("_linear", "") for n, u in names), *fixed)


#: The paper's Table A2: the fixed baseline growth profile regrown at the point's parameters,
#: linear strains (normalised E_A) and nonlinear (full magnitude); endoforce.study.regrow.
REGROW = Stage("regrow", _regrow_outputs(), _check_regrow)

#: Every stage, in run order; "forces" always runs.
STAGES: tuple[Stage, ...] = (FORCES, GROWTH, INVERT, REGROW)
#: Stage names, in run order.
RUN_STAGES = tuple(s.name for s in STAGES)
#: Scalar outputs a point can report: {name: (unit, stage name)}, from the declarations above.
OUTPUTS: dict[str, tuple[str, str]] = {
    name: (unit, stage.name) for stage in STAGES for name, unit in stage.outputs}


def stage(name: str) -> Stage:
    """The stage called ``name``."""
    for s in STAGES:
        if s.name == name:
            return s
    raise KeyError(f"no stage {name!r}; known: {', '.join(RUN_STAGES)}")
