"""Study files -> validated :class:`~endoforce.study.spec.StudySpec` (docs/studies.md).

A study file is plain TOML, read with :mod:`tomllib`; nothing in it is ever executed. Every entry
is checked before anything runs, and an error names the file, the entry and what is wrong, as
literal text (table names such as ``[vary]`` are part of the message).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from endoforce.choices import DRAW_METHODS, FORCES_WALLS
from endoforce.forces.meridian.ingest import load_profiles
from endoforce.forces.profile import ProfileError, selections
from endoforce.params import ParameterError, Params, describe, names, parse_value
from endoforce.study.schema import (
    DEFAULT_BANDS,
    MODES,
    SETTING_NAMES,
    BootstrapSpec,
    StudyError,
)
from endoforce.study.spec import StudySpec
from endoforce.study.stages import (
    OUTPUTS,
    RUN_STAGES,
    STAGES,
    check_graph_stages,
    did_you_mean,
    no_unknown,
)

_TOP_TABLES = ("study", "base", "vary", *RUN_STAGES, "bootstrap", "cluster")
_STUDY_KEYS = ("name", "description", "reproduces", "run", "wall", "selection", "profiles",
               "voxel_nm", "outputs", "mode")
_BOOTSTRAP_KEYS = ("samples", "seed", "resample", "method", "bands", "sample")
_RANGE_KEYS = ("start", "stop", "num", "scale")
#: Most points a study may have: beyond it a typo (num = 1e9) would exhaust memory expanding it.
MAX_POINTS = 1_000_000


def load_study(source: str | Path | Mapping[str, Any] | StudySpec,
               base_dir: str | Path | None = None) -> StudySpec:
    """Read and validate a study from a TOML file, a dict of the same layout, or a StudySpec.

    Relative ``profiles`` paths are resolved against the study file's folder (or ``base_dir``).
    Raises :class:`StudyError` naming the entry at fault.
    """
    if isinstance(source, StudySpec):
        return source
    if isinstance(source, Mapping):
        where = "study"
        data = dict(source)
        folder = Path(base_dir) if base_dir is not None else Path.cwd()
        src = None
    else:
        path = Path(source)
        where = str(path)
        if not path.is_file():
            raise StudyError(f"{where}: study file not found")
        try:
            text = path.read_bytes().decode("utf-8")
        except OSError as exc:
            raise StudyError(f"{where}: cannot read the study file ({exc.strerror or exc})"
                             ) from None
        except UnicodeDecodeError as exc:
            raise StudyError(f"{where}: not a UTF-8 text file (byte at offset {exc.start}); "
                             f"a study file is TOML text") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise StudyError(f"{where}: not valid TOML: {exc}") from None
        folder = Path(base_dir) if base_dir is not None else path.parent
        src = str(path.resolve())
    return _parse(data, where, folder, src)


def _parse(data: dict[str, Any], where: str, folder: Path, src: str | None) -> StudySpec:
    no_unknown(data, _TOP_TABLES, where, "top-level table")
    study = _table(data, "study", where, required=True)
    no_unknown(study, _STUDY_KEYS, where, "key in [study]")
    name = study.get("name")
    if not isinstance(name, str) or not name.strip():
        raise StudyError(f"{where}: [study] name must be a non-empty string")
    for key in ("description", "reproduces"):
        if not isinstance(study.get(key, ""), str):
            raise StudyError(f"{where}: [study] {key} must be a string")
    mode = study.get("mode", "grid")
    if mode not in MODES:
        raise StudyError(f"{where}: [study] mode={mode!r} is not one of {', '.join(MODES)}")

    run = study.get("run", ["forces"])
    if isinstance(run, str):
        run = [run]
    if not isinstance(run, list) or not run or not all(isinstance(s, str) for s in run):
        raise StudyError(f"{where}: [study] run must be a list of stages, e.g. ['forces']")
    bad = [s for s in run if s not in RUN_STAGES]
    if bad:
        raise StudyError(f"{where}: [study] run: unknown stage {bad[0]!r}; "
                         f"known: {', '.join(RUN_STAGES)}")
    if "forces" not in run:
        raise StudyError(f"{where}: [study] run must include 'forces' (every stage needs it)")
    run_t = tuple(s for s in RUN_STAGES if s in run)

    outputs = study.get("outputs", ["F_A_pN", "R_W_nm"])
    if (not isinstance(outputs, list) or not outputs
            or not all(isinstance(s, str) for s in outputs)):
        raise StudyError(f"{where}: [study] outputs must be a non-empty list of names")
    for out in outputs:
        if out not in OUTPUTS:
            raise StudyError(f"{where}: [study] outputs: unknown output {out!r}"
                             f"{did_you_mean(out, OUTPUTS)}; known: {', '.join(OUTPUTS)}")
        stage = OUTPUTS[out][1]
        if stage not in run_t:
            raise StudyError(f"{where}: [study] output {out!r} needs stage {stage!r} in run")

    profiles = study.get("profiles")
    if profiles is not None:
        if not isinstance(profiles, str) or not profiles:
            raise StudyError(f"{where}: [study] profiles must be a file path string")
        ppath = Path(profiles)
        if not ppath.is_absolute():
            ppath = folder / ppath
        if not ppath.is_file():
            raise StudyError(f"{where}: [study] profiles file {str(ppath)!r} not found")
        profiles = str(ppath.resolve())

    vary_items: list[tuple[str, tuple[Any, ...]]] = []
    wall = study.get("wall", "continuum")
    if isinstance(wall, list):
        vary_items.append(("wall", _setting_values("wall", wall, where)))
        wall = "continuum"
    else:
        _check_setting("wall", wall, where)
    selection = study.get("selection")
    if isinstance(selection, list):
        vary_items.append(("selection", _setting_values("selection", selection, where)))
        selection = None
    elif selection is not None:
        _check_setting("selection", selection, where)

    base_table = _table(data, "base", where)
    base: dict[str, Any] = {}
    for pname, raw in base_table.items():
        base[pname] = _param_value(pname, raw, f"{where}: [base] {pname}")
    try:
        Params().replace(**base)
    except ParameterError as exc:
        raise StudyError(f"{where}: [base]: {exc}") from None

    vary_table = _table(data, "vary", where)
    for vname, raw in vary_table.items():
        if vname in (n for n, _ in vary_items):
            raise StudyError(f"{where}: {vname!r} is varied twice ([study] and [vary])")
        if vname in base:
            raise StudyError(f"{where}: {vname!r} is both in [base] and [vary]; keep one")
        if vname in SETTING_NAMES:
            vary_items.append((vname, _setting_values(vname, raw, where)))
        else:
            vary_items.append((vname, _vary_values(vname, raw, where)))

    if any(n == "selection" for n, _ in vary_items) or selection is not None:
        if profiles is None:
            raise StudyError(f"{where}: a profile selection needs [study] profiles = FILE")
    voxel_nm = _voxel_size(study.get("voxel_nm"), profiles, where)
    if profiles is not None:
        varied = [v for n, values in vary_items if n == "selection" for v in values]
        for sel in varied or [selection]:
            try:
                load_profiles(profiles, voxel_nm=voxel_nm, selection=sel)
            except ProfileError as exc:
                raise StudyError(f"{where}: [study] profiles: {exc}") from None

    bootstrap = None
    if mode == "bootstrap":
        if vary_items:
            raise StudyError(f"{where}: mode 'bootstrap' samples instead of sweeping; "
                             f"remove [vary] and list-valued settings")
        bootstrap = _parse_bootstrap(_table(data, "bootstrap", where, required=True), where)
        if bootstrap.resample_halves and profiles is None:
            what = ("parametric draws of the tracing need" if bootstrap.method == "parametric"
                    else "resampling of halves needs")
            raise StudyError(f"{where}: bootstrap {what} [study] profiles = FILE (or set "
                             f"[bootstrap] resample = 'none')")
        for pname, _, _ in bootstrap.sample_ranges:
            if pname in base:
                raise StudyError(f"{where}: {pname!r} is both in [base] and [bootstrap.sample]")
    else:
        if "bootstrap" in data:
            raise StudyError(f"{where}: [bootstrap] is only allowed with mode = 'bootstrap'")
        if not vary_items:
            raise StudyError(f"{where}: nothing to vary: add a [vary] table")
        if mode == "zip":
            lengths = {n: len(v) for n, v in vary_items}
            if len(set(lengths.values())) > 1:
                desc = ", ".join(f"{n}: {k}" for n, k in lengths.items())
                raise StudyError(f"{where}: mode 'zip' needs lists of equal length ({desc})")
        elif math.prod(len(v) for _, v in vary_items) > MAX_POINTS:
            raise StudyError(f"{where}: the grid has "
                             f"{math.prod(len(v) for _, v in vary_items):,} points; at most "
                             f"{MAX_POINTS:,} (split the study)")

    options = {}
    for st in STAGES:
        table = _table(data, st.name, where)
        if table and st.name not in run_t:
            raise StudyError(f"{where}: [{st.name}] options given but {st.name!r} is not in run")
        if st.name != "forces":
            _scalars_only(table, where, st.name)
        st.check_options(table, where)
        options[st.name] = tuple(table.items())
    walls = [v for n, values in vary_items if n == "wall" for v in values] or [wall]
    check_graph_stages(run_t, dict(options["forces"]), walls, where)
    cluster_table = _table(data, "cluster", where)
    _scalars_only(cluster_table, where, "cluster")

    spec = StudySpec(
        name=name.strip(), mode=mode, run=run_t, outputs=tuple(outputs),
        base=tuple(base.items()), vary=tuple(vary_items), wall=wall, selection=selection,
        profiles=profiles, voxel_nm=voxel_nm, description=study.get("description", ""),
        reproduces=study.get("reproduces", ""), forces_options=options["forces"],
        growth_options=options["growth"], invert_options=options["invert"],
        regrow_options=options["regrow"], bootstrap=bootstrap,
        cluster=tuple(cluster_table.items()), source=src, _where=where)
    spec.points()  # every point's parameter set must be valid
    return spec


def _voxel_size(raw: Any, profiles: str | None, where: str) -> float | None:
    """[study] voxel_nm: the voxel size of an IMOD tracing in nm (docs/model.md §2)."""
    if raw is None:
        return None
    if not _is_number(raw) or raw <= 0:
        raise StudyError(f"{where}: [study] voxel_nm={raw!r} must be a positive number of nm")
    if profiles is None:
        raise StudyError(f"{where}: [study] voxel_nm needs [study] profiles = FILE")
    return float(raw)


def _parse_bootstrap(table: dict[str, Any], where: str) -> BootstrapSpec:
    no_unknown(table, _BOOTSTRAP_KEYS, where, "key in [bootstrap]")
    samples = table.get("samples", 100)
    if (isinstance(samples, bool) or not isinstance(samples, int) or samples < 2
            or samples > MAX_POINTS):
        raise StudyError(f"{where}: [bootstrap] samples must be an integer from 2 to "
                         f"{MAX_POINTS:,}")
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise StudyError(f"{where}: [bootstrap] seed must be a non-negative integer")
    resample = table.get("resample", "halves")
    if resample not in ("halves", "none"):
        raise StudyError(f"{where}: [bootstrap] resample must be 'halves' or 'none'")
    method = table.get("method", DRAW_METHODS[0])
    if method == "both":
        raise StudyError(f"{where}: [bootstrap] method = 'both' is not a study's: its bands "
                         "are percentiles of one set of samples, and the envelope of two is "
                         "no percentile of either; run one study with each method and read "
                         "the wider band (docs/studies.md)")
    if method not in DRAW_METHODS:
        raise StudyError(f"{where}: [bootstrap] method={method!r} is not one of "
                         f"{', '.join(DRAW_METHODS)}")
    if method == "parametric" and resample == "none":
        raise StudyError(f"{where}: [bootstrap] method = 'parametric' draws the tracing; "
                         "resample = 'none' keeps it as traced: give one of them")
    bands = table.get("bands", list(DEFAULT_BANDS))
    if (not isinstance(bands, list) or len(bands) != 2
            or not all(_is_number(b) for b in bands) or not 0 <= bands[0] < bands[1] <= 100):
        raise StudyError(f"{where}: [bootstrap] bands must be [low, high] percentiles, "
                         f"0 <= low < high <= 100")
    ranges = []
    sample_table = table.get("sample", {})
    if not isinstance(sample_table, dict):
        raise StudyError(f"{where}: [bootstrap.sample] must be a table of NAME = [low, high]")
    for pname, raw in sample_table.items():
        label = f"{where}: [bootstrap.sample] {pname}"
        if pname not in names() or pname == "cgp_variant":
            raise StudyError(f"{label}: not a numeric parameter"
                             f"{did_you_mean(pname, names())}")
        if isinstance(raw, dict):
            no_unknown(raw, ("low", "high"), label, "key")
            raw = [raw.get("low"), raw.get("high")]
        if not isinstance(raw, list) or len(raw) != 2:
            raise StudyError(f"{label}: give [low, high] or {{low = .., high = ..}}")
        lo, hi = (_param_value(pname, v, label) for v in raw)
        if not (_is_number(lo) and _is_number(hi)) or not lo < hi:
            raise StudyError(f"{label}: need numbers with low < high, got {raw!r}")
        for v in (lo, hi):
            try:
                Params().replace(**{pname: v})
            except ParameterError as exc:
                raise StudyError(f"{label}: {exc}") from None
        ranges.append((pname, float(lo), float(hi)))
    return BootstrapSpec(samples=samples, seed=seed, resample_halves=resample == "halves",
                         bands=(float(bands[0]), float(bands[1])),
                         sample_ranges=tuple(ranges), method=method)


def known_selections() -> tuple[str, ...]:
    """Selection-set names of the profile loader: "all" and the shipped sets."""
    return ("all", *selections())


def _check_setting(name: str, value: Any, where: str) -> None:
    # the walls of `endoforce forces` (docs/model.md §5, and none for wall-free cells, §12.6)
    allowed = FORCES_WALLS if name == "wall" else known_selections()
    if not isinstance(value, str) or value not in allowed:
        raise StudyError(f"{where}: {name}={value!r} is not one of {', '.join(allowed)}")


def _setting_values(name: str, raw: Any, where: str) -> tuple[Any, ...]:
    if not isinstance(raw, list):
        raise StudyError(f"{where}: [vary] {name} must be a list of names")
    if not raw:
        raise StudyError(f"{where}: [vary] {name} is an empty list")
    for v in raw:
        _check_setting(name, v, where)
    _no_duplicates(name, raw, where)
    return tuple(raw)


def _vary_values(name: str, raw: Any, where: str) -> tuple[Any, ...]:
    label = f"{where}: [vary] {name}"
    if name not in names():
        raise StudyError(f"{label}: unknown parameter{did_you_mean(name, names())}; "
                         f"known: {', '.join(names())}, and the settings "
                         f"{', '.join(SETTING_NAMES)}")
    if isinstance(raw, dict):
        values = _range_values(name, raw, label)
    elif isinstance(raw, list):
        if not raw:
            raise StudyError(f"{label}: empty list; give at least one value")
        values = [_param_value(name, v, label) for v in raw]
    else:
        raise StudyError(f"{label}: give a list of values or a range "
                         f"{{start = .., stop = .., num = ..}}, got {type(raw).__name__}")
    _no_duplicates(name, values, where)
    return tuple(values)


def _range_values(name: str, raw: dict[str, Any], label: str) -> list[float]:
    no_unknown(raw, _RANGE_KEYS, label, "range key")
    missing = [k for k in ("start", "stop", "num") if k not in raw]
    if missing:
        raise StudyError(f"{label}: range needs start, stop and num (missing {missing[0]})")
    if name == "cgp_variant":
        raise StudyError(f"{label}: cgp_variant is a name; give a list")
    start = _param_value(name, raw["start"], label)
    stop = _param_value(name, raw["stop"], label)
    num = raw["num"]
    if isinstance(num, bool) or not isinstance(num, int):
        raise StudyError(f"{label}: num must be an integer, got {num!r}")
    if num < 1:
        raise StudyError(f"{label}: empty range (num = {num}); num must be >= 1")
    if num > MAX_POINTS:
        raise StudyError(f"{label}: num = {num:,} values; at most {MAX_POINTS:,}")
    if num > 1 and start == stop:
        raise StudyError(f"{label}: empty range (start = stop = {start}) with num = {num}")
    scale = raw.get("scale", "linear")
    if scale == "linear":
        values = np.linspace(start, stop, num)
    elif scale == "log":
        if not (start > 0 and stop > 0):
            raise StudyError(f"{label}: a log range needs start and stop > 0")
        values = np.geomspace(start, stop, num)
    else:
        raise StudyError(f"{label}: scale must be 'linear' or 'log', got {scale!r}")
    return [float(np.round(v, 12)) for v in values]


def _param_value(name: str, raw: Any, label: str) -> Any:
    if name not in names():
        raise StudyError(f"{label}: unknown parameter{did_you_mean(name, names())}")
    if name == "cgp_variant":
        if not isinstance(raw, str):
            raise StudyError(f"{label}: cgp_variant must be a string, got {raw!r}")
        return raw
    if isinstance(raw, bool) or not isinstance(raw, (int, float, str)):
        unit = dict((n, u) for n, u, _, _ in describe())[name]
        raise StudyError(f"{label}: bad type {type(raw).__name__} ({raw!r}); "
                         f"give a number in {unit} or a string with a unit, e.g. '285kBT'")
    try:
        value = parse_value(name, raw)
    except ParameterError as exc:
        raise StudyError(f"{label}: {exc}") from None
    if isinstance(value, float) and not math.isfinite(value):
        raise StudyError(f"{label}: {raw!r} is not finite")
    return float(value)


def _table(data: dict[str, Any], key: str, where: str, required: bool = False) -> dict[str, Any]:
    if key not in data:
        if required:
            raise StudyError(f"{where}: missing [{key}] table")
        return {}
    value = data[key]
    if not isinstance(value, dict):
        raise StudyError(f"{where}: {key} must be a table ([{key}]), got {type(value).__name__}")
    return value


def _scalars_only(table: dict[str, Any], where: str, key: str) -> None:
    for k, v in table.items():
        if not isinstance(v, (str, int, float, bool)):
            raise StudyError(f"{where}: [{key}] {k} must be a string, number or boolean")


def _no_duplicates(name: str, values: Sequence[Any], where: str) -> None:
    seen = set()
    for v in values:
        if v in seen:
            raise StudyError(f"{where}: [vary] {name} lists {v!r} twice")
        seen.add(v)


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
