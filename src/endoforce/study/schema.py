"""The records of a study (docs/studies.md): its error type, one point, the bootstrap settings.

Plain frozen dataclasses with no behaviour beyond a point's identity and key, so that every other
study module (stages, expansion, parsing, running) can import them without importing each other.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from typing import Any

from endoforce.params import Params

#: Version of the point record layout; part of every point key, so a layout change recomputes.
#: 2: the forces stage is ``endoforce.forces.stage.required_force`` (any-depth outputs, curves
#: along s). 3: growth and invert points report the mass budget of their growth state
#: (docs/model.md §7, "Mass budget"). 4: invert points report the fitted state's admissibility
#: as an actin network and its total subunits (docs/model.md §8, "Admissibility").
POINT_SCHEMA_VERSION = 4
#: Sweep layouts.
MODES = ("grid", "zip", "bootstrap")
#: Wall models of docs/model.md §5.
#: Run settings that may be swept like parameters.
SETTING_NAMES = ("wall", "selection")
#: Default bootstrap percentiles (docs/model.md §9: 5-95% bands).
DEFAULT_BANDS = (5.0, 95.0)
#: Grid step on which a point's curves, f_A(r), g(r) or those along s, are stored, nm.
CURVE_STEP_NM = 1.0
#: Curves a point on the any-depth balance stores along its arc length ``s_nm`` (CURVE_STEP_NM
#: steps) instead of the radial ones: the meridian r(s), z(s) and the actin force's axial and
#: normal components f_A . e_z, f_A . n (docs/model.md §12).
ARC_CURVES = ("r_nm", "z_nm", "f_A_z_mpa", "f_A_n_mpa")


class StudyError(ValueError):
    """A study file is invalid; the message names the file, the entry and what is wrong.

    Messages are literal text (entries such as ``[vary]`` appear as written); print them without
    markup interpretation.
    """


@dataclass(frozen=True)
class BootstrapSpec:
    """Uncertainty mode: draw the traced site (its halves resampled, or its fit re-traced) and
    sample parameters uniformly.

    Attributes
    ----------
    samples : number of bootstrap samples.
    seed : random seed; the same seed gives the same samples (and point keys), so it resumes.
    resample_halves : resample the selected halves with replacement (else keep all of them).
    bands : lower and upper percentiles of the reported band.
    sample_ranges : (name, low, high) of parameters sampled uniformly, canonical units.
    method : how a sample draws the traced site (docs/model.md §12.7 "Bands"): "resample" its
        halves, or "parametric": the full set's spline fit re-traced with the tracing's own
        noise (:func:`endoforce.forces.bands.parametric_draw`, the draws of ``--bands``).
    """

    samples: int
    seed: int
    resample_halves: bool
    bands: tuple[float, float]
    sample_ranges: tuple[tuple[str, float, float], ...]
    method: str = "resample"


@dataclass(frozen=True)
class StudyPoint:
    """One point of a study: full parameters and run settings; keyed by a stable hash.

    Attributes
    ----------
    index : position in the study's expansion order.
    coords : (name, value) of the varied dimensions at this point (parameters and settings).
    params : the full parameter set.
    wall, selection : wall model and profile selection-set name (None: default profile).
    profiles : path of the traced profiles file (None: default Gaussian of params).
    profiles_sha256 : content hash of that file (part of the key; its path is not).
    run : stages to run.
    forces_options : keyword arguments of compute_forces (include_membrane, ...).
    growth_options : the forward growth run ([growth] table).
    invert_options : keyword arguments of the inversion.
    regrow_options : the Table A2 regrowth ([regrow] table; endoforce.study.regrow).
    halves : indices of the selected halves used (bootstrap mode), None otherwise.
    sample : bootstrap sample number (-1: the nominal, unresampled point), None otherwise.
    voxel_nm : voxel size of an IMOD tracing in ``profiles``, nm (None: not an IMOD file).
    parametric_draw : (seed, index) of the parametric draw of the traced site this point
        takes (a parametric bootstrap sample), None otherwise.
    """

    index: int
    coords: tuple[tuple[str, Any], ...]
    params: Params
    wall: str
    selection: str | None
    profiles: str | None
    profiles_sha256: str | None
    run: tuple[str, ...]
    forces_options: tuple[tuple[str, Any], ...] = ()
    growth_options: tuple[tuple[str, Any], ...] = ()
    invert_options: tuple[tuple[str, Any], ...] = ()
    regrow_options: tuple[tuple[str, Any], ...] = ()
    halves: tuple[int, ...] | None = None
    sample: int | None = None
    voxel_nm: float | None = None
    parametric_draw: tuple[int, int] | None = None

    def identity(self) -> dict[str, Any]:
        """Everything that determines the point's result (and nothing that does not)."""
        ident = {
            "schema": POINT_SCHEMA_VERSION,
            "params": self.params.to_dict(),
            "wall": self.wall,
            "selection": self.selection,
            "profiles_sha256": self.profiles_sha256,
            "run": list(self.run),
            "forces": dict(self.forces_options),
            "growth": dict(self.growth_options),
            "invert": dict(self.invert_options),
            "halves": None if self.halves is None else list(self.halves),
        }
        # Only when run, so that the keys of studies without the stage stay as they were.
        if "regrow" in self.run:
            ident["regrow"] = dict(self.regrow_options)
        # Only when set, so that the keys of studies without IMOD tracings stay as they were.
        if self.voxel_nm is not None:
            ident["voxel_nm"] = self.voxel_nm
        if self.parametric_draw is not None:
            ident["parametric_draw"] = list(self.parametric_draw)
        return ident

    @property
    def key(self) -> str:
        """Stable 20-hex-digit hash of :meth:`identity` (the point file's name)."""
        text = json.dumps(self.identity(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:20]
